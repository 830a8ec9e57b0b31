// The grasp: every finger's goal and approach, then the force regulation of 5.5.2 under a push on the
// cap (docs/gripper.md, "The grasp").
#include "core/grasp.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "core/validation.hpp"

namespace ph::gripper {
namespace {

using V2 = Eigen::Vector2d;

V2 radial(const FingerSpec& f) { return V2(std::cos(f.azimuth), std::sin(f.azimuth)); }

// The regulator's command at the PI's output u: the hold's pressures moved by u along the regulation's
// direction, within each phalange's range. Thesis mode: the goal's pressures, the proximal one scaled by
// (1 + u) (its pressure swings the whole finger into the cap, so the FSR's force rises with it; scaling
// the distal one too curls the tip under the cap and can lift the pad off it). Optimal mode: p* + u D,
// D on the proximal pressure, scaled so that a unit of u is F_set of force (regulation_direction).
std::vector<double> command(const FingerState& f, const std::vector<RodSegment>& segs, double u) {
  std::vector<double> p;
  for (std::size_t k = 0; k < segs.size(); ++k)
    p.push_back(std::clamp(f.hold[k] + u * f.direction[k], segs[k].pressure_min, segs[k].pressure_max));
  return p;
}

// On the regulator's resolution with error feedback (dither): each period sends the nearest step to the
// command plus the rounding carried from before, so the mean pressure is the command's, not a step's.
std::vector<double> quantized(const std::vector<double>& c, std::vector<double>& carry, double step, const std::vector<RodSegment>& segs) {
  if (!(step > 0)) return c;
  std::vector<double> q(c.size());
  for (std::size_t k = 0; k < c.size(); ++k) {
    q[k] = std::clamp(step * std::round((c[k] + carry[k]) / step), segs[k].pressure_min, segs[k].pressure_max);
    carry[k] += c[k] - q[k];
  }
  return q;
}

// +1 when the command at u is beyond a phalange's range on the side a larger u pushes it, -1 when on the
// side a smaller u pushes it, else 0.
int saturation(const FingerState& f, const std::vector<RodSegment>& segs, double u) {
  int sat = 0;
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const double d = f.direction[k], p = f.hold[k] + u * d;
    if (d == 0) continue;
    if (p > segs[k].pressure_max) sat = d > 0 ? 1 : -1;
    if (p <= segs[k].pressure_min) sat = d > 0 ? -1 : 1;
  }
  return sat;
}

std::vector<RodSegment> pressurised(std::vector<RodSegment> segs, const std::vector<double>& p) {
  for (std::size_t k = 0; k < segs.size(); ++k)
    for (Chamber& c : segs[k].chambers) c.pressure = p[k];
  return segs;
}

ContactInput contact_input(const GraspSim& sim, std::size_t i, double shift) {
  const FingerState& f = sim.state[i];
  ContactInput in;
  in.segments = pressurised(sim.scene.gripper.fingers[i].segments, f.pressures);
  in.base_u = sim.result.fingers[i].goal.base_u;
  in.thickness = sim.scene.gripper.fingers[i].thickness;
  in.cap = &sim.cap;
  in.cap_shift = shift;
  in.creep = f.creep;
  in.contact_stiffness = sim.scene.cap.contact_stiffness;
  return in;
}

// Every finger's contact with the cap moved by d, and the cap's horizontal residual
// R = sum_f H_f e_f + push - k_stem d; its energy E (the fingers' minimised energies, the stem's, less the
// push's work), whose gradient in d is -R; with J, dR/dd (each finger's contact stiffness by a finite
// difference).
V2 cap_residual(GraspSim& sim, const V2& push, const V2& d, double& E, Eigen::Matrix2d* J) {
  constexpr double kShift = 1e-6;
  const double k_stem = sim.scene.cap.stem_stiffness;
  V2 residual = push - k_stem * d;
  E = 0.5 * k_stem * d.squaredNorm() - push.dot(d);
  if (J) *J = -k_stem * Eigen::Matrix2d::Identity();
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    const FingerSpec& spec = sim.scene.gripper.fingers[i];
    const V2 e = radial(spec);
    FingerState& f = sim.state[i];
    f.contact = solve_contact(contact_input(sim, i, d.dot(e)), spec, f.contact.theta);
    residual += f.contact.on_cap.x() * e;
    E += f.contact.energy;
    if (J) {
      const ContactState moved = solve_contact(contact_input(sim, i, d.dot(e) + kShift), spec, f.contact.theta);
      *J += (moved.on_cap.x() - f.contact.on_cap.x()) / kShift * e * e.transpose();
    }
  }
  return residual;
}

