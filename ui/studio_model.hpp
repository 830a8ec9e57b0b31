#pragma once
// The studio's model: the document (scene + arm shape), the planner run, the derived quantities every
// panel reads, the edit actions (shared by the mouse and by --script), and undo/redo. No ImGui, no GL,
// no window: testable on its own and the same in the desktop, headless and browser builds.
#include <functional>
#include <memory>
#include <optional>
#include <span>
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

// The run as a timeline (issue 21): every step computed, as phstudio plan reports it (the PlanStep,
// its backbone left out: 257 samples x 96 bytes, recomputed by scrub_to), the planner's state after it
// (what a restart from there continues) and the time plots' sample. Append-only and shared between the
// run and the undo snapshots: each holds {timeline, steps} and sees the prefix [0, steps). A new step is
// appended in place (even when shared: a snapshot's prefix does not change); only a run whose prefix is
// shorter than the timeline (an edit at a scrubbed step, an undo) and that computes a new step makes a new
// timeline from its prefix (or cuts it in place when nothing else holds it). An undo entry costs no copy.
struct Timeline {
  std::vector<PlanStep> steps;       // steps[i]: phstudio plan's line i (t = i dt)
  std::vector<PlannerState> after;   // the planner's state after steps[i]
  std::vector<TimeSample> samples;   // the time plots' sample of steps[i]
  std::size_t bytes = 0;             // what it holds (timeline_step_bytes summed)
};
// The timeline's cap: past it the run stops with a message (Reset, or export the logs). An hour at the
// default dt = 0.05 s is 72000 steps (docs/studio.md gives the measured bytes a step).
constexpr std::size_t kTimelineCapBytes = std::size_t(512) << 20;
// The bytes one step of the timeline holds: the structs and the heap their vectors own.
std::size_t timeline_step_bytes(const PlanStep& step, const PlannerState& after, const TimeSample& sample);

// Playback speeds in simulated seconds per wall second; kSpeedMax: as many steps as a frame's budget holds.
constexpr double kSpeedMax = 0.0;
constexpr double kPlaybackSpeeds[] = {0.1, 0.25, 0.5, 1.0, 2.0, 5.0, kSpeedMax};
// The most wall time one frame is counted for (s): a frame that hitches (a window drag, a slow step)
// does not make the next one compute seconds of steps; the real-time factor shows the shortfall.
constexpr double kMaxFrameWall = 0.25;

// The achieved real-time factor: simulated over wall seconds, over windows of at least 0.5 s of wall time.
// The playback's accounting over the whole of it: the simulated time the frames' wall time owed
// (speed x wall) is what it simulated, plus what it chose not to (dropped: wall past kMaxFrameWall, the
// owed steps a frame's budget did not hold, the rest when the run ended), plus the remainder carried
// (under one dt): total_owed = total_sim + total_dropped + carry, a test's exact identity.
struct RealTimeMeter {
  double wall = 0.0, sim = 0.0;
  double factor = -1.0;  // the last full window's (-1: none yet)
  double total_wall = 0.0, total_sim = 0.0;  // over the whole playback (--dump-state planner.playback)
  double total_owed = 0.0, total_dropped = 0.0;  // (s; at kSpeedMax nothing is owed or dropped)
  void add(double wall_s, double sim_s, double owed_s = 0.0, double dropped_s = 0.0);
};

struct Run {
  PlannerState planner;
  std::optional<PlanStep> last;
  bool playing = false;
  std::shared_ptr<Timeline> timeline = std::make_shared<Timeline>();
  std::size_t timeline_steps = 0;  // the run's steps: the prefix [0, timeline_steps) of *timeline
  std::size_t timeline_bytes = 0;  // what that prefix holds (timeline_step_bytes summed)
  int playhead = -1;        // the timeline step shown; -1: the scene's start (no step taken)
  double speed = 1.0;       // playback: simulated seconds per wall second (kSpeedMax: max)
  double carry = 0.0;       // playback: the simulated time owed but not yet a whole step (s, < dt)
  std::size_t cap_bytes = kTimelineCapBytes;  // the timeline's cap (a test lowers it)
  bool full = false;        // the timeline reached cap_bytes: the run stops
  RealTimeMeter meter;      // the playback's achieved real-time factor (the UI feeds it)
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
  // A planar actuator (every chamber bends in one plane, math-spec 6): the plane's normal (world), and
  // whether the shape lies in it (control points within 1e-9 L, torsion at round-off).
  std::optional<Vec3> bending_plane;
  bool planar_curve = false;
  double max_torsion = 0.0;           // max |tau| along the arc (1/m)
  std::vector<SepticSolution> branches;  // every septic with this GL polygon (ghost curves), lowest energy first
  int branch = -1;                    // which of them is the shape
  std::vector<std::string> warnings;  // kappa > kappa_max, not realizable, stall, safety [3.61]
  std::optional<StallReport> stall;   // why the run stalled (explain_stall), when it did
  double solve_us = 0.0;              // the last edit's core solve time, set by the caller (a clock is not core's)
};

