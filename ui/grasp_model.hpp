#pragma once
// The studio's gripper scene (no ImGui, no GL): a grasp scene, its simulation, and the playback clock
// through the approach and the regulation. ui/grasp_ui.cpp draws it; `phstudio grasp` uses the loader.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/grasp_envelope.hpp"
#include "core/grasp_json.hpp"

namespace ph::ui {

// Reads a grasp scene file; its "gripper" and "actuator" paths are relative to the file that names them.
Result<gripper::GraspScene> load_grasp_file(const std::string& path);
// The same from text (path names it in messages and anchors its relative paths).
Result<gripper::GraspScene> load_grasp_text(const std::string& text, const std::string& path);

// The grasp envelope in the Gripper window (docs/studio.md): the grid of caps around the scene's, one
// whole grasp each (core/grasp_envelope.hpp), computed by worker threads over a copy of the scene as it
// was opened, never the live simulation. A row lands by its index in the grid, so the map does not
// depend on the threads' timing.
struct EnvelopeJob;  // the workers (grasp_model.cpp)
struct GraspEnvelope {
  gripper::EnvelopeSpec spec;                // the sweep the window edits (metres, degrees)
  gripper::EnvelopeSpec computed;            // the sweep of the cells below
  std::vector<gripper::EnvelopeCap> caps;    // the cells, in envelope_caps' order
  std::vector<gripper::EnvelopeRow> rows;    // by the cells' index; meaningful where done
  std::vector<char> done;
  bool cancelled = false;                    // Cancel stopped it: the cells not done stay pending
  int map = 0;                               // the map shown: shape x rim (shape slowest)
  std::shared_ptr<EnvelopeJob> job;          // the running (or finished, not yet joined) workers
  std::vector<std::shared_ptr<EnvelopeJob>> retired;  // cancelled jobs whose cells in flight still run
  std::size_t done_count() const;
  bool running() const;                      // a job has cells left and is not cancelled
};

struct GraspModel {
  std::string path;                 // the scene file
  gripper::GraspScene opened;       // the scene as opened (before any live push): the envelope's base
  gripper::GraspSim sim;            // the scene, the approaches, the regulation computed so far
  bool loaded = false;
  double time = 0.0;                // the playback clock: 0 .. approach_time() + the regulation's duration
  bool playing = false;
  double speed = 1.0;
  bool pushed = false;              // a push was added live
  GraspEnvelope envelope;
  double approach_time() const;     // the slowest finger's approach (s)
  double end_time() const;
  double computed_until() const;    // the clock time the regulation is computed to
};

// Loads and starts (goals and approaches); "" or why not (the model is left as it was). A new scene
// drops the envelope (its gripper and control may differ) and sets the sweep around its cap.
std::string grasp_open(GraspModel& m, const std::string& path);
// Starts `scene` (the path kept): what grasp_open does once the file is read; the envelope is kept.
std::string grasp_start(GraspModel& m, const gripper::GraspScene& scene);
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
  std::vector<double> setpoint;      // each FSR's set point now (N): the hold's during the approach
  std::vector<std::vector<double>> pressures;  // Pa
  Eigen::Vector2d cap_shift = Eigen::Vector2d::Zero();
};
GraspFrame grasp_frame(const GraspModel& m);

// A finger's in-plane point (u, w) in the world at its azimuth.
Vec3 finger_world(const gripper::FingerSpec& f, const Eigen::Vector2d& uw);

// ---- the envelope --------------------------------------------------------------------------------

// A small grid around `scene`'s cap: 5 diameters (+-10 mm) x 3 depths (+-2 mm) at its rim angle and
// shape (a contour cap: a sphere), the scene's push (or none), as one grasp there would run.
gripper::EnvelopeSpec envelope_default(const gripper::GraspScene& scene);
// "" or why the sweep cannot run (the ranges of phstudio grasp-envelope, at most 5000 caps).
std::string envelope_check(const gripper::EnvelopeSpec& spec);
// Reads a sweep from JSON over `base` (script actions): {"diameters": [from, to, count] (mm),
// "depths": [..] (mm), "rims": [..] (deg), "shapes": ["sphere", "ellipsoid"], "push": N,
// "push_direction": deg}; each missing field keeps base's. A one-value sweep may be a number.
Result<gripper::EnvelopeSpec> envelope_spec_from_json(const Json& j, const gripper::EnvelopeSpec& base, const std::string& path);
// Starts computing the envelope of m.envelope.spec: every cell pending, `threads` workers (0: the
// machine's cores, at most 8; in a browser build none: envelope_poll computes a cell per call).
// `after_row` (tests) runs on the worker after each row lands. "" or why not.
std::string envelope_start(GraspModel& m, unsigned threads = 0, std::function<void(std::size_t)> after_row = {});
// Stops taking cells: those in flight finish and land, the others stay pending. Never blocks.
void envelope_cancel(GraspModel& m);
// Moves the rows that have landed into the model (once a frame); joins finished workers.
void envelope_poll(GraspModel& m);
// Blocks until the job has finished (or, cancelled, its cells in flight have), then polls.
void envelope_wait(GraspModel& m);
// The cell nearest `cap` when it lies on the grid (its shape among the sweep's, each of diameter, depth
// and rim within half a step of the grid's range; a one-value axis: within 1 mm or 2.5 deg).
std::optional<std::size_t> envelope_marker(const gripper::EnvelopeSpec& spec, const gripper::CapSpec& cap);
// The map (shape x rim) a cell is drawn on, and the maps' count.
int envelope_map_of(const gripper::EnvelopeSpec& spec, std::size_t cell);
int envelope_map_count(const gripper::EnvelopeSpec& spec);
// The cell at (diameter i, depth j) of map `map`.
std::size_t envelope_cell(const gripper::EnvelopeSpec& spec, int map, int i, int j);
// Clicking a cell: the scene as opened with that cell's cap, restarted (grasp_start). "" or why not.
std::string envelope_open_cell(GraspModel& m, std::size_t cell);
// A row's verdict in one word: "pending", "holds", or its first cause (refusals: theirs).
std::string envelope_verdict(const GraspEnvelope& e, std::size_t cell);
// A cause code in words ("force_band": "force out of band"); unknown codes as they are.
const char* envelope_cause_words(const std::string& cause);
// The causes a map can show, in the legend's order.
const std::vector<std::string>& envelope_causes();
// {state, sweep, caps, done, holds, current (when on the grid), cells: [{index, cap, verdict, ...}]}
OrderedJson envelope_state_json(const GraspModel& m);

// The gripper's state for --dump-state (with the cap and the envelope).
OrderedJson grasp_state_json(const GraspModel& m);

}  // namespace ph::ui
