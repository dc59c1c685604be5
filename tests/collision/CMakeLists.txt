# tests for collision
sca_add_test(test_collision_segment test_segment_distance.cpp)
sca_add_test(test_collision_model test_model.cpp)
sca_add_test(test_collision_sidecar test_sidecar.cpp)
