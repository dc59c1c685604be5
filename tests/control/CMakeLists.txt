# tests for control
sca_add_test(test_urdf test_urdf.cpp)
sca_add_test(test_kinematics test_kinematics.cpp)
sca_add_test(test_kinematics_alloc test_kinematics_alloc.cpp)
sca_add_test(test_robot test_robot.cpp)
sca_add_test(test_asimo_model test_asimo_model.cpp)
sca_add_test(test_robot_svg test_robot_svg.cpp)
