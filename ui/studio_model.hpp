#pragma once
// The studio's model: the document (scene + arm shape), the planner run, the derived quantities every
// panel reads, the edit actions (shared by the mouse and by --script), and undo/redo. No ImGui, no GL,
// no window: testable on its own and the same in the desktop, headless and browser builds.
#include <optional>
#include <string>
#include <vector>

#include "core/eb_inverse.hpp"
#include "core/json_io.hpp"
#include "core/ikm.hpp"
#include "core/planner.hpp"
#include "core/septic.hpp"

namespace ph::ui {

// The arm's shape: a septic PH curve [3.3] of length L from the arm's base, with its GL polygon.
struct ArmShape {
  PhCurve curve;                // preimage A_0..A_3, origin = the arm's base
  std::vector<Vec3> polygon;    // its Gauss-Lobatto polygon r_0..r_5 [3.32]
  bool from_planner = true;     // false once the user has edited it
};

// What is saved, loaded, undone and redone.
struct Document {
  Scene scene;
  ArmShape shape;
};

// One sample of the time plots.
struct TimeSample {
  double t = 0.0, energy = 0.0, tip_error = 0.0, clearance = 0.0;
  std::vector<Vec3> control_points;
  std::vector<double> pressures;  // every chamber, in order (Pa)
};

struct Run {
  PlannerState planner;
  std::optional<PlanStep> last;
  bool playing = false;
  int steps_per_frame = 1;
  std::vector<TimeSample> history;
};

// Everything the panels show, recomputed from the document and the run.
struct Derived {
  std::vector<Vec3> control_points;  // p_0..p_7
  double length = 0.0, prescribed_length = 0.0, energy = 0.0;
  std::vector<double> s, kappa, tau;  // along the arc, 129 samples
  std::vector<Vec3> points, tangents, normals;
  double max_kappa = 0.0;
  bool kappa_exceeded = false;        // somewhere kappa > kappa_max
  Vec3 tip = Vec3::Zero(), tip_direction = Vec3::UnitX();
  double tip_error = 0.0;
  std::optional<double> clearance;    // smallest surface distance to an obstacle
  std::optional<InverseSolution> pressures;
  std::string pressure_note;          // why there are no pressures (no actuator, length differs, ...)
  std::vector<SepticSolution> branches;  // every septic with this GL polygon (ghost curves), lowest energy first
  int branch = -1;                    // which of them is the shape
  std::vector<std::string> warnings;  // kappa > kappa_max, not realizable, stall, safety [3.61]
  std::optional<StallReport> stall;   // why the run stalled (explain_stall), when it did
  double solve_us = 0.0;              // the last edit's core solve time, set by the caller (a clock is not core's)
};

// An undo entry: the document and where the planner was (undoing a drag made after a run keeps the
// arm on its base).
struct Snapshot {
  Document doc;
  PlannerState planner;
  std::optional<PlanStep> last;
  std::string scene_path;  // undoing past an opened scene gives back the previous scene's file name
};
struct History {
  std::vector<Snapshot> undo, redo;
};

struct Studio {
  Document doc;
  Run run;
  Derived derived;
  History history;
  std::string scene_path;  // where it was loaded from / saved to
  bool at_boundary = false;  // the last drag stopped at the realizable boundary
  std::optional<IkmSolution> tip_ikm;  // the tip drag's branch, continued while it lasts
};

// A studio on a scene: the shape is the planner's first arm (no step taken).
Studio make_studio(const Scene& scene);

// Recomputes `derived` (call after any change of doc or run).
void update_derived(Studio& s);

// Edits. Each records the document for undo first (a drag records once, at its start: begin_edit).
void begin_edit(Studio& s);
void undo(Studio& s);
void redo(Studio& s);

enum class DragKind { inextensible, free };
// Drags GL point k (1..5) toward `target` (world). Inextensible: the length stays exactly L and the
// drag stops at the realizable boundary (at_boundary). k = 5 (the tip) solves the IKM through the new
// tip point with the current tip direction, then continues the septic. Returns an error message or "".
std::string drag_point(Studio& s, int k, const Vec3& target, DragKind kind);
// Switches to another septic with the same GL polygon (a ghost branch).
void select_branch(Studio& s, int index);

void add_obstacle(Studio& s, const Obstacle& o);
void set_obstacle(Studio& s, int index, const Obstacle& o);
void delete_obstacle(Studio& s, int index);
void set_target(Studio& s, const Vec3& p);
std::optional<Error> set_scene(Studio& s, const Scene& scene);  // validated replacement (a panel edit)

// The planner: one step, or reset to the scene's start.
void planner_step(Studio& s);
void planner_reset(Studio& s);

// The shape the planner's state gives (the ROM septic at the current base).
ArmShape planner_shape(const PlanStep& step, const PlannerState& state);

// The arm's shape as the actuator's rod sees it (core/rod.hpp: base at the origin, pointing along +x):
// the septic's Bezier points, the input of the inverse pressures.
std::vector<Vec3> rod_frame_control_points(const Studio& s, const Derived& d);
// A point of the rod frame in the world (the inverse of that transform).
Vec3 rod_to_world(const Studio& s, const Vec3& p);

// The studio's state as JSON (--dump-state and window.phstudio.state()): length, prescribed_length,
// control_points, gl_polygon, energy, tip, tip_error, planner {step, reached, stalled, collided},
// pressures, warnings, scene.
OrderedJson state_json(const Studio& s);

}  // namespace ph::ui
