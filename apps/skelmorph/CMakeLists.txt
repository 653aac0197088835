# The scene reader and evaluator: a library of its own so that the tests link it too.
add_library(skelmorph_scene STATIC scene.cpp)
target_include_directories(skelmorph_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skelmorph_scene PUBLIC morph::morph skin::skin PRIVATE tomlplusplus::tomlplusplus skelmorph_warnings)

add_executable(skelmorph main.cpp cmd_blend.cpp cmd_run.cpp cmd_tube.cpp cmd_convolve.cpp cmd_render.cpp frame_range.cpp)
target_link_libraries(skelmorph PRIVATE skelmorph_scene morph::morph skin::skin TBB::tbb CLI11::CLI11 skelmorph_warnings)
