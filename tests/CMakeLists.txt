find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(phstudio_tests
  test_quaternion.cpp
  test_bernstein.cpp
  test_quadrature.cpp
  test_ph_curve.cpp
  test_ikm.cpp
  test_ikm_properties.cpp
  test_ikm_json.cpp
  test_gauss_lobatto.cpp
  test_septic.cpp
  test_drag.cpp
  test_planner.cpp
  test_rod.cpp
  test_eb_inverse.cpp
  test_mechanics_cases.cpp
)
target_link_libraries(phstudio_tests PRIVATE phcore GTest::gtest GTest::gtest_main)
target_compile_definitions(phstudio_tests PRIVATE PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(phstudio_tests DISCOVERY_TIMEOUT 60)

# The command-line contract, against the real executable in a real child process.
add_executable(phstudio_cli_tests test_cli.cpp)
target_link_libraries(phstudio_cli_tests PRIVATE phcore GTest::gtest GTest::gtest_main)
target_compile_definitions(phstudio_cli_tests PRIVATE
  PHSTUDIO_EXE="$<TARGET_FILE:phstudio>" PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(phstudio_cli_tests phstudio)
gtest_discover_tests(phstudio_cli_tests DISCOVERY_TIMEOUT 60)

# core/ must stay buildable by Debian's Emscripten 3.1.6 (clang 14, libc++ 14): compile every core
# source with em++ (make deps installs it). Debian's emcc needs NODE_PATH for its JS tools.
find_program(PHSTUDIO_EMXX em++)
if(PHSTUDIO_EMXX)
  file(GLOB PHSTUDIO_CORE_SOURCES ${PROJECT_SOURCE_DIR}/core/*.cpp)
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/em-include)
  file(CREATE_LINK /usr/include/nlohmann ${PROJECT_BINARY_DIR}/em-include/nlohmann SYMBOLIC)
  add_test(NAME CoreBuildsWithEmscripten
    COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs
      sh -c "for f in $0 \"$@\"; do ${PHSTUDIO_EMXX} -std=c++20 -Wall -Werror -O0 -I${PROJECT_SOURCE_DIR} -I/usr/include/eigen3 -I${PROJECT_BINARY_DIR}/em-include -c $f -o /dev/null || exit 1; done"
      ${PHSTUDIO_CORE_SOURCES})
else()
  message(WARNING "em++ not found: the test that core/ builds with Emscripten is not registered (make deps installs it)")
endif()

# The studio's logic without a window (model, camera, scripts, CSV).
add_executable(phstudio_studio_tests test_studio.cpp)
target_link_libraries(phstudio_studio_tests PRIVATE phui GTest::gtest GTest::gtest_main)
target_compile_definitions(phstudio_studio_tests PRIVATE PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(phstudio_studio_tests DISCOVERY_TIMEOUT 60)

# The studio in a real window (xvfb-run) and headless (EGL surfaceless), as separate processes.
add_executable(phstudio_window_tests test_studio_window.cpp)
target_link_libraries(phstudio_window_tests PRIVATE GTest::gtest GTest::gtest_main stb)
target_compile_definitions(phstudio_window_tests PRIVATE PHSTUDIO_EXE="$<TARGET_FILE:phstudio>" PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(phstudio_window_tests phstudio)
gtest_discover_tests(phstudio_window_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# Headless rendering against golden images and semantic checks (no X server).
add_executable(phstudio_render_tests test_render.cpp)
target_link_libraries(phstudio_render_tests PRIVATE GTest::gtest GTest::gtest_main stb)
target_compile_definitions(phstudio_render_tests PRIVATE PHSTUDIO_EXE="$<TARGET_FILE:phstudio>" PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(phstudio_render_tests phstudio)
gtest_discover_tests(phstudio_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
