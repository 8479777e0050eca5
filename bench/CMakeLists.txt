# Benchmarks (not tests: nothing here asserts a time).
#   bench_stages   Google Benchmark micro-benchmarks of the step stages
#   wetdem_bench   whole-run benchmark: one line with ns/particle-step, ms per stage, state hash
add_executable(bench_stages bench_stages.cpp)
target_link_libraries(bench_stages PRIVATE wetdem_core benchmark::benchmark wetdem_warnings)
add_executable(wetdem_bench wetdem_bench.cpp)
target_link_libraries(wetdem_bench PRIVATE wetdem_core wetdem_warnings)
add_executable(ab_force ab.cpp)
target_link_libraries(ab_force PRIVATE wetdem_core wetdem_warnings)
