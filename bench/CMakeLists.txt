add_executable(bench_rhs bench_rhs.cpp)
target_link_libraries(bench_rhs PRIVATE offdyn_builtin benchmark::benchmark)
add_executable(bench_chain bench_chain.cpp)
target_link_libraries(bench_chain PRIVATE offdyn_builtin)
