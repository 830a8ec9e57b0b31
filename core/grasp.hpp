#pragma once
// The three-finger gripper of thesis chapter 5 (math-spec 7), second part: the gripper as data, the
// approach of each finger by the APF of [5.18] with the curvature bound [5.17], the contact of each
// finger (with its thickness) with the cap, the FSR readings, and the force regulation of 5.5.2 under a
// push on the cap. docs/gripper.md is the reference for every model and number here.
//
// Frames as in core/gripper.hpp: the gripper's axis is the world z axis, the palm at z = 0, each finger
// bending in the vertical plane at its azimuth, in-plane coordinates (u, w) = (distance from the axis,
// height). A finger's own rod frame (core/rod.hpp): x along the base tangent (down), y toward the axis.
#include <optional>
#include <string>
#include <vector>

#include "core/gripper.hpp"

namespace ph::gripper {

// ---- the gripper and the scene, as data ------------------------------------------------------------

struct FingerSpec {
  std::string name;
  double azimuth = 0.0;               // rad, about z from +x
  std::vector<RodSegment> segments;   // its phalanges (chamber geometry, material, pressure range)
  double thickness = 0.010;           // the section's height (m): the finger's centreline keeps t/2 off the cap
  double width = 0.016;               // the section's width (m), for drawing
  double fsr_at = 0.05;               // the FSR pad's centre, arc length from the base (m)
  double fsr_diameter = 0.0147;       // its active diameter (m): Interlink FSR 402
};

struct GripperSpec {
  std::string name;
  double palm_radius = 0.045;                  // m, for drawing and the slides' outer end
  double slide_min = 0.010, slide_max = 0.040; // each finger's base slides radially to the cap's opening (m)
  std::vector<FingerSpec> fingers;
};

enum class CapShape { sphere, ellipsoid, contour };

struct CapSpec {
  CapShape shape = CapShape::sphere;
  double diameter = 0.045;        // m, at the widest point
  double height = 0.0;            // ellipsoid: the vertical semi-axis c (m); sphere: the radius
  double rim_angle = 2.3;         // rad from the top: past pi/2 the rim curls under the widest point
  double depth = 0.032;           // the widest point's depth below the palm (m): where the arm holds the gripper
  std::vector<Eigen::Vector2d> contour;  // contour: (rho, z) relative to the widest point's height, top first
  double contact_stiffness = 2.0e5;      // Winkler modulus of the cap's flesh (N/m per m of finger)
  double creep_stiffness = 400.0;        // its slow give under a finger's force (N/m)
  double creep_time = 2.0;               // s
  double stem_stiffness = 150.0;         // the stem's lateral stiffness (N/m): the cap is still attached
};

enum class ControlMode {
  optimal,  // the pressures chosen for the shape under contact, the force regulated along the least shape change
  thesis,   // 5.5.2 as the thesis does it: the goal's pressures, the proximal one scaled by the PI
};
const char* control_mode_name(ControlMode m);

struct ControlSpec {
  ControlMode mode = ControlMode::optimal;
  double shape_bound = 0.05;     // a finger's achieved error may be at most this fraction of its length
  double force_band = 0.10;      // the FSR within this fraction of the set point over the hold's window
  double shape_period = 0.5;     // s between the shape loop's re-optimisations at the cap's state (optimal mode; 0: never)
  double force_setpoint = 0.5;   // N, each finger's FSR (optimal mode, unless equal_setpoints: the set points' mean)
  bool equal_setpoints = false;  // optimal mode: every finger at force_setpoint (else the set points are chosen with the pressures)
  double kp = 0.5, ki = 5;     // PI on the pressure scale (dimensionless, per relative force error; 1/s)
  double regulator_lag = 0.03;   // s, first order (the rig model's)
  double regulator_step = 6000;  // Pa: 0.06 bar resolution (Table 5.2)
  double fsr_lag = 0.05;         // s
  double dt = 0.02;              // s
  double duration = 8.0;         // s of regulation after the approach
};

struct ApproachSpec {
  double speed = 0.05;          // V, m/s: the control points' sliding-mode speed
  double boundary = 0.002;      // the boundary layer (m): speed V |e| / boundary inside it
  double dt = 0.005;            // s
  double tolerance = 1e-4;      // m: every control point this close to its target
  int max_steps = 2000;
  double kappa_headroom = 0.05; // kappa_max = max(the hat's offset curvature, (1 + headroom) x the goal's largest) [5.17]
};

struct PushSpec {
  double start = 3.0, duration = 1.0;  // s into the regulation
  Vec3 force = Vec3(-1.0, 0.0, 0.0);   // N on the cap (horizontal; the stem carries vertical loads)
};

struct GraspScene {
  std::string name;
  GripperSpec gripper;
  CapSpec cap;
  ControlSpec control;
  ApproachSpec approach;
  std::optional<PushSpec> push;
  int load_directions = 8;  // the rated load's directions (0: none)
};

// The cap's meridian (rho, z) in the gripper's frame.
Result<CapProfile> cap_profile(const CapSpec& cap);

// ---- the approach: APF [5.18] on each finger's control points ---------------------------------------

struct ApproachFrame {
  double t = 0.0;
  std::vector<Vec3> control_points;  // (u, w, 0), the septic's 8
  Preimage preimage{};               // its w
  double potential = 0.0;            // sum_k Phi(p_k) [5.18]
  double max_error = 0.0;            // max_k |p_k - p_dk| (m)
  double max_curvature = 0.0;        // of the curve (1/m), <= kappa_max
  double clearance = 0.0;            // the centreline's closest approach to the cap minus t/2 (m): a lower bound
};

struct Approach {
  std::vector<ApproachFrame> frames;  // the first is the straight finger at rest
  double kappa_max = 0.0;
  bool converged = false;
  double min_clearance = 0.0;         // over every frame
  int constrained_steps = 0;          // steps the curvature bound or the cap slid along
};

// Phi(p_k) = |p_dk - p_k| sum_{j != k} 1 / |p_dj - p_k| [5.18] and its gradient in p_k.
double apf_potential(const std::vector<Vec3>& targets, std::size_t k, const Vec3& p);
Vec3 apf_gradient(const std::vector<Vec3>& targets, std::size_t k, const Vec3& p);

// From the straight finger to the goal: each control point moves at the sliding-mode velocity
// -V sat(|e_k| / boundary) grad Phi_k / |grad Phi_k|; the PH preimage follows by least squares through
// the control points' Jacobian, then is scaled to the exact length L. Where a step would exceed
// kappa_max [5.17] or bring the finger closer to the cap than t/2, the velocity slides along that
// constraint (its violating component removed); a step still violating it is halved.
Approach approach_finger(const FingerGoal& goal, const CapProfile& cap, double thickness, const ApproachSpec& spec);

// ---- contact: the finger as an inextensible chain against the cap ----------------------------------

struct ContactInput {
  std::vector<RodSegment> segments;  // with the pressures applied
  double base_u = 0.0;               // the finger's base, distance from the axis
  double thickness = 0.010;
  const CapProfile* cap = nullptr;
  double cap_shift = 0.0;            // the cap's displacement toward this finger, in its plane (m)
  double creep = 0.0;                // how far the flesh under this finger has given (m)
  double contact_stiffness = 2e5;
  Vec3 tip_force = Vec3::Zero();     // in the rod frame (x down, y toward the axis): for tests
  double element = 0.002;            // target element length (m)
};

struct ContactState {
  std::vector<double> theta;         // the elements' tangent angles in the rod frame
  std::vector<Eigen::Vector2d> nodes;  // (u, w) of the nodes, base first, tip last
  std::vector<double> s;             // their arc lengths
  std::vector<double> force;         // each node's normal contact force (N)
  double fsr = 0.0;                  // the normal force on the FSR pad (N)
  Eigen::Vector2d on_cap = Eigen::Vector2d::Zero();  // the finger's total force on the cap (u, w), N
  std::vector<double> bend;          // each phalange's mean curvature (1/m): the bend sensor
  double max_penetration = 0.0;      // the deepest node's delta (m): a flesh's give is well under t/2
  double energy = 0.0;               // the minimised energy at the equilibrium (J): its derivative in the cap's shift is minus the force on the cap
  int iterations = 0;
  bool converged = false;
};

// The equilibrium of the finger under its pressures and the cap's contact, a Winkler foundation of
// modulus k on the cap's surface offset by t/2: minimises sum 1/2 (dtheta_j - dtheta*_j)^2 / C_j +
// sum 1/2 k w_i delta_i^2 - F.x_tip by damped Newton, warm-started from `start` when it fits.
ContactState solve_contact(const ContactInput& in, const FingerSpec& finger, const std::vector<double>& start = {});

// ---- the optimal pressures: the shape under contact (the thesis's future work, section 5.6) ---------

struct ShapeOptimum {
  std::vector<double> pressures;        // p*, per phalange (Pa)
  std::vector<double> force_gradient;   // g = dFSR/dp at p* (N per Pa)
  double error = 0.0;                   // the equilibrium's largest distance to the goal at p* (m)
  double fsr = 0.0;                     // the FSR there (N)
  bool force_met = false;               // the set point reached within the pressure range (to 0.1 %)
  std::vector<double> start_pressures;  // the warm start: the goal's pressures moved to the set point
  double start_error = 0.0;             // its shape error (m)
  double equivalent_error = 0.0;        // the shape error at the equivalent-curvature pressures [5.15]-[5.16] themselves (m)
  int iterations = 0, evaluations = 0;  // tangent steps; contact solves
  ContactState contact;                 // the equilibrium at p*
};

// The pressures whose equilibrium against the cap (centred, its flesh fresh) is closest to the goal in
// a q-norm of the nodes' distances (q raised 2 -> 6 -> 16 by continuation, approaching the largest
// distance), subject to FSR = force_setpoint and the pressure range: warm-started from the
// equivalent-curvature pressures moved to the set point along the force's gradient, then Gauss-Newton
// steps tangent to the force constraint (Levenberg-damped, bounds held), each restored to the set point.
// It keeps the warm start where that is better on the largest distance.
// `at`: the cap's state it is chosen for, and the start (the goal's pressures [5.15]-[5.16] when empty).
struct OptimumAt {
  double cap_shift = 0.0;            // the cap's displacement toward the finger, in its plane (m)
  double creep = 0.0;                // the flesh's give under it (m)
  std::vector<double> start;         // pressures to start from (Pa); empty: the equivalent-curvature ones
  std::vector<double> theta;         // a contact's angles to warm-start the solves from
  int max_iterations = 40;           // tangent steps
};
ShapeOptimum optimal_pressures(const FingerGoal& goal, const FingerSpec& finger, const CapProfile& cap, double contact_stiffness,
                               double force_setpoint, const OptimumAt& at = {});

// The whole grasp's optimum: every finger's pressures and the cap's horizontal shift d, minimising the
// fingers' shape errors (the same q-norm) subject to each FSR at the set point, the cap's equilibrium
// sum_f H_f e_f + push - k_stem d = 0 (no push: a steady hold) and the pressure ranges. Equal FSR forces
// leave the fingers' horizontal loads unbalanced (the thumb against two fingers at +-150 deg), so the cap
// sits off the goals' axis: the optimum chooses the pressures for where the cap then is.
struct GraspOptimumAt {
  Eigen::Vector2d cap_shift = Eigen::Vector2d::Zero();  // start (m)
  std::vector<double> creep;                            // each finger's flesh give (m); empty: none
  Eigen::Vector2d push = Eigen::Vector2d::Zero();       // a horizontal load on the cap (N)
  std::vector<std::vector<double>> start;               // pressures to start from; empty: the equivalent-curvature ones
  std::vector<std::vector<double>> theta;               // contacts to warm-start from
  int max_iterations = 40;                              // tangent steps (per stage of the continuation)
  bool continuation = true;                             // the objective's norm raised from 2 (false: at the last norm only)
  std::vector<double> setpoints;                        // each finger's FSR set point (N), or the free ones' start; empty: control.force_setpoint
  bool free_setpoints = false;                          // the set points variables too, their mean control.force_setpoint
};
struct GraspOptimum {
  std::vector<std::vector<double>> pressures;        // per finger (Pa)
  std::vector<std::vector<double>> force_gradient;   // per finger dFSR/dp (N per Pa)
  Eigen::Vector2d cap_shift = Eigen::Vector2d::Zero();
  std::vector<double> error, fsr, setpoints;          // per finger (m, N, N)
  bool met = false;                                   // every FSR at its set point and the cap in equilibrium
  int iterations = 0, evaluations = 0;
  std::vector<ContactState> contacts;
};
GraspOptimum optimal_grasp(const GraspScene& scene, const CapProfile& cap, const std::vector<const FingerGoal*>& goals, const GraspOptimumAt& at = {});

// A finger's own optimum on the centred cap, the grasp's start for it (grasp.cpp).
ShapeOptimum finger_optimum(const GraspScene& scene, const CapProfile& cap, const FingerGoal& goal, const FingerSpec& finger);

// A finger's centreline (u, w) nodes: their largest distance to the goal curve (m).
double shape_error(const FingerGoal& goal, const std::vector<Eigen::Vector2d>& nodes);

// ---- the grasp ---------------------------------------------------------------------------------------

struct FingerSample {
  std::vector<double> pressures;     // applied (Pa), per phalange
  double fsr = 0.0;                  // the FSR's reading (filtered), N
  std::vector<double> bend;          // the bend sensors, 1/m
  std::vector<Eigen::Vector2d> nodes;  // the centreline (u, w)
  double setpoint = 0.0;             // its set point at this step (N)
};

struct GraspSample {
  double t = 0.0;
  Eigen::Vector2d cap_shift = Eigen::Vector2d::Zero();  // the cap's horizontal displacement (m)
  double residual = 0.0;             // the cap's equilibrium residual (N): 0 when it was found
  Vec3 push = Vec3::Zero();
  std::vector<FingerSample> fingers;
};

struct FingerResult {
  std::string name;
  double length = 0.0;
  FingerGoal goal;
  Approach approach;
  std::vector<double> pressures;       // at the end (Pa)
  double contact_force = 0.0;          // the FSR at the end (N)
  double total_contact_force = 0.0;    // every node's, at the end (N)
  bool reachable = false;              // the goal's pressures within the range
  bool in_range = true;                // the regulation never asked beyond the range
  double max_force_deviation_after_push = 0.0;  // |F - s| / s (s: each step's set point) after the settling window
  double achieved_error = 0.0;         // the final equilibrium's largest distance to the goal curve (m)
  // optimal mode, where a finger's shape fails its bound (simulate_grasp): the whole grasp's best pressures at
  // the flesh's final give put it this far from its goal (m); above the bound, the flesh's give puts the
  // shape out of the fingers' reach, below it the regulation lost the optimum
  std::optional<double> best_error;
  std::vector<double> hold_pressures;  // the regulation's centre (Pa): the optimum's, or the goal's (thesis)
  std::vector<double> regulation_direction;  // Pa per unit of the PI's output: s d (s its set point), or the goal's proximal pressure (thesis)
  std::optional<ShapeOptimum> optimum; // the optimal pressures (mode optimal)
  double setpoint = 0.0;               // its FSR's set point (N): the hold's after start_grasp, the last step's after judge_grasp
                                       // (control.force_setpoint in thesis mode and with control.equal_setpoints)
  double max_penetration = 0.0;        // the deepest a node went into the flesh over the regulation (m)
  ContactState contact;                // the final equilibrium
};

// The largest horizontal push the held grasp takes statically in one direction, and what bounds it.
struct RatedLoad {
  double angle = 0.0;   // rad about z from +x: the push's direction
  double load = 0.0;    // N
  std::string limit;    // "<finger> lost the cap", "<finger> went through the flesh", "equilibrium", "the push limit"
};

struct GraspResult {
  std::vector<FingerResult> fingers;
  std::vector<GraspSample> samples;    // every regulation step
  double settle_from = 0.0;            // the window the hold is judged on starts here (s)
  bool approach_clear = true;          // no finger ever penetrated the cap during the approach
  bool holds = false;
  std::vector<std::string> messages;   // why not, when it does not
  std::vector<std::string> causes;     // each message's physical cause: pressure_limit, approach_cut, approach_stalled,
                                       // force_band, shape_bound, through_flesh, left_grasp, incomplete (and
                                       // unsolved: a number not finite, never seen)
  std::vector<RatedLoad> rated_load;   // per direction, at the end of the run (simulate_grasp)
};

// Every finger's goal and approach, then the regulation with the push. Refuses a cap the fingers
// cannot reach or whose opening is outside the slides.
// `threads`: the rated load's directions computed on that many threads (each direction on its own, so
// the result does not depend on it).
Result<GraspResult> simulate_grasp(const GraspScene& scene, int threads = 1);

// The same, a step at a time (the studio runs the regulation with its clock and pushes live).
struct FingerState {
  double alpha_i = 0.0;             // the PI's integral (the proximal pressure's scale - 1)
  double fsr = 0.0;                 // the FSR's filtered reading (N)
  double creep = 0.0;               // how far the flesh under the finger has given (m)
  std::vector<double> pressures;    // applied (Pa)
  std::vector<double> carry;        // the quantizer's rounding carried (Pa)
  ContactState contact;             // the last equilibrium (its theta: the next one's warm start)
  double max_penetration = 0.0;     // over the regulation so far (m)
  bool in_range = true;
  bool recovering = false;          // past the FSR's peak: held at the centre until its force is back in the band
  double setpoint = 0.0;            // its FSR's set point (N)
  double setpoint_target = 0.0;     // where the shape loop moves it, at kSetpointSpeed (grasp.cpp)
  std::vector<double> hold;         // the regulation's centre now (Pa): p* at the cap's last state, or the goal's (thesis)
  std::vector<double> direction;    // Pa per unit of the PI's output
};

// Optimal mode (control.equal_setpoints false): the shape loop chooses the set points' targets with the
// pressures while the cap feels nothing besides the fingers and the stem (its observed load at most
// kQuiet x force_setpoint): they are the steady hold's; under a larger load (a push, the PIs' to take)
// the targets stay as they were. The set points ramp toward their targets together, the farthest at
// kSetpointSpeed x force_setpoint per second, so that each PI follows within a few per cent (a step of
// 10 % of force_setpoint each period took the FSRs 11 % off their set points) and their mean stays
// force_setpoint.
inline constexpr double kQuiet = 0.1;
inline constexpr double kSetpointSpeed = 0.1;

struct GraspSim {
  GraspScene scene;
  CapProfile cap;
  GraspResult result;                        // the fingers' goals and approaches, the samples so far
  std::vector<std::string> approach_messages, approach_causes;
  std::vector<PushSpec> pushes;              // the scene's and any added live
  std::vector<FingerState> state;            // after the last sample
  Eigen::Vector2d cap_shift = Eigen::Vector2d::Zero();
  std::vector<std::vector<FingerState>> history;  // the state after each sample (to rewind)
  std::vector<Eigen::Vector2d> shift_history;
  int steps() const;                         // the regulation's sample count for the scene's duration
};

Result<GraspSim> start_grasp(const GraspScene& scene);
// Optimal mode, after judge_grasp: where a finger failed the shape bound, the whole grasp's optimum at the
// flesh's final give (from the equivalent-curvature start and from the present centres, the better), each
// finger's best_error, and its shape_bound message saying which of the two it is (grasp.cpp).
void diagnose_shape(GraspSim& sim);
// Optimal mode: whether a finger's PI, at the end of its reach with its force still below the band, has
// passed the FSR's peak (it then holds its centre until its force is back in the band: grasp.cpp).
bool past_peak(const FingerState& f, const ControlSpec& ctl);
// The supervisor, after each FSR reading: a finger past the peak starts recovering (its integral reset);
// one recovering stops once its force is back within the band (or above the set point). Whether it is
// recovering now: then it holds its centre, u = 0, and does not integrate.
bool recovering(FingerState& f, const ControlSpec& ctl);
// One regulation step: appends result.samples' next sample.
void step_grasp(GraspSim& sim);
// Back to the state after sample n (later samples dropped).
void rewind_grasp(GraspSim& sim, std::size_t n);
// The result's verdict from the samples so far: holds, messages, each finger's final numbers. The hold
// is judged from 2 s after the last push (over the last half of the run without one).
void judge_grasp(GraspSim& sim);
// Whether the grasp as it stands (its pressures and the flesh's give frozen) takes a static horizontal
// push on the cap (N): the cap's equilibrium found from sim's shift, every finger still on the cap and
// none deeper than t/2 into its flesh. On success sim moves to that equilibrium (a continuation's step);
// otherwise sim is unchanged and `limit` names what gave way.
bool takes_push(GraspSim& sim, const Eigen::Vector2d& push, std::string& limit);
// The rated load of the grasp as it stands, per direction: see grasp.cpp.
std::vector<RatedLoad> rated_load(const GraspSim& held, int directions, int threads = 1);

}  // namespace ph::gripper
