# Real-time properties of the whole control step: no heap allocation after
# warm-up, bit-identical results for the same input.
sca_add_test(test_control_step_realtime test_control_step_realtime.cpp)
# The same for the control step among 100 moving obstacles.
sca_add_test(test_obstacle_step test_obstacle_step.cpp)
