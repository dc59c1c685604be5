# Real-time properties of the whole control step: no heap allocation after
# warm-up, bit-identical results for the same input.
sca_add_test(test_control_step_realtime test_control_step_realtime.cpp)
