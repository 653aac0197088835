# Convolution surfaces in OpenVDB grids: the field, the sparse sampler, level-set meshing and
# .vdb files.
add_library(skelmorph_vdb STATIC src/convolution.cpp src/vdb_io.cpp src/velocity.cpp)
add_library(skelmorph::vdb ALIAS skelmorph_vdb)
set_target_properties(skelmorph_vdb PROPERTIES EXPORT_NAME vdb)
target_include_directories(skelmorph_vdb PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# XXH3 hashes a .vdb's bytes for its UUID (vdb_io.cpp): Debian's libxxhash-dev, header only.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
target_include_directories(skelmorph_vdb PRIVATE ${XXHASH_INCLUDE_DIR})
target_link_libraries(skelmorph_vdb PUBLIC skelmorph::skin skelmorph::morph skelmorph::io OpenVDB::openvdb
                      PRIVATE TBB::tbb $<BUILD_INTERFACE:skelmorph_warnings>)
# The sampler's closed-form kernel runs on vectors of voxels: sqrt without errno, selects
# without trap semantics. No FMA contraction, so every clone of it gives the same bits.
set_source_files_properties(src/convolution.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
install(DIRECTORY include/skelmorph/vdb DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skelmorph)
