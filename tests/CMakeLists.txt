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
  test_planner_generated.cpp
  test_rod.cpp
  test_eb_inverse.cpp
  test_mechanics_cases.cpp
  test_bridge.cpp
  test_fuzz_regressions.cpp
  test_gripper.cpp
  test_grasp.cpp
  test_grasp_generated.cpp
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

# The browser demo (web/README.md) in Debian's Chromium, driven by playwright-core: make test builds
# the page (make web, which also keeps core/ and ui/ building warning-free with Emscripten) and
# installs playwright-core (web/package-lock.json) first.
find_program(PHSTUDIO_NODE node)
if(PHSTUDIO_NODE)
  add_test(NAME WebStudioInChromium COMMAND ${PHSTUDIO_NODE} --test ${PROJECT_SOURCE_DIR}/web/tests/browser.test.mjs)
  set_tests_properties(WebStudioInChromium PROPERTIES ENVIRONMENT "PHSTUDIO_WEB=${PROJECT_BINARY_DIR}/web" TIMEOUT 1200)
else()
  message(WARNING "node not found: the browser tests are not registered (make deps installs it with emscripten)")
endif()

# The studio's logic without a window (model, camera, scripts, CSV).
add_executable(phstudio_studio_tests test_studio.cpp test_studio_messages.cpp test_camera_json.cpp test_video_schedule.cpp)
target_link_libraries(phstudio_studio_tests PRIVATE phui GTest::gtest GTest::gtest_main)
target_compile_definitions(phstudio_studio_tests PRIVATE PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(phstudio_studio_tests DISCOVERY_TIMEOUT 60)

# The studio in a real window (xvfb-run) and headless (EGL surfaceless), as separate processes.
add_executable(phstudio_window_tests test_studio_window.cpp)
target_link_libraries(phstudio_window_tests PRIVATE phui_model GTest::gtest GTest::gtest_main stb)  # phui_model: the camera maths
target_compile_definitions(phstudio_window_tests PRIVATE PHSTUDIO_EXE="$<TARGET_FILE:phstudio>" PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(phstudio_window_tests phstudio)
gtest_discover_tests(phstudio_window_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# Headless rendering against golden images and semantic checks (no X server).
add_executable(phstudio_render_tests test_render.cpp test_render_camera.cpp)
target_link_libraries(phstudio_render_tests PRIVATE GTest::gtest GTest::gtest_main stb)
target_compile_definitions(phstudio_render_tests PRIVATE PHSTUDIO_EXE="$<TARGET_FILE:phstudio>" PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(phstudio_render_tests phstudio)
gtest_discover_tests(phstudio_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# Video export (render --video through Debian's ffmpeg, checked with ffprobe) and make run without a
# display, headless (no X server).
add_executable(phstudio_video_tests test_video.cpp)
target_link_libraries(phstudio_video_tests PRIVATE GTest::gtest GTest::gtest_main stb nlohmann_json::nlohmann_json)
target_compile_definitions(phstudio_video_tests PRIVATE PHSTUDIO_EXE="$<TARGET_FILE:phstudio>" PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(phstudio_video_tests phstudio)
gtest_discover_tests(phstudio_video_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# The hardware bridge against real rig-sim processes on loopback (docs/bridge-protocol.md).
add_executable(phstudio_bridge_tests test_bridge_processes.cpp)
target_link_libraries(phstudio_bridge_tests PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(phstudio_bridge_tests PRIVATE PHSTUDIO_EXE="$<TARGET_FILE:phstudio>" PHSTUDIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(phstudio_bridge_tests phstudio)
gtest_discover_tests(phstudio_bridge_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# A rig client written from the protocol document alone, in Python's standard library.
find_program(PHSTUDIO_PYTHON3 python3)
if(PHSTUDIO_PYTHON3)
  add_test(NAME BridgeProtocol.APythonClientFromTheDocumentTalksToRigSim
           COMMAND ${PHSTUDIO_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/python/rig_client.py $<TARGET_FILE:phstudio>)
endif()

# The documents' measured figures (docs/*.md, <!-- figures:NAME --> blocks) are what tools/figures.py
# makes from this build's phstudio: re-make them with `make figures` after a change that moves them.
if(PHSTUDIO_PYTHON3)
  add_test(NAME docs_figures_current
           COMMAND ${PHSTUDIO_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/figures.py --check --phstudio $<TARGET_FILE:phstudio>)
  set_tests_properties(docs_figures_current PROPERTIES TIMEOUT 300)
  add_test(NAME figures_script COMMAND ${PHSTUDIO_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/python/figures_test.py)
endif()

# web/fetch-sources.sh derives its deb-src entry from the machine's own apt sources (no mirror in the repo).
add_test(NAME FetchSources.DerivesTheDebSrcEntryFromTheMachinesAptSources
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/shell/fetch_sources_test.sh)
