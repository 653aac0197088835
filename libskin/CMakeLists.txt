# Generalized cylinders: profiles, tubes, the indexed mesh and its writers. Eigen and TBB only.
add_library(skelmorph_skin STATIC
  src/profile.cpp
  src/mesh.cpp
  src/mesh_io.cpp
  src/tube.cpp
  src/tube_builder.cpp
  src/point_cache.cpp
  src/clearance.cpp
  src/axial.cpp
  src/axial_search.cpp
  src/axial_deform.cpp
  src/user_mesh.cpp
  src/user_mesh_obj.cpp
  src/user_mesh_ply.cpp
  src/user_mesh_off.cpp
  src/user_mesh_write.cpp
  src/user_mesh_binding.cpp
)
add_library(skelmorph::skin ALIAS skelmorph_skin)
set_target_properties(skelmorph_skin PROPERTIES EXPORT_NAME skin)
target_include_directories(skelmorph_skin PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(skelmorph_skin PUBLIC skelmorph::morph skelmorph::io
                      PRIVATE TBB::tbb $<BUILD_INTERFACE:skelmorph_warnings>)
install(DIRECTORY include/skelmorph/skin DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skelmorph)
# The deform kernel's sqrt in vectorised loops: IEEE sqrt without errno (the same values).
set_source_files_properties(src/axial_deform.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