// The message log (issue 20): the last kLogCap messages, each with its time and severity. A message
// tied to a state (the drag's realizable boundary, each warning of `derived`: a stall, kappa > kappa_max,
// ...) is marked ended when that state ends, and the status bar shows only messages that have not ended.
enum class Severity { info, warning, error };
const char* severity_name(Severity s);  // "info", "warning", "error"
struct LogEntry {
  double time = 0.0;  // seconds since the Unix epoch (the UI's clock; the model has none)
  Severity severity = Severity::info;
  std::string text;
  std::string state;  // "" for a notice; else the state it is tied to: "boundary", "warning:<kind>"
  bool ended = false; // its state has ended (kept in the log, no longer shown in the status bar)
};
constexpr std::size_t kLogCap = 50;
struct MessageLog {
  std::vector<LogEntry> entries;  // oldest first, at most kLogCap
};

// An undo entry: the document and where the planner was (undoing a drag made after a run keeps the
// arm on its base).
struct Snapshot {
  Document doc;
  PlannerState planner;
  std::optional<PlanStep> last;
  std::string scene_path;  // undoing past an opened scene gives back the previous scene's file name
  std::shared_ptr<Timeline> timeline;  // the run as it was: its prefix [0, timeline_steps) (shared; null: empty)
  std::size_t timeline_steps = 0, timeline_bytes = 0;
  int playhead = -1;
  bool at_boundary = false;             // the drag state it returns to, and the messages tied to it
  std::vector<LogEntry> boundary_messages;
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
  bool at_boundary = false;  // the last drag stopped short of its target (drag_reason says why)
  // The last drag: the handle (GL point 1..5, or 6 = the tip direction handle), where it was asked to go,
  // and why it is not there ("" when it is): what the viewport writes next to the handle.
  int drag_handle = -1;
  Vec3 drag_wanted = Vec3::Zero();
  std::string drag_reason;
  // A planar actuator's shape is the planar fit of the planner's (planarize, core/drag.hpp
  // planar_septic_fit): its miss |GL polygon - projected polygon| (m). Above kPlanarFitTolerance L the fit
  // is not used (the planner's shape is shown) and a warning says so.
  double planar_fit_miss = 0.0;
  std::string branch_note;  // the last branch switch, reported ("" when none since the last edit)
  MessageLog log;            // the messages (post_message), state-tied ones synced by sync_state_messages
  double now = 0.0;          // the time new messages get (set by the UI each frame; tests set it)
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
// Drags GL point k (1..5) toward `target` (world) by core/drag.hpp's drag_shape: the preimage moves by
// minimum-norm steps so that the curve's own GL point k goes to the target, base and base direction
// clamped; inextensible: the length stays exactly L. The shape varies continuously with the target (each
// step at most 5 % of |A|; a call is not capped as a whole): no branch is chosen; a straight arm bends; a planar actuator's curve stays in its bending plane
// (the target is projected onto it). Where the target cannot be reached it stops at the nearest shape
// (at_boundary) and drag_reason says why. Returns an error message or "".
std::string drag_point(Studio& s, int k, const Vec3& target, DragKind kind);
// The tip direction handle: turns the tip tangent toward `direction`, the tip point held, length L.
std::string turn_tip(Studio& s, const Vec3& direction);
// The ring's drag: turns the tip toward `point` (where the handle is dragged to), unless `point` is within
// kTipTurnDeadZone L of the tip, where the direction to it flips with any small cursor move: ignored ("").
inline constexpr double kTipTurnDeadZone = 0.05;
inline constexpr double kPlanarFitTolerance = 1e-2;  // of L (0.87 mm on finger_one's 87 mm): a least-squares fit, 1.7e-3 L there
std::string turn_tip_toward(Studio& s, const Vec3& point);
// The direction handle's position: the tip plus 0.25 L along the tip tangent.
Vec3 tip_direction_handle(const Studio& s);
// Switches to another septic with the same GL polygon (a ghost branch): the only way the branch changes.
// Undoable (one undo entry); returns the report, also kept in branch_note ("" when `index` is not a branch).
std::string select_branch(Studio& s, int index);
// The bending plane's normal (world) of a planar actuator (every chamber of every segment at one angle
// phi mod pi: its moment axis sin(phi) d2 - cos(phi) d3, math-spec 6), else nullopt.
std::optional<Vec3> bending_plane_normal(const Scene& scene, const Vec3& base_direction);

void add_obstacle(Studio& s, const Obstacle& o);
void set_obstacle(Studio& s, int index, const Obstacle& o);
void delete_obstacle(Studio& s, int index);
void set_target(Studio& s, const Vec3& p);
std::optional<Error> set_scene(Studio& s, const Scene& scene);  // validated replacement (a panel edit)

// The planner: one step, or reset to the scene's start.
void planner_step(Studio& s);
void planner_reset(Studio& s);

// The timeline (issue 21). planner_step moves the playhead one step forward: along the timeline when it
// is behind its end, else computing a new step (stopping, with a message, at kTimelineCapBytes).
// scrub_to shows timeline step `step` (clamped to -1..size-1; -1 the scene's start): the arm, the base,
// the planner's state and every derived figure exactly as when that step was computed (the backbone
// recomputed from the state before it, kept only if it gives the recorded step bit for bit, i.e. the
// scene is the one it ran in). An edit of the scene at a scrubbed time (scene_edited: obstacles, target,
// a panel edit) drops the steps after the playhead, so the run restarts from there; begin_edit's
// snapshot keeps the whole run, and undo gives it back with its playhead.
void scrub_to(Studio& s, int step);
void planner_step_back(Studio& s);
int timeline_size(const Studio& s);
// The scrubber's label: "start (no step), t = 0.00 s" at the scene's start (playhead -1), else
// "step k of n, t = ... s" (k = playhead + 1), so the start and step 0 (both at t = 0) differ.
std::string timeline_label(const Studio& s);
std::span<const TimeSample> run_samples(const Studio& s);  // the run's prefix of the timeline's samples
// The step shown at simulated time t (the nearest, clamped to the timeline; -1 when it is empty).
int step_at_time(const Studio& s, double t);

// Real-time playback: the planner steps to take this frame, `wall` seconds after the last one (counted
// up to kMaxFrameWall), at `speed` simulated seconds per wall second: whole steps of dt from the owed
// time `carry` + speed wall, the remainder carried to the next frame (0 <= carry < dt). Pure and
// deterministic; kSpeedMax returns -1 (the caller steps as long as its frame budget lasts).
// `dropped` (optional) gets the simulated time the frame's wall past kMaxFrameWall would have owed.
int playback_steps(double wall, double speed, double dt, double& carry, double* dropped = nullptr);
// The carried remainder given up (a pause, a speed change, Reset): counted as dropped (RealTimeMeter).
void drop_carry(Run& r);
// One frame of real-time playback, `wall` seconds after the last: the steps playback_steps owes, each
// after the first only while over_budget() says no (the UI: 33 ms of computing; null: no clock, and max
// then takes one step a frame); the owed time not simulated (over budget, the run ended) is dropped, and
// the meter gets wall, the simulated time, the owed (speed x wall) and the dropped. Not playing: the
// carry is dropped.
void playback_frame(Studio& s, double wall, const std::function<bool()>& over_budget);

// The run's logs for the whole timeline: phstudio plan's JSON Lines (one plan_step_to_json a step, then
// the summary line without planning_time: the studio times no run) and its CSV (plan --format csv).
std::string run_log_jsonl(const Studio& s);
std::string run_log_csv(const Studio& s);

// The shape the planner's state gives (the ROM septic at the current base).
ArmShape planner_shape(const PlanStep& step, const PlannerState& state);

// The arm's shape as the actuator's rod sees it (core/rod.hpp: base at the origin, pointing along +x):
// the septic's Bezier points, the input of the inverse pressures.
std::vector<Vec3> rod_frame_control_points(const Studio& s, const Derived& d);
// A point of the rod frame in the world (the inverse of that transform).
Vec3 rod_to_world(const Studio& s, const Vec3& p);

// The message log. post_message appends (dropping the oldest past kLogCap); with a `state` it is tied
// to that state ("boundary": at_boundary; "warning:<kind>": a warning of derived), and a message tied to
// a state that is not on is ended at once. sync_state_messages ends the messages of the states that
// have ended and posts each warning of `derived` that has begun (a warning still on keeps one entry,
// its text updated in place). update_derived calls it; undo and redo restore the boundary state and
// its messages as they were at the state returned to.
void post_message(Studio& s, Severity severity, const std::string& text, const std::string& state = "");
void sync_state_messages(Studio& s);
// The warning's kind: its text without digits, signs and decimal points (the numbers change, the kind not).
std::string warning_state(const std::string& warning);
// The message the status bar shows: the newest that has not ended (nullptr: none); `others` (optional):
// how many other messages tied to a state that is still on.
const LogEntry* status_message(const Studio& s, int* others = nullptr);
// The longest prefix of text, plus "...", that fits in max_width as measured by width(); the text itself
// when it fits (the status bar's elision; width() is the font's, a test passes its own).
std::string elide(const std::string& text, double max_width, const std::function<double(const std::string&)>& width);

// Numbers as typed (issue 20). A field shows decimal_text(v, k): the shortest decimal that reads back as
// v exactly, in units 10^-k of v's (k = 3: metres shown in mm; k = -5: pascals in bar; 0: as stored);
// parse_decimal(text, k) reads what is typed: the decimal's value times 10^-k rounded once (strtod of the
// text with its exponent shifted), so "38.5" in mm is the double a scene file's 0.0385 reads as, and
// parse_decimal(decimal_text(v, k), k) is v bit for bit. nullopt: not a finite decimal number.
std::string decimal_text(double v, int k = 0);
std::optional<double> parse_decimal(const std::string& text, int k = 0);

// The studio's state as JSON (--dump-state and window.phstudio.state()): length, prescribed_length,
// control_points, gl_polygon, energy, tip, tip_error, planner {step, reached, stalled, collided},
// pressures, warnings, scene.
OrderedJson state_json(const Studio& s);

}  // namespace ph::ui
