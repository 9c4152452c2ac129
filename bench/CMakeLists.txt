# Google Benchmark programs share the timing of f(t, y) (rhs_timing.cpp).
add_library(offdyn_bench_util STATIC rhs_timing.cpp)
target_link_libraries(offdyn_bench_util PUBLIC offdyn_builtin benchmark::benchmark)
add_executable(bench_rhs bench_rhs.cpp)
target_link_libraries(bench_rhs PRIVATE offdyn_bench_util)
add_executable(bench_chain bench_chain.cpp)
target_link_libraries(bench_chain PRIVATE offdyn_builtin)
add_executable(bench_line bench_line.cpp)
target_link_libraries(bench_line PRIVATE offdyn_bench_util)
