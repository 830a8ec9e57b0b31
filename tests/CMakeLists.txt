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
)
target_link_libraries(phstudio_tests PRIVATE phcore GTest::gtest GTest::gtest_main)
gtest_discover_tests(phstudio_tests DISCOVERY_TIMEOUT 60)

# The command-line contract, against the real executable in a real child process.
add_executable(phstudio_cli_tests test_cli.cpp)
target_link_libraries(phstudio_cli_tests PRIVATE phcore GTest::gtest GTest::gtest_main)
target_compile_definitions(phstudio_cli_tests PRIVATE
  PHSTUDIO_EXE="$<TARGET_FILE:phstudio>" PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(phstudio_cli_tests phstudio)
gtest_discover_tests(phstudio_cli_tests DISCOVERY_TIMEOUT 60)
