include(GoogleTest)
add_executable(morph_tests
  test_curves.cpp
  test_curve_io.cpp
  test_resample.cpp
  test_rotation.cpp
  test_frames.cpp
  test_blend.cpp
  test_mix.cpp
  test_timeline.cpp
  test_field.cpp
  test_closure.cpp
)
target_link_libraries(morph_tests PRIVATE skelmorph::morph GTest::gtest_main skelmorph_warnings)
target_compile_definitions(morph_tests PRIVATE SKELMORPH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(morph_tests DISCOVERY_TIMEOUT 60)

# The IO layer alone: links nothing but skelmorph::io.
add_executable(io_tests test_io.cpp)
target_link_libraries(io_tests PRIVATE skelmorph::io GTest::gtest_main skelmorph_warnings)
target_include_directories(io_tests PRIVATE ${PROJECT_SOURCE_DIR}/libio/src)  # sync_hooks.h
gtest_discover_tests(io_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli_tests COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh $<TARGET_FILE:skelmorph> ${CMAKE_CURRENT_SOURCE_DIR}/data)
# skelmorph deform: a bar bent onto an arc, at rest, moved rigidly, bad input (docs/deform.md).
add_test(NAME deform_tests COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deform_tests.sh $<TARGET_FILE:skelmorph> ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_executable(skin_tests test_tube.cpp test_tube_builder.cpp test_convolution.cpp test_render.cpp test_clearance.cpp
               test_axial.cpp test_user_mesh.cpp test_user_mesh_formats.cpp)
target_include_directories(skin_tests PRIVATE ${XXHASH_INCLUDE_DIR}  # the .vdb UUID's oracle
                           ${PROJECT_SOURCE_DIR}/libvdb/src)  # vdb_io_counters.h
target_link_libraries(skin_tests PRIVATE skelmorph::skin skelmorph::vdb skelmorph::preview TBB::tbb
                      OpenEXR::OpenEXR GTest::gtest_main skelmorph_warnings)
target_compile_definitions(skin_tests PRIVATE SKELMORPH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(skin_tests DISCOVERY_TIMEOUT 60)

add_executable(scene_tests test_scene.cpp test_outputs.cpp test_scene_docs.cpp test_run.cpp
               test_scene_deform.cpp test_scene_frames.cpp)
target_link_libraries(scene_tests PRIVATE skelmorph::scene GTest::gtest_main skelmorph_warnings)
target_include_directories(scene_tests PRIVATE ${PROJECT_SOURCE_DIR}/libscene/src)  # timelines_counters.h
target_compile_definitions(scene_tests PRIVATE SKELMORPH_SCENES="${PROJECT_SOURCE_DIR}/scenes"
                           SKELMORPH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                           SKELMORPH_DOCS="${PROJECT_SOURCE_DIR}/docs")
gtest_discover_tests(scene_tests DISCOVERY_TIMEOUT 60)

# Every scene and the demo, hashed file by file against the recorded list: refactors keep
# outputs byte-identical (tests/output_hashes.sh ... write updates the list on purpose).
add_test(NAME output_hashes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/output_hashes.sh $<TARGET_FILE:skelmorph>
         ${PROJECT_SOURCE_DIR}/scenes check ${CMAKE_CURRENT_SOURCE_DIR}/data/output_hashes.sha256)
# The same with one compute thread: the frames' files written on the run's writer thread.
add_test(NAME output_hashes_writer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/output_hashes.sh $<TARGET_FILE:skelmorph>
         ${PROJECT_SOURCE_DIR}/scenes check ${CMAKE_CURRENT_SOURCE_DIR}/data/output_hashes.sha256 1)

# The installed package as a user's project sees it: install into a temporary prefix, build
# tests/consumer against it, run it, and check that skelmorph::skin alone loads no OpenVDB,
# OpenEXR, libpng or OpenMesh (ldd).
add_test(NAME package_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/test_package.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_COMMAND})
string(REPLACE ";" " " _skelmorph_launcher "${CMAKE_CXX_COMPILER_LAUNCHER}")
# The sanitizer build (SKELMORPH_FUZZ) gives its flags as compile options: the consumer takes
# them too, or it cannot link the instrumented libraries.
string(REPLACE ";" " " _skelmorph_cxx_flags "${CMAKE_CXX_FLAGS};${SKELMORPH_FUZZ_FLAGS}")
string(REPLACE ";" " " _skelmorph_link_flags "${CMAKE_EXE_LINKER_FLAGS};${SKELMORPH_FUZZ_LINK_FLAGS}")
set_tests_properties(package_consumer PROPERTIES PROCESSORS 2 TIMEOUT 600 ENVIRONMENT
  "SKELMORPH_CXX=${CMAKE_CXX_COMPILER};SKELMORPH_CXX_FLAGS=${_skelmorph_cxx_flags};SKELMORPH_LINKER_FLAGS=${_skelmorph_link_flags};SKELMORPH_LAUNCHER=${_skelmorph_launcher}")

# What DCC tools read: point caches, velocity grids, PLY seams, up axes (docs/dcc.md).
add_executable(dcc_tests test_dcc.cpp)
target_link_libraries(dcc_tests PRIVATE skelmorph::scene GTest::gtest_main skelmorph_warnings)
gtest_discover_tests(dcc_tests DISCOVERY_TIMEOUT 60)

# Records of what made each output (scene/record.h), the --skip-existing keep decision.
add_executable(record_tests test_record.cpp)
target_link_libraries(record_tests PRIVATE skelmorph::scene GTest::gtest_main skelmorph_warnings)
gtest_discover_tests(record_tests DISCOVERY_TIMEOUT 60)

# Hostile inputs and faults: a failed write in a parallel run (2 threads, repeated),
# a file size limit, others' temporaries, 20000-deep and cyclic hierarchies, outputs checked
# before the work, FIFOs and devices as inputs, absurd frame ranges (docs/reliability.md).
add_test(NAME hostile_tests COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hostile_tests.sh $<TARGET_FILE:skelmorph> ${CMAKE_CURRENT_SOURCE_DIR}/data)
# 300 s in Release is ample; under clang ASan, UBSan and coverage, beside cli_tests, it took more.
set_tests_properties(hostile_tests PROPERTIES TIMEOUT 1200)

# The Python module (python/) against the command line, with Debian's python3-pytest.
if(SKELMORPH_PYTHON)
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 600 PROCESSORS 2 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SKELMORPH_BIN=$<TARGET_FILE:skelmorph>")
endif()
