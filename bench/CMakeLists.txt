# Benchmarks (Google Benchmark). Run them all with scripts/bench.sh, which also
# writes bench/RESULTS.json and bench/RESULTS.md.
function(sca_add_bench name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/collision ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE sca_runner sca_control sca_collision fcl benchmark::benchmark
                                        $<BUILD_INTERFACE:sca_warnings>)
  target_compile_definitions(${name} PRIVATE SCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

sca_add_bench(bench_collision)
sca_add_bench(bench_control)
sca_add_bench(bench_environment)
