include(GoogleTest)
add_executable(morph_tests
  test_curves.cpp
  test_curve_io.cpp
  test_resample.cpp
  test_rotation.cpp
  test_frames.cpp
  test_blend.cpp
  test_timeline.cpp
)
target_link_libraries(morph_tests PRIVATE morph::morph GTest::gtest_main skelmorph_warnings)
target_compile_definitions(morph_tests PRIVATE SKELMORPH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(morph_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli_tests COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh $<TARGET_FILE:skelmorph> ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_executable(skin_tests test_tube.cpp test_convolution.cpp test_render.cpp)
target_link_libraries(skin_tests PRIVATE skin::skin morph::morph TBB::tbb OpenEXR::OpenEXR GTest::gtest_main skelmorph_warnings)
gtest_discover_tests(skin_tests DISCOVERY_TIMEOUT 60)

add_executable(scene_tests test_scene.cpp)
target_link_libraries(scene_tests PRIVATE skelmorph_scene GTest::gtest_main skelmorph_warnings)
target_compile_definitions(scene_tests PRIVATE SKELMORPH_SCENES="${PROJECT_SOURCE_DIR}/scenes")
gtest_discover_tests(scene_tests DISCOVERY_TIMEOUT 60)
