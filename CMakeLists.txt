cmake_minimum_required(VERSION 3.16)
project(sca VERSION 0.2.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SCA_WERROR "Treat warnings of our own code as errors" OFF)
option(SCA_BUILD_TESTS "Build the tests" ON)
option(SCA_BUILD_BENCH "Build the benchmarks" ON)

option(SCA_FUZZ "Build the libFuzzer harnesses in tests/fuzz (needs clang)" OFF)
set(SCA_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (empty: none)")
if(SCA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "sca: SCA_FUZZ=ON needs clang (CXX=clang++; scripts/fuzz.sh sets it up)")
  endif()
  if(NOT SCA_SANITIZE)
    set(SCA_SANITIZE address,undefined)
  endif()
  # Coverage instrumentation everywhere; the fuzz_* executables add the libFuzzer main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SCA_SANITIZE)
  # Whole build (our code, tests, sca) instrumented; third-party libraries are not.
  # UBSan findings abort (no recovery) so ctest sees them as failures.
  add_compile_options(-fsanitize=${SCA_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all -g1)
  add_link_options(-fsanitize=${SCA_SANITIZE})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 with sanitizers flags free() in the tests' replaced operator delete
    # (allocation counters) as mismatched with their malloc-based operator new.
    # Its -O1 + ASan flow analysis also reports maybe-uninitialized inside libstdc++ (std::regex).
    add_compile_options(-Wno-mismatched-new-delete -Wno-maybe-uninitialized)
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ScaDependencies)
include(ScaPython)
include(GNUInstallDirs)

# Warning flags for our own targets only (third-party headers are SYSTEM).
add_library(sca_warnings INTERFACE)
target_compile_options(sca_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${SCA_WERROR}>:-Werror>)
# No contraction of a * b + c into one fused operation, in any of our code:
# the distance kernel's SIMD widths must round like its scalar width
# (collision/include/sca/collision/capsule_lanes.hpp), also under -march=native.
add_compile_options(-ffp-contract=off)

add_subdirectory(collision)
add_subdirectory(control)
add_subdirectory(cli)

if(SCA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCA_BUILD_BENCH AND TARGET benchmark::benchmark)
  add_subdirectory(bench)
endif()

# ---- install + package config ----
include(CMakePackageConfigHelpers)
# Two export sets: scaTargets (sca::collision, sca::control, sca::loop: what a
# robot loop links, no assimp) and scaModelingTargets (sca::modeling, the offline tools,
# which need assimp). scaConfig.cmake looks for assimp and loads the second set
# only when a consumer asks for the component: find_package(sca COMPONENTS modeling).
install(TARGETS sca_collision sca_control sca_loop EXPORT scaTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS sca_modeling EXPORT scaModelingTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS sca RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY collision/include/ control/include/ cli/loop/include/ cli/modeling/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT scaTargets NAMESPACE sca:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sca)
install(EXPORT scaModelingTargets NAMESPACE sca:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sca)
configure_package_config_file(cmake/scaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/scaConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sca)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/scaConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/scaConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/scaConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sca)
