# sca::collision — geometry only: primitives, model, pair filter, backends.
file(GLOB SCA_COLLISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sca_collision STATIC ${SCA_COLLISION_SOURCES})
add_library(sca::collision ALIAS sca_collision)
set_target_properties(sca_collision PROPERTIES EXPORT_NAME collision)
target_include_directories(sca_collision PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sca_collision PUBLIC Eigen3::Eigen PRIVATE fcl yaml-cpp tinyxml2::tinyxml2 $<BUILD_INTERFACE:sca_warnings>)

# The batch kernel's SIMD widths (capsule_batch_*.cpp): each file is compiled
# for its instruction set, without contracting a * b + c into a fused
# multiply-add (-ffp-contract=off, top CMakeLists.txt) so that every width
# rounds like the scalar code, and is called only where the processor has it
# (capsule_batch.cpp). Elsewhere the files compile to nothing. GCC 12's own
# intrinsics headers start many intrinsics from _mm*_undefined_pd() (a value
# initialised with itself), which its -Wmaybe-uninitialized reports in our code
# at -O3 and its -Wuninitialized at -O1 with the sanitizers (scripts/sanitize.sh
# under CI=true, where warnings are errors): both off for these two files only.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mavx2 SCA_COMPILER_HAS_AVX2)
check_cxx_compiler_flag(-mavx512f SCA_COMPILER_HAS_AVX512F)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  if(SCA_COMPILER_HAS_AVX2)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/capsule_batch_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-Wno-maybe-uninitialized;-Wno-uninitialized")
    target_compile_definitions(sca_collision PRIVATE SCA_HAVE_AVX2_KERNEL)
  endif()
  if(SCA_COMPILER_HAS_AVX512F)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/capsule_batch_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-Wno-maybe-uninitialized;-Wno-uninitialized")
    target_compile_definitions(sca_collision PRIVATE SCA_HAVE_AVX512_KERNEL)
  endif()
endif()
