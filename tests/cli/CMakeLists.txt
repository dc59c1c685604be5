# tests for cli: the sca binary on real files (good and bad input), and the
# runner library's readers/writers.
sca_add_test(test_cli_target_file test_target_file.cpp)
target_link_libraries(test_cli_target_file PRIVATE yaml-cpp)
sca_add_test(test_cli_bad_input test_bad_input.cpp)
add_dependencies(test_cli_bad_input sca)
sca_add_test(test_cli_commands test_commands.cpp)
target_link_libraries(test_cli_commands PRIVATE yaml-cpp)
target_compile_definitions(test_cli_commands PRIVATE SCA_VERSION="${sca_VERSION}")
add_dependencies(test_cli_commands sca)
sca_add_test(test_cli_bench test_cli_bench.cpp)
sca_add_test(test_cli_readme test_readme.cpp)
add_dependencies(test_cli_readme sca)
sca_add_test(test_cli_params test_params.cpp)
target_link_libraries(test_cli_params PRIVATE yaml-cpp)
add_dependencies(test_cli_params sca)
sca_add_test(test_command_limits test_command_limits.cpp)
# sca sweep: study files, local studies, resuming, the Slurm scripts (dry run).
sca_add_test(test_cli_sweep test_sweep.cpp PREFIX cli.)
target_link_libraries(test_cli_sweep PRIVATE yaml-cpp)
add_dependencies(test_cli_sweep sca)
# Interactive targets: moving targets along a path, re-targeting streams.
sca_add_test(test_cli_interactive test_interactive_targets.cpp)
add_dependencies(test_cli_interactive sca)
# Obstacles: bad input, point files, accounting, the floors of the bundled scenarios.
sca_add_test(test_cli_obstacles test_obstacles.cpp)
target_link_libraries(test_cli_obstacles PRIVATE yaml-cpp)
add_dependencies(test_cli_obstacles sca)
