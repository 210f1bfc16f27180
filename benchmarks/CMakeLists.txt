find_package(benchmark REQUIRED)
add_executable(bench_step bench_step.cpp)
target_link_libraries(bench_step PRIVATE mnav_core mnav_baselines benchmark::benchmark)