// The cap's horizontal equilibrium, R(d) = 0: the minimum of the energy E(d), which exists for any push
// (the stem's term grows without bound). Newton on R with the Jacobian of the step's start, refreshed
// where a step fails or leaves more than half of the residual (a stale chord had crept through 40 steps
// of 0.15 mm, each cutting the residual by 0.5 %, and stopped at 20 mN on a 60 mm cap), in steps of at
// most 0.5 mm, each a descent on E with an Armijo line search; where
// the Newton direction does not descend (the fingers' stiffness not positive), the residual's own (the
// steepest descent on E). So a step always lowers E, and the search ends at an equilibrium.
V2 cap_equilibrium(GraspSim& sim, const V2& push, V2 d, double& residual) {
  Eigen::Matrix2d J;
  double E = 0.0;
  V2 r = cap_residual(sim, push, d, E, &J);
  bool fresh = true;
  for (int it = 0; it < 40 && r.norm() >= 1e-6; ++it) {
    V2 step = -J.fullPivLu().solve(r);
    if (!step.allFinite() || r.dot(step) <= 0) step = r / std::max(-J.trace(), sim.scene.cap.stem_stiffness);  // -grad E . step < 0
    if (step.norm() > 5e-4) step *= 5e-4 / step.norm();
    const std::vector<FingerState> saved = sim.state;
    bool fell = false;
    double En = 0.0;
    V2 rn;
    for (int half = 0; half < 30; ++half, step *= 0.5) {
      rn = cap_residual(sim, push, d + step, En, nullptr);
      if (En <= E - 1e-4 * r.dot(step) || (En <= E && rn.norm() < r.norm())) {
        fell = true;
        break;
      }
      sim.state = saved;
    }
    if (fell) {
      const bool slow = rn.norm() > 0.5 * r.norm();  // the chord no longer contracts: a fresh Jacobian here
      d += step, r = rn, E = En;
      fresh = false;
      if (slow) r = cap_residual(sim, push, d, E, &J), fresh = true;
      continue;
    }
    if (fresh) break;  // no descent even with a fresh Jacobian: at E's minimum to round-off
    r = cap_residual(sim, push, d, E, &J);
    fresh = true;
  }
  residual = r.norm();
  return d;
}

Vec3 push_at(const GraspSim& sim, double t) {
  Vec3 f = Vec3::Zero();
  for (const PushSpec& p : sim.pushes)
    if (t >= p.start && t < p.start + p.duration) f += p.force;
  return f;
}

// A contour of more points than this is resampled to it, uniformly by arc length, keeping its widest
// point: every distance to the cap costs one pass over the meridian, and an image's contour is finer
// than its noise.
constexpr std::size_t kContourSamples = 256;

CapProfile resampled(const CapProfile& cap, std::size_t n) {
  const std::vector<V2>& m = cap.meridian;
  std::vector<double> s(m.size(), 0.0);
  for (std::size_t i = 1; i < m.size(); ++i) s[i] = s[i - 1] + (m[i] - m[i - 1]).norm();
  CapProfile out;
  std::size_t j = 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double target = s.back() * static_cast<double>(k) / static_cast<double>(n - 1);
    while (j + 1 < m.size() && s[j] < target) ++j;
    const double a = s[j] > s[j - 1] ? std::clamp((target - s[j - 1]) / (s[j] - s[j - 1]), 0.0, 1.0) : 0.0;
    out.meridian.push_back(m[j - 1] + a * (m[j] - m[j - 1]));
  }
  const std::size_t w = widest(cap), near = widest(out);  // the opening is the widest point: keep it exact
  out.meridian[near] = m[w];
  return out;
}

// Thesis mode: the regulation holds each finger at its goal's pressures and scales the proximal one.
// A reason found while opening the grasp, with its physical cause.
void note(GraspSim& sim, const char* cause, const std::string& message) {
  sim.approach_causes.push_back(cause);
  sim.approach_messages.push_back(message);
}

void hold_thesis(FingerResult& r, const FingerSpec& fs) {
  r.hold_pressures.clear();
  r.regulation_direction.assign(fs.segments.size(), 0.0);
  for (const SegmentInverse& si : r.goal.pressures.segments) r.hold_pressures.push_back(si.pressures.empty() ? 0.0 : si.pressures[0]);
  r.regulation_direction[0] = r.hold_pressures[0];
}

std::vector<const FingerGoal*> goals_of(const GraspSim& sim) {
  std::vector<const FingerGoal*> goals;
  for (const FingerResult& r : sim.result.fingers) goals.push_back(&r.goal);
  return goals;
}

