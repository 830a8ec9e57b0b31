#pragma once
// Motion planning of a mobile soft manipulator (math-spec 5, thesis 3.4-3.5): the base moves along the
// planar part of -grad Phi [3.50, 3.57-3.59], the arm is the sliding-mode backbone from the base, and
// its reduced-order model is the septic PH curve through the backbone's GL polygon.
#include <optional>
#include <string>
#include <vector>

#include "core/backbone.hpp"
#include "core/guide.hpp"
#include "core/potential.hpp"
#include "core/rod.hpp"

namespace ph {

enum class RobotKind { mobile, fixed };
// The base law (docs/planner.md): `guided`, the default, moves the holonomic base along the global guide's
// route (core/guide.hpp) with the arm's repulsion reaching it; `thesis` is the thesis's law [3.50,
// 3.57-3.59], the base along -grad Phi at the base, kept to show its local minima.
enum class PlannerMode { guided, thesis };
const char* mode_name(PlannerMode m);

// Scene format v1 (docs/scene-format.md). SI units. World frame: z up, the ground plane is z = base.point.z.
// base.direction is the arm's clamped base direction in the robot frame (x forward along the heading,
// z up); in the world it is R_z(heading) direction, so it turns with the base.
struct Scene {
  struct Robot {
    RobotKind kind = RobotKind::mobile;
    double length = 0.33, kappa_max = 2.0, base_speed = 0.1;  // kappa_max: the bound (max of a profile)
    std::vector<double> kappa_profile;  // kappa_max(s) at s_j = j L / (n - 1) when given as an array
    std::optional<SelfAvoidance> self_avoidance;
    Vec3 base_point = Vec3::Zero(), base_direction = Vec3::UnitX();
    double heading = 0.0;
  } robot;
  struct Target {
    Vec3 point = Vec3::Zero(), velocity = Vec3::Zero();
  } target;
  std::vector<Obstacle> obstacles;
  // The arm's actuators (math-spec 6): what the studio's pressure panel solves for; optional.
  struct Actuator {
    std::string name;
    std::vector<RodSegment> segments;  // their lengths add up to robot.length
  };
  std::optional<Actuator> actuator;
  std::string name;  // a title for the studio and the figures (optional)
  struct Planner {
    PlannerMode mode = PlannerMode::guided;
    double k_att = 2.0, k_rep = 2.0, dt = 0.05;
    int max_steps = 2000;
    double tolerance = 2e-3;   // reached when the tip stays this close to the target ...
    double settle_time = 1.0;  // ... for this long
    int arc_steps = 256;      // backbone steps along the arc
    double approach = 0.1;    // base speed regulation distance (see plan_step)
    double stall_time = 2.0;  // no progress for this long: a stall
  } planner;
};

struct PlannerState {
  int step = 0;
  int rom_curvature_violations = 0;  // steps whose ROM curve broke kRomCurvatureTolerance kappa_max
  Vec3 base = Vec3::Zero();
  double heading = 0.0;
  RomHistory rom;  // the ROM curves of the last step (continuation)
  double best_error = 1e300;
  int best_step = 0;
  bool reached = false, stalled = false, collided = false;
  int collided_step = -1, collided_obstacle = -1;  // the first step whose arm touched an obstacle, and which
  int within_since = -1;   // the first step of the current run of steps within tolerance (-1: none)
  int last_progress = 0;   // the last step that made progress (the tip closer, or the base along a route)
  GuideRoute route;        // the guided planner's current route and when it was planned
  int route_step = -1;
  double best_remaining = 1e300;  // the shortest the route left to go has been since it was planned
  double min_clearance = 1e300;
  double delta_max = 0.0;  // largest curve-to-control-polygon distance seen [3.61]
};

PlannerState initial_state(const Scene& scene);
// The backbone's options of the scene's arm [3.46, 3.52-3.54]: L, kappa_max(s), self-avoidance, k_rep,
// integrated in `steps` arc steps.
BackboneOptions backbone_options(const Scene& scene, int steps);
// The arm's clamped base direction in the world at a heading: R_z(heading) robot.base.direction.
Vec3 world_direction(const Scene& scene, double heading);
// The field at time t: the target and the obstacles moved by their velocities.
PotentialField field_at(const Scene& scene, double t);

// The guided planner's route: `found` (to a pose whose arm reaches the target), `waiting` (only once the
// moving obstacles have passed: the base holds), `none` (no reachable pose reaches: the base goes where
// its arm ends nearest); `unplanned` for the thesis's law and fixed robots (printed as null).
enum class RouteState { unplanned, found, waiting, none };
const char* route_name(RouteState r);  // "found", "waiting", "none"; nullptr for unplanned

struct PlanStep {
  double t = 0.0;
  Vec3 base, target;
  double heading = 0.0;
  PlannerMode mode = PlannerMode::guided;
  double base_speed = 0.0, yaw_rate = 0.0;  // |base velocity| and the yaw rate applied after this step
  Vec3 base_velocity = Vec3::Zero();        // in the ground plane (thesis: along the heading)
  RouteState route = RouteState::unplanned;  // guided: the guide's route after this step's search
  std::vector<Vec3> control_points;         // the ROM curve's 8 points
  // Every verdict is on the reported curve, the ROM septic (the curve plan prints and the studio draws);
  // the backbone's figures stand beside them.
  Vec3 tip;                             // the ROM curve's end point p(1) (its last control point)
  double tip_error = 0.0;               // |tip - target|
  std::optional<double> min_clearance;  // over the ROM curve and the obstacles (none: no obstacles)
  double rom_max_curvature = 0.0;       // of the ROM curve (rom_curvature, 129 samples)
  bool rom_curvature_ok = true;         // within kRomCurvatureTolerance kappa_max(s) everywhere
  Vec3 backbone_tip;                    // the backbone's end p_b(L)
  double backbone_tip_error = 0.0;
  std::optional<double> backbone_min_clearance;  // over the backbone's samples
  double max_curvature = 0.0;           // of the backbone, <= kappa_max
  double length = 0.0, energy = 0.0, sigma_max = 0.0, rom_error = 0.0, polygon_error = 0.0, existence_fraction = 1.0;
  RomKind rom_kind = RomKind::exact;
  bool septic_exact = true;
  Backbone backbone;
};

// One step at t = step dt: field at t, backbone, ROM, errors; then the base update (mobile robots).
// thesis: direction u = -grad_xy Phi(base) / |grad_xy Phi(base)| [3.50], heading atan2(u_y, u_x) [3.58],
// speed v = base_speed sat(e / approach), e = (p_d - p(L)) . T(L) the target's distance ahead of the tip
// along the tip tangent, scaled by sat(clearance / rho0): the base stops before it pushes the arm into an
// obstacle (a stall). guided: the base follows the guide's route (replanned every 5 steps in a moving
// scene; in a still one when the base is pushed a cell off it) at base_speed, holds while the route
// waits on a moving obstacle, then drives the reported tip onto the target (damped Gauss-Newton on
// d tip / d base_xy, the target's velocity fed forward); the arm's clearance, now and 0.5 s ahead,
// pushes the base away from the nearest obstacle below 20 mm (x L / 0.33 m); the heading faces the
// target at up to 1 rad/s (docs/planner.md).
// reached: the tip within tolerance at every step over settle_time, and no collision (which ends the run).
PlanStep plan_step(const Scene& scene, PlannerState& state);

// Why a run stalled (issue 18: a stall explains itself), from the last step's reported arm and field:
// what blocks it, where it is stuck, and what to try. `cause` is one of
//   "out_of_reach"        a fixed base, the target farther from it than the arm's length;
//   "target_in_influence" the target lies within an obstacle's influence range: attraction and
//                          repulsion balance before the tip gets there [2.3.4];
//   "blocked"             obstacles within their influence range of the arm, between it and the target:
//                          the thesis's base follows the field at the base, which they do not reach, and
//                          stops before it pushes the arm into them (a local minimum of APF);
//   "no_route"            (guided, mobile) the guide found no reachable base pose whose arm ends at the
//                          target, and no obstacle is near the arm or the line to the target;
//   "no_progress"         none of these: the tip stopped improving (a local minimum of the field).
struct StallReport {
  std::string cause, reason, suggestion;
  std::vector<int> obstacles;  // the ones named in the reason, nearest the arm first
  Vec3 base = Vec3::Zero(), tip = Vec3::Zero();
  double tip_error = 0.0, best_tip_error = 0.0, best_t = 0.0;
};
StallReport explain_stall(const Scene& scene, const PlannerState& state, const PlanStep& last);

struct PlanSummary {
  bool reached = false, stalled = false, collided = false;
  int steps = 0;
  double final_tip_error = 0.0;           // of the ROM curve's end, as every figure here
  double final_backbone_tip_error = 0.0;  // beside it: the backbone's end
  int rom_curvature_violations = 0;       // steps with rom_curvature_ok false
  std::optional<double> min_clearance;
  double delta_max = 0.0, safety_limit = 0.0;  // [3.61]: rho0 <= 1/kappa_max - Delta_max
  std::vector<int> safety_violations;         // obstacles whose rho0 exceeds the limit
  std::optional<StallReport> stall;           // when stalled: why
  std::string reason;                         // why the run ended, unless reached: the stall's reason, the
                                              // collision (which obstacle, when), or max_steps
  PlannerMode mode = PlannerMode::guided;
  std::optional<double> planning_time;        // wall-clock seconds of the run (set by the app: core has no clock)
};
PlanSummary summarize(const Scene& scene, const PlannerState& state, const PlanStep& last);

// True when the planner should stop after this step (reached, stalled, collided or max_steps).
bool plan_done(const Scene& scene, const PlannerState& state, int max_steps);

}  // namespace ph
