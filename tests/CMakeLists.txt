include(GoogleTest)
# sca_add_test(name file... [PREFIX p]): one gtest executable, its cases
# registered with ctest (named p<Suite>.<Case> with a PREFIX).
function(sca_add_test name)
  cmake_parse_arguments(ARG "" "PREFIX" "" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE sca_runner sca_modeling sca_control sca_collision GTest::gtest GTest::gtest_main
                        $<BUILD_INTERFACE:sca_warnings>)
  target_compile_definitions(${name} PRIVATE
    SCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    SCA_BINARY="$<TARGET_FILE:sca>")
  gtest_discover_tests(${name} TEST_PREFIX "${ARG_PREFIX}" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(collision)
add_subdirectory(control)
add_subdirectory(cli)
add_subdirectory(viewer)
add_subdirectory(realtime)
add_subdirectory(realrobot)
add_subdirectory(sim)
# The install/consumer test builds an uninstrumented project against our
# libraries: meaningless (and unlinkable) in a sanitizer build.
if(NOT SCA_SANITIZE)
  add_subdirectory(install)
endif()
# The Python module's pytest suite (only when the module is built).
if(TARGET sca_python)
  add_subdirectory(python)
endif()
add_subdirectory(fuzz)
add_subdirectory(badinput)
# `sca sweep` on a single-node Slurm cluster started by the test (as root).
# Not in the sanitizer build: it tests the job scripts and the cluster round
# trip, which the suite's own sweep tests cover under the sanitizers.
if(NOT SCA_SANITIZE)
  add_subdirectory(slurm)
endif()
