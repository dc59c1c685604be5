# benchmarks
add_executable(bench_collision bench_collision.cpp)
target_include_directories(bench_collision PRIVATE ${PROJECT_SOURCE_DIR}/tests/collision)
target_link_libraries(bench_collision PRIVATE sca_collision fcl benchmark::benchmark $<BUILD_INTERFACE:sca_warnings>)
target_compile_definitions(bench_collision PRIVATE SCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
