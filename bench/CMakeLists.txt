add_executable(skelmorph_bench main.cpp bench_blend.cpp bench_tube.cpp bench_convolve.cpp
               convolve_dense.cpp bench_scene.cpp bench_clearance.cpp)
target_link_libraries(skelmorph_bench PRIVATE skelmorph::scene skelmorph::vdb skelmorph::skin
                      skelmorph::morph TBB::tbb benchmark::benchmark skelmorph_warnings)
# bench/convolve_dense.cpp times the sampler's segment index, an internal header of libvdb.
target_include_directories(skelmorph_bench PRIVATE ${PROJECT_SOURCE_DIR}/libvdb/src)
