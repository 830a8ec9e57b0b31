# core/: the thesis as code. Pure C++20 on Eigen and nlohmann-json; no GL, windows, sockets or clocks.
# It must also build with Emscripten 3.1.6 (clang 14, libc++ 14).
add_library(phcore STATIC
  quaternion.cpp
  quadrature.cpp
  gauss_lobatto.cpp
  septic.cpp
  drag.cpp
  potential.cpp
  backbone.cpp
  planner.cpp
  guide.cpp
  actuation.cpp
  rod.cpp
  rod_json.cpp
  eb_inverse.cpp
  shape_error.cpp
  scene_json.cpp
  ph_curve.cpp
  ikm.cpp
  ikm_json.cpp
  json_io.cpp
  gl_json.cpp
  validation.cpp
  bridge_protocol.cpp
  bridge_safety.cpp
  bridge_control.cpp
  rig_model.cpp
  bridge_log.cpp
  gripper.cpp
  grasp.cpp
  grasp_approach.cpp
  grasp_optimal.cpp
  grasp_envelope.cpp
  finger_contact.cpp
  grasp_json.cpp
)
target_include_directories(phcore PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phcore PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
