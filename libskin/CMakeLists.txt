add_library(skin STATIC
  src/profile.cpp
  src/mesh.cpp
  src/mesh_io.cpp
  src/tube.cpp
  src/convolution.cpp
  src/render.cpp
)
add_library(skin::skin ALIAS skin)
target_include_directories(skin PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(skin PUBLIC morph::morph OpenVDB::openvdb PRIVATE OpenMeshCore TBB::tbb OpenEXR::OpenEXR PNG::PNG skelmorph_warnings)
# OpenMesh's headers are not clean under -Wextra -Wpedantic.
set_source_files_properties(src/mesh_io.cpp PROPERTIES COMPILE_OPTIONS "-Wno-pedantic;-Wno-unused-parameter;-Wno-maybe-uninitialized")
