# Finds every dependency; when one is missing, stops with the Debian package
# that provides it (scripts/install-deps.sh installs them all).
macro(sca_require pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "sca: ${pkg} not found. Install the Debian package '${debian}' "
                        "(apt-get install ${debian}, or run scripts/install-deps.sh as root).")
  endif()
endmacro()

sca_require(Eigen3 libeigen3-dev NO_MODULE)
sca_require(ccd libccd-dev)
sca_require(fcl libfcl-dev)
sca_require(urdfdom liburdfdom-dev)
sca_require(assimp libassimp-dev)
sca_require(yaml-cpp libyaml-cpp-dev)
sca_require(tinyxml2 libtinyxml2-dev)
sca_require(CLI11 libcli11-dev)

# MuJoCo 2.2 (the physics simulation of `--sim mujoco`, cli/plants/sim_mujoco.cpp).
# Debian's libmujoco-dev ships a CMake config, but its mujoco::mujoco target
# lists /usr/include/libqhull_r/ as an include directory, which exists only
# with libqhull-dev, and CMake rejects an imported target naming a missing
# path. So: header and library by hand, as an imported target of our own.
find_path(SCA_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(SCA_MUJOCO_LIBRARY NAMES mujoco)
if(NOT SCA_MUJOCO_INCLUDE_DIR OR NOT SCA_MUJOCO_LIBRARY)
  message(FATAL_ERROR "sca: MuJoCo not found. Install the Debian package 'libmujoco-dev' "
                      "(apt-get install libmujoco-dev, or run scripts/install-deps.sh as root).")
endif()
if(NOT TARGET sca_mujoco)
  add_library(sca_mujoco INTERFACE IMPORTED)
  set_target_properties(sca_mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${SCA_MUJOCO_INCLUDE_DIR}"
                                              INTERFACE_LINK_LIBRARIES "${SCA_MUJOCO_LIBRARY}")
endif()
if(SCA_BUILD_TESTS)
  sca_require(GTest libgtest-dev)
endif()
if(SCA_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    message(STATUS "sca: Google Benchmark not found (Debian package 'libbenchmark-dev'); bench/ is skipped")
  endif()
endif()