// The regulation acts on the proximal pressure, as the thesis's (its pressure swings the whole finger into
// the cap, so the FSR's force rises with it over the whole range, on every cap: the plant a PI needs),
// scaled so that a unit of the PI's output is F_set of force to first order: D = F_set / (dFSR/dp_1) e_1.
// (The direction of the least shape change per newton mixes in the distal pressure with the opposite
// sign; it is the better one at the optimum, but as the flesh gives, the contact leaves the FSR's pad
// along it and the FSR's response changes sign: docs/gripper.md.)
std::vector<double> regulation_direction(const std::vector<double>& gradient, const std::vector<double>& hold, double setpoint) {
  std::vector<double> D(hold.size(), 0.0);
  D[0] = gradient.size() == hold.size() && gradient[0] > 0 ? std::min(setpoint / gradient[0], 10 * std::max(hold[0], 1e4)) : hold[0];
  return D;
}

// Optimal mode: each finger's own optimum against the centred cap, then the whole grasp's optimum from
// there (docs/gripper.md). The search is local: the FSR is not monotone in the pressures, so the set
// point is met on several branches of pressures, and the optimum is that of the branch the
// equivalent-curvature pressures [5.15]-[5.16] lead to (moved to the set point along the FSR's
// gradient). Other branches can fit the shape better but sit past the FSR's peak in the proximal
// pressure, where the regulation's plant changes sign (docs/gripper.md).
}  // namespace

// A finger's own optimum on the centred cap, from the equivalent-curvature pressures moved to the set
// point (the branch of the feasible pressures the regulation starts on).
ShapeOptimum finger_optimum(const GraspScene& scene, const CapProfile& cap, const FingerGoal& goal, const FingerSpec& fs) {
  return optimal_pressures(goal, fs, cap, scene.cap.contact_stiffness, scene.control.force_setpoint);
}

namespace {

void hold_optimal(GraspSim& sim) {
  const GraspScene& scene = sim.scene;
  GraspOptimumAt at;
  for (std::size_t i = 0; i < sim.result.fingers.size(); ++i) {
    FingerResult& r = sim.result.fingers[i];
    OptimumAt alone;  // the start alone: moved to the set point, the joint optimum does the rest
    alone.max_iterations = 0;
    r.optimum = optimal_pressures(r.goal, scene.gripper.fingers[i], sim.cap, scene.cap.contact_stiffness, scene.control.force_setpoint, alone);
    at.start.push_back(r.optimum->start_pressures);
    at.theta.push_back(r.optimum->contact.theta);
  }
  at.free_setpoints = !scene.control.equal_setpoints;
  const GraspOptimum o = optimal_grasp(scene, sim.cap, goals_of(sim), at);
  for (std::size_t i = 0; i < sim.result.fingers.size(); ++i) {
    FingerResult& r = sim.result.fingers[i];
    ShapeOptimum& opt = *r.optimum;
    if (o.met) {
      r.setpoint = o.setpoints[i];
      opt.pressures = o.pressures[i];
      opt.error = o.error[i];
      opt.fsr = o.fsr[i];
      opt.force_gradient = o.force_gradient[i];
      opt.contact = o.contacts[i];
      opt.force_met = true;  // the joint optimum meets every set point, whatever the finger's start alone did
    }
    // without the joint optimum (its constraints not restored from this start), each finger keeps its own
    // start at the set point and the PI and the shape loop take it from there: only a finger that alone
    // cannot reach the set point is at the pressure limit
    opt.iterations = o.iterations;
    opt.evaluations += o.evaluations;
    r.hold_pressures = opt.pressures;
    r.regulation_direction = regulation_direction(opt.force_gradient, opt.pressures, r.setpoint);
  }
  if (o.met) sim.cap_shift = o.cap_shift;  // the equilibrium's first guess
}

// The shape loop tracks a slowly moving optimum from the present centres: one tangent step at each norm of
// the continuation (2, 6, 16). Four steps at the last norm alone recovered slowly from a push, which moves
// the optimum far (on the generated caps, 58 of 60 held that way and 59 this way, for 9 % more run time).
constexpr int kTrackingSteps = 1;

// The shape loop: the whole grasp's optimum again at the flesh's present give and the load the cap
// feels besides the fingers and the stem (observed as the last equilibrium's k_stem d - sum_f H_f e_f;
// in the lab, from the cap's measured shift), tracked from the present centres: each centre moves toward
// it by at most kShapeStep a phalange, so the loop is slow beside the PI. While that load is small
// (kQuiet) the set points are the optimum's variables too, and each ramps toward the optimum's. Each PI's
// integral is set on the model, so that its command is at the present set point s to first order,
// g . (p* + u D - p_opt) = s - s_opt (the optimum meets s_opt): the PIs' own drift is not carried over.
// Carrying the present force over instead (g . (p* + u D) = g . p) kept a PI wound up as the flesh gave,
// and it drifted along the fingers' low-gain common mode off the optimum (docs/gripper.md). A move that would need the PI beyond its reach
// is not made.
constexpr double kShapeStep = 3e4;  // Pa a period

// Optimal mode: the PI's output u (a unit is F_set of force to first order) is held within +-kReach of
// the centre. The FSR's force is not monotone in the pressures: past a peak the pad leaves the cap while
// the rest of the finger presses harder (the flesh's give moves a hold toward it), and a PI beyond it
// winds the pressure to its limit and shoves the cap away. The shape loop moves the centre instead.
constexpr double kReach = 1.0;
// A PI at the end of its reach (+kReach) while its finger's force is still below the band has passed
// the FSR's peak: more proximal pressure only shoves the cap away from the pad (the plant's sign has
// turned, typically under a push). The finger then holds its centre (u = 0, its integral reset and not
// integrating: `recovering`) until its force is back in the band, so that it returns to the optimum when
// the disturbance ends instead of cycling up the far side of the peak again.
}  // namespace

