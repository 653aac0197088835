# The command line program: options, signals, progress and scheduling; the work is in the
# libraries.
add_executable(skelmorph main.cpp signals.cpp cmd_blend.cpp cmd_run.cpp cmd_check.cpp cmd_tube.cpp
               cmd_convolve.cpp cmd_render.cpp cmd_cache.cpp frame_range.cpp)
target_link_libraries(skelmorph PRIVATE skelmorph::scene skelmorph::vdb skelmorph::preview
                      skelmorph::skin skelmorph::morph skelmorph::io TBB::tbb CLI11::CLI11
                      skelmorph_warnings)
