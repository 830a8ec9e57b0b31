// The grasp: every finger's goal and approach, then the force regulation of 5.5.2 under a push on the
// cap (docs/gripper.md, "The grasp").
#include "core/grasp.hpp"

#include <algorithm>
#include <cmath>

#include "core/validation.hpp"

namespace ph::gripper {
namespace {

using V2 = Eigen::Vector2d;

V2 radial(const FingerSpec& f) { return V2(std::cos(f.azimuth), std::sin(f.azimuth)); }

// The force is regulated on the proximal phalange: its pressure swings the whole finger into the cap,
// so the FSR's force rises with it wherever the contact is. (Scaling the distal one too curls the tip
// under the cap and can lift the pad off it: the force then falls as the pressure rises.)
double scale(std::size_t k, double alpha) { return k == 0 ? 1.0 + alpha : 1.0; }

// The regulator's command: the goal's pressures, the proximal one scaled by (1 + alpha), within each
// phalange's range.
std::vector<double> command(const FingerGoal& goal, const std::vector<RodSegment>& segs, double alpha) {
  std::vector<double> p;
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const double goal_p = goal.pressures.segments[k].pressures.empty() ? 0.0 : goal.pressures.segments[k].pressures[0];
    p.push_back(std::clamp(scale(k, alpha) * goal_p, segs[k].pressure_min, segs[k].pressure_max));
  }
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

// +1 when the proximal command at alpha is above its phalange's maximum, -1 when at or below its
// minimum, else 0 (the distal phalange keeps the goal's pressure).
int saturation(const FingerGoal& goal, const std::vector<RodSegment>& segs, double alpha) {
  const double p = scale(0, alpha) * (goal.pressures.segments[0].pressures.empty() ? 0.0 : goal.pressures.segments[0].pressures[0]);
  return p > segs[0].pressure_max ? 1 : p <= segs[0].pressure_min ? -1 : 0;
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
// sum_f H_f e_f + push - k_stem d; with J, its Jacobian (each finger's contact stiffness by a finite
// difference).
V2 cap_residual(GraspSim& sim, const V2& push, const V2& d, Eigen::Matrix2d* J) {
  constexpr double kShift = 1e-6;
  const double k_stem = sim.scene.cap.stem_stiffness;
  V2 residual = push - k_stem * d;
  if (J) *J = -k_stem * Eigen::Matrix2d::Identity();
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    const FingerSpec& spec = sim.scene.gripper.fingers[i];
    const V2 e = radial(spec);
    FingerState& f = sim.state[i];
    f.contact = solve_contact(contact_input(sim, i, d.dot(e)), spec, f.contact.theta);
    residual += f.contact.on_cap.x() * e;
    if (J) {
      const ContactState moved = solve_contact(contact_input(sim, i, d.dot(e) + kShift), spec, f.contact.theta);
      *J += (moved.on_cap.x() - f.contact.on_cap.x()) / kShift * e * e.transpose();
    }
  }
  return residual;
}

// The cap's horizontal equilibrium: sum_f (finger f's radial force on the cap) e_f + push - k_stem d = 0,
// each finger seeing the cap moved by d . e_f in its plane. Newton in steps of at most 0.5 mm, halved
// until the residual falls.
V2 cap_equilibrium(GraspSim& sim, const V2& push, V2 d, double& residual) {
  Eigen::Matrix2d J;
  V2 r = cap_residual(sim, push, d, &J);
  for (int it = 0; it < 20 && r.norm() >= 1e-6; ++it) {
    V2 step = -J.fullPivLu().solve(r);
    if (!step.allFinite()) break;
    if (step.norm() > 5e-4) step *= 5e-4 / step.norm();
    const std::vector<FingerState> saved = sim.state;
    bool fell = false;
    for (int half = 0; half < 8; ++half, step *= 0.5) {
      Eigen::Matrix2d Jn;
      const V2 rn = cap_residual(sim, push, d + step, &Jn);
      fell = rn.norm() < r.norm();
      if (fell || half == 7) {
        d += step, r = rn, J = Jn;
        break;
      }
      sim.state = saved;
    }
    if (!fell) break;  // no step lowers the residual: the cap is leaving the grasp (judge_grasp says so)
  }
  residual = r.norm();
  return d;
}

// The final centreline's largest distance to the goal curve.
double achieved_error(const FingerResult& r) {
  std::vector<double> s;
  for (int i = 0; i <= 200; ++i) s.push_back(r.length * i / 200.0);
  const std::vector<Vec3> goal = bezier_points_at_arc_lengths(r.goal.control_points, s);
  double worst = 0.0;
  for (const V2& q : r.contact.nodes) {
    double best = INFINITY;
    for (const Vec3& g : goal) best = std::min(best, (g.head<2>() - q).norm());
    worst = std::max(worst, best);
  }
  return worst;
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

}  // namespace

Result<CapProfile> cap_profile(const CapSpec& cap) {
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
    if (!r.reachable) sim.approach_messages.push_back(fs.name + ": the goal's pressures are out of range");
    r.approach = approach_finger(r.goal, sim.cap, fs.thickness, scene.approach);
    if (r.approach.min_clearance < 0) {
      sim.result.approach_clear = false;
      sim.approach_messages.push_back(fs.name + ": cut into the cap during the approach by " + format_rounded(-1e3 * r.approach.min_clearance, 3) + " mm");
    }
    if (!r.approach.converged) sim.approach_messages.push_back(fs.name + ": the approach did not reach the goal");
    FingerState st;
    st.pressures = command(r.goal, fs.segments, 0.0);  // the approach ends on the goal's pressures
    st.carry.assign(fs.segments.size(), 0.0);
    sim.result.fingers.push_back(std::move(r));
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
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    FingerState& f = sim.state[i];
    const std::vector<RodSegment>& segs = sim.scene.gripper.fingers[i].segments;
    const double e = (ctl.force_setpoint - f.fsr) / ctl.force_setpoint;
    const std::vector<double> target = quantized(command(sim.result.fingers[i].goal, segs, f.alpha_i + ctl.kp * e), f.carry, ctl.regulator_step, segs);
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
    const double e = (ctl.force_setpoint - f.fsr) / ctl.force_setpoint;
    const int sat = saturation(sim.result.fingers[i].goal, sim.scene.gripper.fingers[i].segments, f.alpha_i + ctl.kp * e);
    if (sat > 0) f.in_range = false;
    if (!(sat > 0 && e > 0) && !(sat < 0 && e < 0)) f.alpha_i += ctl.ki * e * ctl.dt;
    f.max_penetration = std::max(f.max_penetration, f.contact.max_penetration);
    sample.fingers.push_back({f.pressures, f.fsr, f.contact.bend, f.contact.nodes});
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
  double last_push_end = -1.0;
  for (const PushSpec& p : sim.pushes) last_push_end = std::max(last_push_end, p.start + p.duration);
  out.settle_from = last_push_end >= 0 ? last_push_end + 2.0 : 0.5 * ctl.duration;
  out.holds = out.approach_clear && !out.samples.empty() && out.samples.back().t >= out.settle_from;
  if (!out.samples.empty() && out.samples.back().t < out.settle_from)
    out.messages.push_back("the hold is judged from t = " + format_rounded(out.settle_from, 4) + " s, after the run so far");
  double worst = 0.0, when = 0.0;
  for (const GraspSample& s : out.samples)
    if (s.residual > worst) worst = s.residual, when = s.t;
  if (worst > 1e-3) {  // the cap left the grasp (or the solver lost it)
    out.holds = false;
    out.messages.push_back("the cap's equilibrium was not found at t = " + format_rounded(when, 4) + " s (residual " + format_rounded(worst, 3) + " N): it left the grasp");
  }
  for (std::size_t i = 0; i < sim.state.size(); ++i) {
    FingerResult& r = out.fingers[i];
    const FingerState& f = sim.state[i];
    r.pressures = f.pressures;
    r.contact_force = f.fsr;
    r.contact = f.contact;
    r.in_range = f.in_range;
    r.total_contact_force = 0.0;
    for (double x : r.contact.force) r.total_contact_force += x;
    r.max_force_deviation_after_push = 0.0;
    for (const GraspSample& s : out.samples)
      if (s.t >= out.settle_from)
        r.max_force_deviation_after_push = std::max(r.max_force_deviation_after_push, std::abs(s.fingers[i].fsr - ctl.force_setpoint) / ctl.force_setpoint);
    if (r.max_force_deviation_after_push > 0.1) {
      out.holds = false;
      out.messages.push_back(r.name + ": the force left the set point by " + format_rounded(100 * r.max_force_deviation_after_push, 3) + " %");
    }
    r.max_penetration = f.max_penetration;
    if (r.max_penetration > 0.5 * sim.scene.gripper.fingers[i].thickness) {
      out.holds = false;
      out.messages.push_back(r.name + ": went " + format_rounded(1e3 * r.max_penetration, 3) + " mm into the cap: through it, not on it");
    }
    r.achieved_error = achieved_error(r);
    if (!r.reachable || !r.approach.converged) out.holds = false;
  }
}

Result<GraspResult> simulate_grasp(const GraspScene& scene) {
  Result<GraspSim> sim = start_grasp(scene);
  if (!sim) return sim.error();
  for (int n = 0; n <= sim->steps(); ++n) step_grasp(sim.value());
  judge_grasp(sim.value());
  return std::move(sim.value().result);
}

}  // namespace ph::gripper