bool past_peak(const FingerState& f, const ControlSpec& ctl) {
  return ctl.mode == ControlMode::optimal && f.alpha_i >= kReach && f.fsr < (1.0 - ctl.force_band) * f.setpoint;
}

bool recovering(FingerState& f, const ControlSpec& ctl) {
  if (past_peak(f, ctl)) f.recovering = true, f.alpha_i = 0.0;
  if (f.recovering && (f.setpoint - f.fsr) / f.setpoint <= ctl.force_band) f.recovering = false;
  return f.recovering;
}

namespace {

double pi_output(const ControlSpec& ctl, double u) { return ctl.mode == ControlMode::optimal ? std::clamp(u, -kReach, kReach) : u; }

void reoptimize(GraspSim& sim) {
  GraspOptimumAt at;
  V2 load = sim.scene.cap.stem_stiffness * sim.cap_shift;
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    const FingerState& f = sim.state[i];
    load -= f.contact.on_cap.x() * radial(sim.scene.gripper.fingers[i]);
    at.creep.push_back(f.creep);
    at.start.push_back(f.hold);
    at.theta.push_back(f.contact.theta);
  }
  at.cap_shift = sim.cap_shift;
  for (const FingerState& f : sim.state) at.setpoints.push_back(f.setpoint);
  const double F = sim.scene.control.force_setpoint;
  at.free_setpoints = !sim.scene.control.equal_setpoints && load.norm() <= kQuiet * F;
  at.push = load;
  at.max_iterations = kTrackingSteps;
  const GraspOptimum o = optimal_grasp(sim.scene, sim.cap, goals_of(sim), at);
  if (!o.met) return;  // keep the centres and the set points' targets: the PIs cope, and report a range they cannot
  bool every_move = true;
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    FingerState& f = sim.state[i];
    std::vector<double> hold = f.hold;
    for (std::size_t k = 0; k < hold.size(); ++k) hold[k] += std::clamp(o.pressures[i][k] - hold[k], -kShapeStep, kShapeStep);
    const std::vector<double> D = regulation_direction(o.force_gradient[i], hold, f.setpoint);
    // g . (p_opt - p*) + (s - s_opt), g . D: the command at the present set point s (it ramps toward the
    // optimum's s_opt)
    double gap = f.setpoint - o.setpoints[i], gD = 0.0;
    for (std::size_t k = 0; k < hold.size(); ++k) gap += o.force_gradient[i][k] * (o.pressures[i][k] - hold[k]), gD += o.force_gradient[i][k] * D[k];
    const double alpha = gap / gD;  // F(p* + alpha D) = F(p_opt) + g . (p* + alpha D - p_opt) = s to first order
    if (!(gD > 0) || std::abs(alpha) > kReach) {
      every_move = false;
      continue;
    }
    f.hold = hold;
    f.direction = D;
    f.alpha_i = alpha;
  }
  // the set points' new targets (their mean F_set) only when free and every finger's move was made: a
  // finger left where it was keeps the others' targets too
  if (at.free_setpoints && every_move)
    for (std::size_t i = 0; i < sim.state.size(); ++i) sim.state[i].setpoint_target = o.setpoints[i];
}

