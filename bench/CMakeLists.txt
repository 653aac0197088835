add_executable(skelmorph_bench bench_blend.cpp)
target_link_libraries(skelmorph_bench PRIVATE morph::morph benchmark::benchmark skelmorph_warnings)
