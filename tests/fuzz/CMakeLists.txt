# Fuzz targets. With SKELMORPH_FUZZ (clang: make sanitize, make fuzz) they link libFuzzer;
# otherwise each is built with a replay driver.
set(FUZZ_DATA ${PROJECT_SOURCE_DIR}/tests/data)
foreach(target scene curve profile mesh vdb user_mesh)
  if(SKELMORPH_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${target} fuzz_${target}.cpp fuzz_replay.cpp)
  endif()
  target_compile_definitions(fuzz_${target} PRIVATE SKELMORPH_FUZZ_DATA="${FUZZ_DATA}")
  target_link_libraries(fuzz_${target} PRIVATE skelmorph_warnings)
endforeach()
target_link_libraries(fuzz_scene PRIVATE skelmorph::scene)
target_link_libraries(fuzz_curve PRIVATE skelmorph::morph)
target_link_libraries(fuzz_profile PRIVATE skelmorph::skin)
target_link_libraries(fuzz_mesh PRIVATE skelmorph::preview)
target_link_libraries(fuzz_user_mesh PRIVATE skelmorph::skin)
target_link_libraries(fuzz_vdb PRIVATE skelmorph::vdb skelmorph::preview)
# OpenVDB sizes buffers from the file: a huge request throws bad_alloc, as outside ASan.
target_sources(fuzz_vdb PRIVATE fuzz_alloc_limit.cpp)

# CTest runs each target over the seeds and every regression input: the replay driver, or
# libFuzzer with -runs=0 (each input once, no fuzzing) in the sanitizer build.
if(SKELMORPH_FUZZ)
  set(REPLAY_FLAGS -runs=0)
  set(VDB_REPLAY_FLAGS -runs=0 -detect_leaks=0)  # OpenVDB's leaks on corrupt files: fuzz_vdb.cpp
endif()
add_test(NAME fuzz_scene_replay COMMAND fuzz_scene ${REPLAY_FLAGS} ${PROJECT_SOURCE_DIR}/scenes
         ${CMAKE_CURRENT_SOURCE_DIR}/seeds/scene ${CMAKE_CURRENT_SOURCE_DIR}/regressions/scene)
add_test(NAME fuzz_curve_replay COMMAND fuzz_curve ${REPLAY_FLAGS} ${FUZZ_DATA}
         ${CMAKE_CURRENT_SOURCE_DIR}/seeds/curve ${CMAKE_CURRENT_SOURCE_DIR}/regressions/curve)
add_test(NAME fuzz_vdb_replay COMMAND fuzz_vdb ${VDB_REPLAY_FLAGS} ${FUZZ_DATA}
         ${CMAKE_CURRENT_SOURCE_DIR}/seeds/vdb ${CMAKE_CURRENT_SOURCE_DIR}/regressions/vdb)
foreach(target profile mesh user_mesh)
  add_test(NAME fuzz_${target}_replay COMMAND fuzz_${target} ${REPLAY_FLAGS}
           ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${target}
           ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
endforeach()
