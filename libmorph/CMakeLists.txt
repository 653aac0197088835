add_library(morph STATIC
  src/curve.cpp
  src/atomic_file.cpp
  src/curve_io.cpp
  src/resample.cpp
  src/rotation.cpp
  src/frames.cpp
  src/field.cpp
  src/intrinsic.cpp
  src/blend.cpp
  src/timeline.cpp
  src/shapes.cpp
  src/kernels.cpp
)
add_library(morph::morph ALIAS morph)
target_include_directories(morph PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(morph PUBLIC Eigen3::Eigen PRIVATE skelmorph_warnings)
# The AVX2 and default clones of the kernels must round alike: never contract to FMA.
set_source_files_properties(src/kernels.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
