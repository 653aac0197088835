add_executable(skelmorph_bench main.cpp bench_blend.cpp bench_tube.cpp bench_convolve.cpp
               convolve_dense.cpp bench_scene.cpp bench_clearance.cpp)
target_link_libraries(skelmorph_bench PRIVATE skelmorph::scene skelmorph::vdb skelmorph::skin
                      skelmorph::morph TBB::tbb benchmark::benchmark skelmorph_warnings)
