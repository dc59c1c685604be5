# sca::control — kinematics (URDF), robot description, controllers.
file(GLOB SCA_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sca_control STATIC ${SCA_CONTROL_SOURCES})
add_library(sca::control ALIAS sca_control)
set_target_properties(sca_control PROPERTIES EXPORT_NAME control)
target_include_directories(sca_control PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(sca_control SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(sca_control PUBLIC sca_collision Eigen3::Eigen
  PRIVATE ${urdfdom_LIBRARIES} yaml-cpp tinyxml2::tinyxml2 $<BUILD_INTERFACE:sca_warnings>)
