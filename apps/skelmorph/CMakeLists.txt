# The command line program: options, signals, progress; the work, and the scheduling of a
# run's frames (scene/run.h), is in the libraries. No TBB here.
add_executable(skelmorph main.cpp signals.cpp cmd_blend.cpp cmd_run.cpp cmd_check.cpp cmd_tube.cpp
               cmd_convolve.cpp cmd_render.cpp cmd_cache.cpp frame_range.cpp)
target_link_libraries(skelmorph PRIVATE skelmorph::scene skelmorph::vdb skelmorph::preview
                      skelmorph::skin skelmorph::morph skelmorph::io CLI11::CLI11
                      skelmorph_warnings)
