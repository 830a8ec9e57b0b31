#pragma once
// The studio's gripper scene (no ImGui, no GL): a grasp scene, its simulation, and the playback clock
// through the approach and the regulation. ui/grasp_ui.cpp draws it; `phstudio grasp` uses the loader.
#include <string>
#include <vector>

#include "core/grasp_json.hpp"

namespace ph::ui {

// Reads a grasp scene file; its "gripper" and "actuator" paths are relative to the file that names them.
Result<gripper::GraspScene> load_grasp_file(const std::string& path);
// The same from text (path names it in messages and anchors its relative paths).
Result<gripper::GraspScene> load_grasp_text(const std::string& text, const std::string& path);

struct GraspModel {
  std::string path;                 // the scene file
  gripper::GraspScene scene;
  gripper::GraspResult result;
  bool loaded = false;
  double time = 0.0;                // the playback clock: 0 .. approach_time() + regulation's duration
  bool playing = false;
  double speed = 1.0;
  bool pushed = false;              // the push button's own push (replaces the scene's) is in the result
  double approach_time() const;     // the slowest finger's approach (s)
  double end_time() const;
};

// Loads and simulates; "" or why not (the model is left as it was).
std::string grasp_open(GraspModel& m, const std::string& path);
// The "push" button: the scene again with a push of `force` N at the current regulation time (or 1 s
// in, before it) for 1 s; the playback jumps to the push.
std::string grasp_push(GraspModel& m, const Vec3& force);
// Advances the clock by dt when playing (stops at the end).
void grasp_tick(GraspModel& m, double dt);

// What the view shows at the clock: per finger, the desired curve (the APF's during the approach, the
// goal after), the achieved centreline (the contact equilibrium after the approach), in world (x, y, z).
struct GraspFrame {
  bool approaching = true;
  double t_regulation = 0.0;         // s into the regulation (0 during the approach)
  std::vector<std::vector<Vec3>> desired, achieved;
  std::vector<double> fsr;           // N
  std::vector<std::vector<double>> pressures;  // Pa
  Eigen::Vector2d cap_shift = Eigen::Vector2d::Zero();
};
GraspFrame grasp_frame(const GraspModel& m);

// A finger's in-plane point (u, w) in the world at its azimuth, the cap shifted by `shift`.
Vec3 finger_world(const gripper::FingerSpec& f, const Eigen::Vector2d& uw);

// The gripper's state for --dump-state.
OrderedJson grasp_state_json(const GraspModel& m);

}  // namespace ph::ui
