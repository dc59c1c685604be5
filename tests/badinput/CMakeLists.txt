# The bad-input catalogue and the runtime-fault tests, through the real binary.
sca_add_test(test_badinput_catalogue test_badinput_catalogue.cpp)
add_dependencies(test_badinput_catalogue sca)
sca_add_test(test_runtime_faults test_runtime_faults.cpp)
add_dependencies(test_runtime_faults sca)
sca_add_test(test_catalogue_files test_catalogue_files.cpp)
add_dependencies(test_catalogue_files sca)
