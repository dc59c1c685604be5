# The bad-input catalogue and the runtime-fault tests, through the real binary.
sca_add_test(test_badinput_catalogue test_badinput_catalogue.cpp)
add_dependencies(test_badinput_catalogue sca)
sca_add_test(test_runtime_faults test_runtime_faults.cpp)
add_dependencies(test_runtime_faults sca)
sca_add_test(test_catalogue_merge test_catalogue_merge.cpp)
add_dependencies(test_catalogue_merge sca)
sca_add_test(test_catalogue_parsers test_catalogue_parsers.cpp)
add_dependencies(test_catalogue_parsers sca)
