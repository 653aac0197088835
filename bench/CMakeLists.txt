add_executable(skelmorph_bench main.cpp bench_blend.cpp bench_tube.cpp bench_convolve.cpp bench_scene.cpp)
target_link_libraries(skelmorph_bench PRIVATE morph::morph skin::skin skelmorph_scene TBB::tbb benchmark::benchmark skelmorph_warnings)