// Each set point's step toward its target: the largest step kSetpointSpeed F_set dt, the others scaled
// with it, so that they arrive together and their mean stays the targets' (F_set).
std::vector<double> setpoint_steps(const GraspSim& sim) {
  const ControlSpec& ctl = sim.scene.control;
  double far = 0.0;
  for (const FingerState& f : sim.state) far = std::max(far, std::abs(f.setpoint_target - f.setpoint));
  const double ramp = kSetpointSpeed * ctl.force_setpoint * ctl.dt, scale = far > ramp ? ramp / far : 1.0;
  std::vector<double> steps;
  for (const FingerState& f : sim.state) steps.push_back(scale * (f.setpoint_target - f.setpoint));
  return steps;
}

}  // namespace

namespace {
Result<CapProfile> meridian_of(const CapSpec& cap);
}  // namespace

const char* control_mode_name(ControlMode m) { return m == ControlMode::thesis ? "thesis" : "optimal"; }

Result<CapProfile> cap_profile(const CapSpec& cap) {
  Result<CapProfile> c = meridian_of(cap);
  if (c) index_cap(c.value());
  return c;
}

namespace {
Result<CapProfile> meridian_of(const CapSpec& cap) {
  const double a = 0.5 * cap.diameter, zc = -cap.depth;
  switch (cap.shape) {
    case CapShape::sphere:
      return spherical_cap(a, zc, cap.rim_angle);
    case CapShape::ellipsoid:
      return ellipsoidal_cap(a, cap.height, zc, cap.rim_angle);
    case CapShape::contour: {
      std::vector<Eigen::Vector2d> pts = cap.contour;
      for (Eigen::Vector2d& p : pts) p.y() += zc;
      Result<CapProfile> c = contour_cap(pts);
      if (!c || c->meridian.size() <= kContourSamples) return c;
      return resampled(*c, kContourSamples);
    }
  }
  return Error{"cap.shape", "", "is unknown"};
}
}  // namespace

int GraspSim::steps() const { return static_cast<int>(std::lround(scene.control.duration / scene.control.dt)); }

Result<GraspSim> start_grasp(const GraspScene& scene) {
  Result<CapProfile> cap = cap_profile(scene.cap);
  if (!cap) return cap.error();
  double top = -INFINITY;
  for (const Eigen::Vector2d& p : cap->meridian) top = std::max(top, p.y());
  if (top >= 0)
    return Error{"cap.depth", format_number(scene.cap.depth), "puts the cap's top " + format_rounded(1e3 * top, 4) + " mm above the palm: it must lie below it"};
  GraspSim sim;
  sim.scene = scene;
  sim.cap = *cap;
  if (scene.push) sim.pushes.push_back(*scene.push);
  for (std::size_t i = 0; i < scene.gripper.fingers.size(); ++i) {
    const FingerSpec& fs = scene.gripper.fingers[i];
    const std::string field = "gripper.fingers[" + std::to_string(i) + "]";
    Result<FingerGoal> goal = finger_goal(sim.cap, fs.segments, fs.thickness);
    if (!goal) return Error{field, "", "(" + fs.name + ") " + goal.error().message()};
    if (goal->base_u < scene.gripper.slide_min || goal->base_u > scene.gripper.slide_max)
      return Error{field, format_rounded(goal->base_u, 4) + " m",
                   "(" + fs.name + ") the cap's opening is outside the finger's slide [" + format_rounded(scene.gripper.slide_min, 4) + ", " +
                       format_rounded(scene.gripper.slide_max, 4) + "] m"};
    FingerResult r;
    r.name = fs.name;
    r.length = goal->length;
    r.goal = *goal;
    r.reachable = goal->pressures.achievable;
    if (!r.reachable && scene.control.mode == ControlMode::thesis) note(sim, "pressure_limit", fs.name + ": the goal's pressures are out of range");
    r.approach = approach_finger(r.goal, sim.cap, fs.thickness, scene.approach);
    if (r.approach.min_clearance < 0) {
      sim.result.approach_clear = false;
      if (scene.control.mode == ControlMode::thesis)
        note(sim, "approach_cut", fs.name + ": cut into the cap during the approach by " + format_rounded(-1e3 * r.approach.min_clearance, 3) + " mm");
    }
    // the approach is the desired shape's kinematic path (the APF of [5.18]); in optimal mode the pressures,
    // not the path, close the finger on the cap (the contact's equilibrium is solved from the straight
    // finger, and judged by the flesh's give), so an APF that stalls on a constraint short of the goal, or
    // whose clearance bound dips below zero (by micrometres: it is a bound), is reported, not a failed grasp
    if (!r.approach.converged && scene.control.mode == ControlMode::thesis) note(sim, "approach_stalled", fs.name + ": the approach did not reach the goal");
    r.setpoint = scene.control.force_setpoint;
    if (scene.control.mode == ControlMode::thesis) hold_thesis(r, fs);
    sim.result.fingers.push_back(std::move(r));
  }
  if (scene.control.mode == ControlMode::optimal) {
    hold_optimal(sim);
    for (const FingerResult& r : sim.result.fingers)
      if (!r.optimum->force_met)
        note(sim, "pressure_limit", r.name + ": no pressures in range hold " + format_rounded(scene.control.force_setpoint, 3) +
                                        " N at its FSR (it reaches " + format_rounded(r.optimum->fsr, 3) + " N): the pressure limit");
  }
  for (std::size_t i = 0; i < sim.result.fingers.size(); ++i) {
    const FingerResult& r = sim.result.fingers[i];
    FingerState st;
    st.setpoint = st.setpoint_target = r.setpoint;
    st.hold = r.hold_pressures;
    st.direction = r.regulation_direction;
    st.pressures = command(st, scene.gripper.fingers[i].segments, 0.0);  // the approach hands over to the hold's pressures
    st.carry.assign(scene.gripper.fingers[i].segments.size(), 0.0);
    sim.state.push_back(std::move(st));
  }
  return sim;
}

