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
  gripper::GraspSim sim;            // the scene, the approaches, the regulation computed so far
  bool loaded = false;
  double time = 0.0;                // the playback clock: 0 .. approach_time() + the regulation's duration
  bool playing = false;
  double speed = 1.0;
  bool pushed = false;              // a push was added live
  double approach_time() const;     // the slowest finger's approach (s)
  double end_time() const;
  double computed_until() const;    // the clock time the regulation is computed to
};

// Loads and starts (goals and approaches); "" or why not (the model is left as it was).
std::string grasp_open(GraspModel& m, const std::string& path);
// The "push" button: a push of `force` N for 1 s from the clock's time in the regulation (1 s in, if
// the clock is still in the approach); what was computed after it is dropped and recomputed.
std::string grasp_push(GraspModel& m, const Vec3& force);
// Advances the clock by dt when playing (stops at the end), computing the regulation up to it, at most
// `max_steps` steps per call: the clock waits for the computation.
void grasp_tick(GraspModel& m, double dt, int max_steps = 40);
// Jumps the clock to t and computes up to it.
void grasp_seek(GraspModel& m, double t);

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

// A finger's in-plane point (u, w) in the world at its azimuth.
Vec3 finger_world(const gripper::FingerSpec& f, const Eigen::Vector2d& uw);

// The gripper's state for --dump-state.
OrderedJson grasp_state_json(const GraspModel& m);

}  // namespace ph::ui
