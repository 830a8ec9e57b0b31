find_package(benchmark REQUIRED)
add_executable(phstudio_bench bench_ikm.cpp bench_planner.cpp bench_mechanics.cpp bench_grasp.cpp bench_drag.cpp bench_timeline.cpp)
target_link_libraries(phstudio_bench PRIVATE phcore phui_model benchmark::benchmark benchmark::benchmark_main)  # phui_model: the grasp scenes' file loader
target_compile_definitions(phstudio_bench PRIVATE PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
