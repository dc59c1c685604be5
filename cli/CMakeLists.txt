add_subdirectory(loop)
# sca_modeling: the offline modelling tools (cli/modeling).
add_subdirectory(modeling)

# sca_runner (a library, so that tests use it), in rooms:
#   runner/    episodes on the loop, batches over threads and shards
#   plants/    the MuJoCo plant
#   formats/   target files, traces, summaries, JSON and number text
#   render/    SVG plots and the viewer page
#   commands/  one file per `sca` command
# Headers: include/sca/runner/. sca: the thin command-line driver (main.cpp).
file(GLOB SCA_RUNNER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/runner/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/plants/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/formats/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_library(sca_runner STATIC ${SCA_RUNNER_SOURCES})
add_library(sca::runner ALIAS sca_runner)
# sca view's page template (cli/assets/viewer.html), compiled in.
include(${CMAKE_CURRENT_SOURCE_DIR}/assets/embed.cmake)
sca_embed_asset(sca_runner viewer.html kViewerHtml)
target_include_directories(sca_runner PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(sca_runner PUBLIC sca_loop sca_modeling sca_control sca_collision PRIVATE yaml-cpp CLI11::CLI11 sca_mujoco $<BUILD_INTERFACE:sca_warnings>)

add_executable(sca main.cpp)
target_link_libraries(sca PRIVATE sca_runner CLI11::CLI11 yaml-cpp $<BUILD_INTERFACE:sca_warnings>)
# `sca --version`: the version of project() in the top-level CMakeLists.txt.
target_compile_definitions(sca PRIVATE SCA_VERSION="${sca_VERSION}")

# The Python module `sca` (pybind11; cmake/ScaPython.cmake decides).
if(SCA_PYTHON)
  add_subdirectory(python)
endif()
