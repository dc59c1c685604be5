# sca::collision — geometry only: primitives, model, pair filter, backends.
file(GLOB SCA_COLLISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sca_collision STATIC ${SCA_COLLISION_SOURCES})
add_library(sca::collision ALIAS sca_collision)
set_target_properties(sca_collision PROPERTIES EXPORT_NAME collision)
target_include_directories(sca_collision PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sca_collision PUBLIC Eigen3::Eigen PRIVATE fcl yaml-cpp tinyxml2::tinyxml2 $<BUILD_INTERFACE:sca_warnings>)
