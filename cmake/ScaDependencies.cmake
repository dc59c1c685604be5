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
if(SCA_BUILD_TESTS)
  sca_require(GTest libgtest-dev)
endif()
if(SCA_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    message(STATUS "sca: Google Benchmark not found (Debian package 'libbenchmark-dev'); bench/ is skipped")
  endif()
endif()

