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
target_link_libraries(morph_tests PRIVATE skelmorph::morph GTest::gtest_main skelmorph_warnings)
target_compile_definitions(morph_tests PRIVATE SKELMORPH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(morph_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli_tests COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh $<TARGET_FILE:skelmorph> ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_executable(skin_tests test_tube.cpp test_convolution.cpp test_render.cpp)
target_link_libraries(skin_tests PRIVATE skelmorph::skin skelmorph::vdb skelmorph::preview TBB::tbb
                      OpenEXR::OpenEXR GTest::gtest_main skelmorph_warnings)
gtest_discover_tests(skin_tests DISCOVERY_TIMEOUT 60)

add_executable(scene_tests test_scene.cpp)
target_link_libraries(scene_tests PRIVATE skelmorph::scene GTest::gtest_main skelmorph_warnings)
target_compile_definitions(scene_tests PRIVATE SKELMORPH_SCENES="${PROJECT_SOURCE_DIR}/scenes")
gtest_discover_tests(scene_tests DISCOVERY_TIMEOUT 60)

# Every scene and the demo, hashed file by file against the recorded list: refactors keep
# outputs byte-identical (tests/output_hashes.sh ... write updates the list on purpose).
add_test(NAME output_hashes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/output_hashes.sh $<TARGET_FILE:skelmorph>
         ${PROJECT_SOURCE_DIR}/scenes check ${CMAKE_CURRENT_SOURCE_DIR}/data/output_hashes.sha256)
