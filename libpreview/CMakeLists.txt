# Preview renders (OpenVDB level sets and meshes, EXR and PNG) and reading mesh files back
# (OpenMesh).
add_library(skelmorph_preview STATIC src/render.cpp src/mesh_read.cpp)
add_library(skelmorph::preview ALIAS skelmorph_preview)
set_target_properties(skelmorph_preview PROPERTIES EXPORT_NAME preview)
target_include_directories(skelmorph_preview PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(skelmorph_preview PUBLIC skelmorph::skin skelmorph::io OpenVDB::openvdb
                      PRIVATE OpenMeshCore TBB::tbb OpenEXR::OpenEXR PNG::PNG
                              $<BUILD_INTERFACE:skelmorph_warnings>)
# OpenMesh's headers are not clean under -Wextra -Wpedantic.
set_source_files_properties(src/mesh_read.cpp PROPERTIES COMPILE_OPTIONS "-Wno-pedantic;-Wno-unused-parameter;-Wno-maybe-uninitialized")
install(DIRECTORY include/skelmorph/preview DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skelmorph)
