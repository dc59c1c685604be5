# tests for the physics simulation (MuJoCo): the generated model,
# MuJoCo's distances against ours, the 100-target set in MuJoCo, the CLI.
sca_add_test(test_sim_mujoco test_sim_mujoco.cpp)
target_link_libraries(test_sim_mujoco PRIVATE yaml-cpp)
add_dependencies(test_sim_mujoco sca)