// The regulation: the PI on each finger's proximal pressure scale holds its FSR at the set point [5.5.2].
void step_grasp(GraspSim& sim) {
  const ControlSpec& ctl = sim.scene.control;
  const double t = static_cast<double>(sim.result.samples.size()) * ctl.dt;
  const double reg = 1.0 - std::exp(-ctl.dt / ctl.regulator_lag), lag = 1.0 - std::exp(-ctl.dt / ctl.fsr_lag);
  const Vec3 push = push_at(sim, t);
  const int period = static_cast<int>(std::lround(ctl.shape_period / ctl.dt));
  if (ctl.mode == ControlMode::optimal && period > 0 && !sim.result.samples.empty() && sim.result.samples.size() % static_cast<std::size_t>(period) == 0)
    reoptimize(sim);
  const std::vector<double> steps = setpoint_steps(sim);
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    FingerState& f = sim.state[i];
    f.setpoint += steps[i];
    const std::vector<RodSegment>& segs = sim.scene.gripper.fingers[i].segments;
    const double e = (f.setpoint - f.fsr) / f.setpoint;
    const double u = f.recovering ? 0.0 : pi_output(ctl, f.alpha_i + ctl.kp * e);
    const std::vector<double> target = quantized(command(f, segs, u), f.carry, ctl.regulator_step, segs);
    for (std::size_t k = 0; k < target.size(); ++k) f.pressures[k] += reg * (target[k] - f.pressures[k]);
  }
  GraspSample sample;
  sim.cap_shift = cap_equilibrium(sim, push.head<2>(), sim.cap_shift, sample.residual);
  sample.t = t;
  sample.cap_shift = sim.cap_shift;
  sample.push = push;
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    FingerState& f = sim.state[i];
    f.fsr += lag * (f.contact.fsr - f.fsr);
    // the flesh's creep toward force / k_creep, first order, exactly over the step (stable for any dt)
    f.creep += (1.0 - std::exp(-ctl.dt / sim.scene.cap.creep_time)) * (f.contact.on_cap.norm() / sim.scene.cap.creep_stiffness - f.creep);
    // anti-windup: no integration further into a saturated range (judged on the command sent next)
    const double e = (f.setpoint - f.fsr) / f.setpoint;
    if (!recovering(f, ctl)) {
      const int sat = saturation(f, sim.scene.gripper.fingers[i].segments, pi_output(ctl, f.alpha_i + ctl.kp * e));
      if (sat > 0) f.in_range = false;
      if (!(sat > 0 && e > 0) && !(sat < 0 && e < 0)) f.alpha_i += ctl.ki * e * ctl.dt;
      f.alpha_i = pi_output(ctl, f.alpha_i);
    }
    f.max_penetration = std::max(f.max_penetration, f.contact.max_penetration);
    sample.fingers.push_back({f.pressures, f.fsr, f.contact.bend, f.contact.nodes, f.setpoint});
  }
  sim.result.samples.push_back(std::move(sample));
  sim.history.push_back(sim.state);
  sim.shift_history.push_back(sim.cap_shift);
}

void rewind_grasp(GraspSim& sim, std::size_t n) {
  if (n + 1 >= sim.result.samples.size()) return;
  sim.result.samples.resize(n + 1);
  sim.history.resize(n + 1);
  sim.shift_history.resize(n + 1);
  sim.state = sim.history.back();
  sim.cap_shift = sim.shift_history.back();
}

