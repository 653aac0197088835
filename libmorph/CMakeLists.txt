add_library(skelmorph_morph STATIC
  src/curve.cpp
  src/curve_io.cpp
  src/resample.cpp
  src/rotation.cpp
  src/frames.cpp
  src/field.cpp
  src/intrinsic.cpp
  src/blend.cpp
  src/mix.cpp
  src/closure.cpp
  src/timeline.cpp
  src/shapes.cpp
  src/kernels.cpp
)
add_library(skelmorph::morph ALIAS skelmorph_morph)
set_target_properties(skelmorph_morph PROPERTIES EXPORT_NAME morph)
target_include_directories(skelmorph_morph PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(skelmorph_morph PUBLIC skelmorph::io Eigen3::Eigen
                      PRIVATE TBB::tbb $<BUILD_INTERFACE:skelmorph_warnings>)
# The AVX2 and default clones of the kernels must round alike: never contract to FMA. No errno
# from sqrt (its arguments are sums of squares), so that the loops that take one vectorise.
set_source_files_properties(src/kernels.cpp PROPERTIES COMPILE_OPTIONS
                                                       "-ffp-contract=off;-fno-math-errno")
install(DIRECTORY include/skelmorph/morph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skelmorph)
