# pytest suite of the Python module (cli/python), one ctest entry: ctest -R python.
add_test(NAME python
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(python PROPERTIES TIMEOUT 900 ENVIRONMENT
  "PYTHONPATH=${PROJECT_BINARY_DIR}/cli/python;SCA_SOURCE_DIR=${PROJECT_SOURCE_DIR};SCA_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared;SCA_BINARY=$<TARGET_FILE:sca>")
set_property(TEST python APPEND PROPERTY ENVIRONMENT
  "SCA_BUILD_DIR=${PROJECT_BINARY_DIR};SCA_PYTHON_INSTALL_DIR=${SCA_PYTHON_INSTALL_DIR}")
