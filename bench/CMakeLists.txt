add_executable(skelmorph_bench main.cpp bench_blend.cpp bench_tube.cpp bench_convolve.cpp
               convolve_dense.cpp bench_scene.cpp bench_clearance.cpp bench_process.cpp
               bench_mix.cpp bench_deform.cpp)
target_link_libraries(skelmorph_bench PRIVATE skelmorph::scene skelmorph::vdb skelmorph::skin
                      skelmorph::morph TBB::tbb benchmark::benchmark skelmorph_warnings)
# bench/convolve_dense.cpp times the sampler's segment index, an internal header of libvdb;
# bench/bench_blend.cpp the propagation chain of libmorph's kernels.h.
target_include_directories(skelmorph_bench PRIVATE ${PROJECT_SOURCE_DIR}/libvdb/src
                           ${PROJECT_SOURCE_DIR}/libmorph/src)

# The peers of bench_process.cpp's whole-process benchmarks: OpenVDB's union of spheres as a
# program of its own, and VTK's tube filter as a Python script (run by the system python3).
add_executable(skelmorph_peer_union peer_union.cpp)
target_link_libraries(skelmorph_peer_union PRIVATE OpenVDB::openvdb skelmorph_warnings)
add_dependencies(skelmorph_bench skelmorph skelmorph_peer_union)
target_compile_definitions(skelmorph_bench PRIVATE
  SKELMORPH_BIN="$<TARGET_FILE:skelmorph>"
  PEER_UNION_BIN="$<TARGET_FILE:skelmorph_peer_union>"
  PEER_VTK_TUBE="${CMAKE_CURRENT_SOURCE_DIR}/peer_vtk_tube.py"
  SKELMORPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
