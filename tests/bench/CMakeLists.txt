# Google Benchmark micro-benchmarks (not timed tests): run them by hand, e.g.
#   build/tests/bench/strnav_micro_bench --benchmark_filter=ActiveSet
add_executable(strnav_micro_bench qp_benchmark.cc raycast_benchmark.cc planner_benchmark.cc
               hybrid_benchmark.cc)
target_link_libraries(strnav_micro_bench PRIVATE strnav::optimization strnav::sim
                      strnav::planning benchmark::benchmark)
target_compile_definitions(strnav_micro_bench PRIVATE STRNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
strnav_warnings(strnav_micro_bench)
# Smoke run only: checks the binary works, asserts nothing about speed.
add_test(NAME micro_bench_smoke
         COMMAND strnav_micro_bench --benchmark_min_time=0.001 --benchmark_filter=Cast|/20$)
