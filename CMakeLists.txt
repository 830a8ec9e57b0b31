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
option(PHSTUDIO_FUZZ "Build only core/ and the libFuzzer targets (clang; make fuzz)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)

if(EMSCRIPTEN)
  # The browser build (web/README.md): core, ui and the web platform with Debian's Emscripten 3.1.6.
  # Debian's Eigen and nlohmann-json headers, never through -I/usr/include (it would shadow
  # Emscripten's libc): Eigen by its own folder, nlohmann through a folder holding one symlink.
  # nlohmann-json reports parse errors by exception (core/json_io.cpp catches them): WebAssembly's own
  # exception handling, which costs nothing where nothing throws.
  add_compile_options(-fwasm-exceptions)
  add_link_options(-fwasm-exceptions)
  add_library(Eigen3::Eigen INTERFACE IMPORTED)
  set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include/eigen3)
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/system-include)
  file(CREATE_LINK /usr/include/nlohmann ${PROJECT_BINARY_DIR}/system-include/nlohmann SYMBOLIC)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
  set_target_properties(nlohmann_json::nlohmann_json PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${PROJECT_BINARY_DIR}/system-include)
  add_subdirectory(core)
  add_subdirectory(ui)
  add_subdirectory(web)
  foreach(t phcore phui_model phui phstudio_web)  # our code builds warning-free with clang 14 too
    target_compile_options(${t} PRIVATE -Werror)
  endforeach()
  return()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

if(PHSTUDIO_FUZZ)  # make fuzz: core and the fuzz targets, instrumented (tests/fuzz/)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_subdirectory(core)
  add_subdirectory(tests/fuzz)
  return()
endif()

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