void judge_grasp(GraspSim& sim) {
  GraspResult& out = sim.result;
  const ControlSpec& ctl = sim.scene.control;
  out.messages = sim.approach_messages;
  out.causes = sim.approach_causes;
  const auto fail = [&out](const char* cause, const std::string& message) {
    out.holds = false;
    out.causes.push_back(cause);
    out.messages.push_back(message);
  };
  double last_push_end = -1.0;
  for (const PushSpec& p : sim.pushes) last_push_end = std::max(last_push_end, p.start + p.duration);
  out.settle_from = last_push_end >= 0 ? last_push_end + 2.0 : 0.5 * ctl.duration;
  if (!out.samples.empty() && out.samples.back().t < out.settle_from)
    fail("incomplete", "the hold is judged from t = " + format_rounded(out.settle_from, 4) + " s, after the run so far");
  double worst = 0.0, when = 0.0;
  for (const GraspSample& s : out.samples)
    if (s.residual > worst) worst = s.residual, when = s.t;
  if (worst > 1e-3)  // the cap left the grasp
    fail("left_grasp", "the cap's equilibrium was not found at t = " + format_rounded(when, 4) + " s (residual " + format_rounded(worst, 3) + " N): it left the grasp");
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    FingerResult& r = out.fingers[i];
    const FingerState& f = sim.state[i];
    r.pressures = f.pressures;
    r.setpoint = f.setpoint;
    r.contact_force = f.fsr;
    r.contact = f.contact;
    r.in_range = f.in_range;
    r.total_contact_force = 0.0;
    for (double x : r.contact.force) r.total_contact_force += x;
    r.max_force_deviation_after_push = 0.0;
    for (const GraspSample& s : out.samples)
      if (s.t >= out.settle_from)
        r.max_force_deviation_after_push = std::max(r.max_force_deviation_after_push, std::abs(s.fingers[i].fsr - s.fingers[i].setpoint) / s.fingers[i].setpoint);
    if (r.max_force_deviation_after_push > ctl.force_band) {
      fail("force_band", r.name + ": the force left the set point by " + format_rounded(100 * r.max_force_deviation_after_push, 3) + " %");
    }
    r.max_penetration = f.max_penetration;
    if (r.max_penetration > 0.5 * sim.scene.gripper.fingers[i].thickness) {
      fail("through_flesh", r.name + ": went " + format_rounded(1e3 * r.max_penetration, 3) + " mm into the cap: through it, not on it");
    }
    r.achieved_error = shape_error(r.goal, r.contact.nodes);
    if (r.achieved_error > ctl.shape_bound * r.length) {
      fail("shape_bound", r.name + ": its shape left the goal by " + format_rounded(1e3 * r.achieved_error, 3) + " mm, " +
                             format_rounded(100 * r.achieved_error / r.length, 3) + " % of its length (the bound is " + format_rounded(100 * ctl.shape_bound, 3) + " %)");
    }
  }
  // a number that is not finite is never a hold (none has been seen: a contact or equilibrium solve gone wrong)
  bool finite = true;
  for (const GraspSample& smp : out.samples) {
    finite = finite && std::isfinite(smp.residual) && smp.cap_shift.allFinite();
    for (const FingerSample& f : smp.fingers) {
      finite = finite && std::isfinite(f.fsr);
      for (const V2& q : f.nodes) finite = finite && q.allFinite();
    }
  }
  if (!finite) fail("unsolved", "a contact or the cap's equilibrium gave a number that is not finite: no verdict");
  out.holds = out.causes.empty() && !out.samples.empty();  // every reason has its cause: the verdict is exactly their absence
}

bool takes_push(GraspSim& sim, const V2& push, std::string& limit) {
  GraspSim trial = sim;
  double residual = 0.0;
  trial.cap_shift = cap_equilibrium(trial, push, trial.cap_shift, residual);
  if (residual > 1e-3) return limit = "equilibrium", false;
  for (std::size_t i = 0; i < trial.state.size(); ++i) {
    const ContactState& c = trial.state[i].contact;
    if (c.on_cap.norm() <= 0) return limit = trial.result.fingers[i].name + " lost the cap", false;
    if (c.max_penetration > 0.5 * trial.scene.gripper.fingers[i].thickness) return limit = trial.result.fingers[i].name + " went through the flesh", false;
  }
  sim = std::move(trial);
  return true;
}

