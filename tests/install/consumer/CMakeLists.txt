cmake_minimum_required(VERSION 3.16)
project(sca_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sca REQUIRED)

# A robot loop links sca::control (and sca::collision) only: the package must
# not even look for assimp then, and no target it brings may name assimp.
if(TARGET assimp::assimp OR TARGET sca::modeling)
  message(FATAL_ERROR "find_package(sca) without COMPONENTS modeling brought assimp or sca::modeling")
endif()
function(sca_consumer_check_no_assimp target)
  get_target_property(libs ${target} INTERFACE_LINK_LIBRARIES)
  if(NOT libs)
    return()
  endif()
  foreach(lib IN LISTS libs)
    if(lib MATCHES "assimp")
      message(FATAL_ERROR "${target} links assimp (INTERFACE_LINK_LIBRARIES: ${libs})")
    endif()
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${lib}")
    if(dep MATCHES "^sca::" AND TARGET ${dep})
      sca_consumer_check_no_assimp(${dep})
    endif()
  endforeach()
endfunction()
sca_consumer_check_no_assimp(sca::control)
sca_consumer_check_no_assimp(sca::collision)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sca::control sca::collision)
# Linking only sca::control: run_consumer.cmake checks its link line and ldd.
add_executable(control_only control_only.cpp)
target_link_libraries(control_only PRIVATE sca::control)

# The offline modelling tools: a component of their own, which needs assimp.
find_package(sca REQUIRED COMPONENTS modeling)
if(NOT TARGET sca::modeling OR NOT TARGET assimp::assimp)
  message(FATAL_ERROR "find_package(sca COMPONENTS modeling) did not define sca::modeling and assimp::assimp")
endif()
add_executable(modeling_consumer modeling_consumer.cpp)
target_link_libraries(modeling_consumer PRIVATE sca::modeling)

# The README's embedding example: the closed loop from the installed package.
add_executable(embed_loop embed_loop.cpp)
target_link_libraries(embed_loop PRIVATE sca::loop)
