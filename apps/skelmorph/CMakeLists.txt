add_executable(skelmorph main.cpp cmd_blend.cpp cmd_run.cpp cmd_tube.cpp cmd_convolve.cpp frame_range.cpp)
target_link_libraries(skelmorph PRIVATE morph::morph skin::skin TBB::tbb CLI11::CLI11 skelmorph_warnings)
