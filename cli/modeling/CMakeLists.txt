# sca::modeling — the offline modelling tools behind `sca fit`, `sca pairs` and
# `sca model`: URDF mesh geometry (assimp), capsule fitting of a whole model,
# arm-chain and hand detection, pair sampling (through a collision backend),
# the model SVG. Not for a robot loop: that links sca::control only, which
# pulls in neither assimp nor a collision backend.
file(GLOB SCA_MODELING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sca_modeling STATIC ${SCA_MODELING_SOURCES})
add_library(sca::modeling ALIAS sca_modeling)
set_target_properties(sca_modeling PROPERTIES EXPORT_NAME modeling)
target_include_directories(sca_modeling PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(sca_modeling SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(sca_modeling PUBLIC sca_control sca_collision
  PRIVATE ${urdfdom_LIBRARIES} tinyxml2::tinyxml2 assimp::assimp $<BUILD_INTERFACE:sca_warnings>)
