# libFuzzer harnesses of the input readers and of the distance kernel (see tests/fuzz/README.md).
#   Every build: fuzz_replay_<h> = harness + a plain main, run by ctest on the
#     seed corpus and the crash regressions (fuzz.replay.<h>).
#   -DSCA_FUZZ=ON (clang): fuzz_<h> = harness + libFuzzer, driven by scripts/fuzz.sh.
set(SCA_FUZZ_HARNESSES target_file sidecar srdf urdf robot_yaml capsule_batch merge)
foreach(h IN LISTS SCA_FUZZ_HARNESSES)
  set(libs sca_runner sca_control sca_collision yaml-cpp $<BUILD_INTERFACE:sca_warnings>)
  set(defs SCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_executable(fuzz_replay_${h} replay_main.cpp fuzz_${h}.cpp)
  target_link_libraries(fuzz_replay_${h} PRIVATE ${libs})
  target_compile_definitions(fuzz_replay_${h} PRIVATE ${defs})
  add_test(NAME fuzz.replay.${h}
           COMMAND fuzz_replay_${h} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
  set_tests_properties(fuzz.replay.${h} PROPERTIES TIMEOUT 300)
  if(SCA_FUZZ)
    add_executable(fuzz_${h} fuzz_${h}.cpp)
    target_link_libraries(fuzz_${h} PRIVATE ${libs})
    target_compile_definitions(fuzz_${h} PRIVATE ${defs})
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
