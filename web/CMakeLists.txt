# The browser build (configured by make web with Emscripten's CMake toolchain; web/README.md):
#   phstudio.js/.wasm/.data + index.html + shell.js  -> PHSTUDIO_WEB_OUT (build/web/)
#   phstudio_bench.js/.wasm (the core benchmarks)    -> the build folder, run under node by make bench-web
set(PHSTUDIO_WEB_OUT ${PROJECT_BINARY_DIR}/web CACHE PATH "where the self-contained page is written")
set(PHSTUDIO_BENCHMARK_DIR "" CACHE PATH "Google Benchmark 1.7.1 sources (Debian source package benchmark)")

add_executable(phstudio_web ${PROJECT_SOURCE_DIR}/app/web_main.cpp)
target_link_libraries(phstudio_web PRIVATE phui)
# The preloaded presets are packed at link time: an edited preset re-links the page.
file(GLOB PHSTUDIO_WEB_ASSETS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/assets/*/*.json)
set_target_properties(phstudio_web PROPERTIES OUTPUT_NAME phstudio RUNTIME_OUTPUT_DIRECTORY ${PHSTUDIO_WEB_OUT}
  LINK_DEPENDS "${PROJECT_SOURCE_DIR}/web/shell.js;${PHSTUDIO_WEB_ASSETS}")
# Link to .js, never .html (Debian's emscripten lacks the HTML minifier): index.html is ours.
target_link_options(phstudio_web PRIVATE
  -sUSE_GLFW=3 -sUSE_WEBGL2=1 -sFULL_ES3=1 -sMIN_WEBGL_VERSION=2 -sMAX_WEBGL_VERSION=2
  -sALLOW_MEMORY_GROWTH=1 -sENVIRONMENT=web -sEXPORTED_RUNTIME_METHODS=UTF8ToString
  -sEXPORTED_FUNCTIONS=_main,_malloc,_free,_phstudio_state,_phstudio_load_scene,_phstudio_open_preset,_phstudio_presets,_phstudio_script,_phstudio_wheel,_phstudio_clipboard,_phstudio_set_clipboard,_phstudio_notify,_phstudio_screenshot
  # SHELL: each --preload-file kept (CMake de-duplicates repeated options)
  "SHELL:--preload-file ${PROJECT_SOURCE_DIR}/assets/scenes@/assets/scenes"
  "SHELL:--preload-file ${PROJECT_SOURCE_DIR}/assets/grasps@/assets/grasps"
  "SHELL:--preload-file ${PROJECT_SOURCE_DIR}/assets/grippers@/assets/grippers"
  "SHELL:--preload-file ${PROJECT_SOURCE_DIR}/assets/actuators@/assets/actuators")
add_custom_command(TARGET phstudio_web POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PROJECT_SOURCE_DIR}/web/index.html ${PROJECT_SOURCE_DIR}/web/shell.js ${PHSTUDIO_WEB_OUT}/
  COMMENT "The page: ${PHSTUDIO_WEB_OUT}/index.html")

# The core benchmarks in WebAssembly, on the same Google Benchmark release as the native ones.
if(EXISTS ${PHSTUDIO_BENCHMARK_DIR}/src/benchmark.cc)
  file(GLOB BENCHMARK_SOURCES ${PHSTUDIO_BENCHMARK_DIR}/src/*.cc)
  list(FILTER BENCHMARK_SOURCES EXCLUDE REGEX "benchmark_main\\.cc$")
  add_library(phstudio_benchmark STATIC ${BENCHMARK_SOURCES} ${PHSTUDIO_BENCHMARK_DIR}/src/benchmark_main.cc)
  target_include_directories(phstudio_benchmark SYSTEM PUBLIC ${PHSTUDIO_BENCHMARK_DIR}/include)
  target_compile_definitions(phstudio_benchmark PUBLIC BENCHMARK_STATIC_DEFINE PRIVATE HAVE_STD_REGEX)
  target_compile_options(phstudio_benchmark PRIVATE -w)
  add_executable(phstudio_bench ${PROJECT_SOURCE_DIR}/tests/bench/bench_ikm.cpp ${PROJECT_SOURCE_DIR}/tests/bench/bench_planner.cpp
                                ${PROJECT_SOURCE_DIR}/tests/bench/bench_mechanics.cpp)
  target_link_libraries(phstudio_bench PRIVATE phcore phstudio_benchmark)
  set_target_properties(phstudio_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_compile_definitions(phstudio_bench PRIVATE PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # node with the real file system (the benchmarks read assets/ from the source tree)
  target_link_options(phstudio_bench PRIVATE -sENVIRONMENT=node -sNODERAWFS=1 -sALLOW_MEMORY_GROWTH=1)
endif()