// The rated load: in each of `directions` horizontal directions, the largest push the held grasp takes
// statically (takes_push). By continuation from no push (doubling from 0.1 N up to the 20 N limit, each
// solve started from the last), then bisection to 1 %.
// One direction's rated load (radians from the thumb's side).
RatedLoad rated_load_at(const GraspSim& held, double angle) {
  constexpr double kMax = 20.0;
  const V2 dir(std::cos(angle), std::sin(angle));
  GraspSim sim = held;
  sim.history.clear();
  sim.shift_history.clear();
  sim.result.samples.clear();  // not read by the static checks: not copied by every trial
  const auto takes = [&](double F, std::string& limit) { return takes_push(sim, F * dir, limit); };
  RatedLoad r{angle, 0.0, ""};
  double lo = 0.0, hi = kMax;
  std::string why;
  for (double F = 0.1; ; F = std::min(2 * F, kMax)) {
    if (!takes(F, why)) {
      hi = F, r.limit = why;
      break;
    }
    lo = F;
    if (F >= kMax) {
      r.limit = "the push limit";
      break;
    }
  }
  while (hi - lo > 0.01 * std::max(hi, 0.1) && r.limit != "the push limit") {
    const double mid = 0.5 * (lo + hi);
    if (takes(mid, why)) lo = mid;
    else hi = mid, r.limit = why;
  }
  r.load = lo;
  return r;
}

std::vector<RatedLoad> rated_load(const GraspSim& held, int directions, int threads) {
  std::vector<RatedLoad> out(static_cast<std::size_t>(std::max(directions, 0)));
  std::atomic<int> next{0};
  const auto work = [&] {
    for (int j; (j = next++) < directions;) out[static_cast<std::size_t>(j)] = rated_load_at(held, 2 * kRodPi * j / directions);
  };
  std::vector<std::thread> others;
  for (int k = 1; k < std::min(threads, directions); ++k) others.emplace_back(work);
  work();
  for (std::thread& t : others) t.join();
  return out;
}

void diagnose_shape(GraspSim& sim) {
  GraspResult& out = sim.result;
  const ControlSpec& ctl = sim.scene.control;
  if (ctl.mode != ControlMode::optimal || std::find(out.causes.begin(), out.causes.end(), "shape_bound") == out.causes.end()) return;
  GraspOptimumAt fresh, centres;  // the flesh as it has given, the cap centred / where it is
  for (const FingerState& f : sim.state) fresh.creep.push_back(f.creep);
  centres.creep = fresh.creep;
  for (const FingerState& f : sim.state) centres.start.push_back(f.hold);
  centres.cap_shift = sim.cap_shift;
  for (const FingerState& f : sim.state) fresh.setpoints.push_back(f.setpoint);
  centres.setpoints = fresh.setpoints;
  fresh.free_setpoints = centres.free_setpoints = !ctl.equal_setpoints;
  const auto worst = [&](const GraspOptimum& o) {
    double w = 0.0;
    for (std::size_t i = 0; i < o.error.size(); ++i) w = std::max(w, o.error[i] / out.fingers[i].length);
    return o.met ? w : HUGE_VAL;
  };
  const GraspOptimum a = optimal_grasp(sim.scene, sim.cap, goals_of(sim), fresh), b = optimal_grasp(sim.scene, sim.cap, goals_of(sim), centres);
  const GraspOptimum& best = worst(a) <= worst(b) ? a : b;
  if (!best.met) return;  // no pressures meet every set point at this give: the messages stand as they are
  for (std::size_t m = 0; m < out.messages.size(); ++m) {
    if (out.causes[m] != "shape_bound") continue;
    for (std::size_t i = 0; i < out.fingers.size(); ++i) {
      FingerResult& r = out.fingers[i];
      if (out.messages[m].rfind(r.name + ": its shape", 0) != 0) continue;
      r.best_error = best.error[i];
      const bool reach = best.error[i] <= ctl.shape_bound * r.length;
      out.messages[m] += "; the best pressures at the flesh's give would leave it " + format_rounded(100 * best.error[i] / r.length, 3) + " % off: " +
                         (reach ? "the regulation lost that optimum" : "the flesh's give puts the bound out of the fingers' reach");
    }
  }
}

Result<GraspResult> simulate_grasp(const GraspScene& scene, int threads) {
  Result<GraspSim> sim = start_grasp(scene);
  if (!sim) return sim.error();
  for (int n = 0; n <= sim->steps(); ++n) step_grasp(sim.value());
  judge_grasp(sim.value());
  diagnose_shape(sim.value());
  if (scene.load_directions > 0) sim.value().result.rated_load = rated_load(sim.value(), scene.load_directions, threads);
  return std::move(sim.value().result);
}

}  // namespace ph::gripper
