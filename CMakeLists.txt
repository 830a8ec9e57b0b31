cmake_minimum_required(VERSION 3.20)
project(phstudio VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PHSTUDIO_TESTS "Build the test suite" ON)
option(PHSTUDIO_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
# Every executable lands in build/: build/phstudio, build/phstudio_tests, build/phstudio_bench.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_subdirectory(core)
add_subdirectory(ui)
add_subdirectory(app)

if(PHSTUDIO_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PHSTUDIO_BENCH)
  add_subdirectory(tests/bench)
endif()
