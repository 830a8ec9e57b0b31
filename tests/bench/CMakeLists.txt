find_package(benchmark REQUIRED)
add_executable(phstudio_bench bench_ikm.cpp)
target_link_libraries(phstudio_bench PRIVATE phcore benchmark::benchmark benchmark::benchmark_main)
