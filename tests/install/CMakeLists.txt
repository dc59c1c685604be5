# Installs sca into a scratch prefix, then configures, builds and runs a tiny
# consumer project that uses find_package(sca).
add_test(NAME install.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSCA_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DSCA_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DCONSUMER_SRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install.find_package_consumer PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
