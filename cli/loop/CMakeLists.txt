# sca::loop -- the one closed control step (kinematics, distances, controller,
# plant) that episodes, benchmarks, `sca bench`, the real-time tests and an
# embedding robot loop all run. Installed and exported with the package.
add_library(sca_loop STATIC src/loop.cpp src/posture_check.cpp)
add_library(sca::loop ALIAS sca_loop)
set_target_properties(sca_loop PROPERTIES EXPORT_NAME loop)
target_include_directories(sca_loop PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sca_loop PUBLIC sca_control sca_collision PRIVATE $<BUILD_INTERFACE:sca_warnings>)
