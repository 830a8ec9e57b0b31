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

// +1 when the command at alpha exceeds some phalange's maximum, -1 when every one is at or below its
// minimum, else 0.
int saturation(const FingerGoal& goal, const std::vector<RodSegment>& segs, double alpha) {
  bool all_low = true;
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const double p = scale(k, alpha) * (goal.pressures.segments[k].pressures.empty() ? 0.0 : goal.pressures.segments[k].pressures[0]);
    if (p > segs[k].pressure_max) return 1;
    all_low = all_low && p <= segs[k].pressure_min;
  }
  return all_low ? -1 : 0;
}

std::vector<RodSegment> pressurised(std::vector<RodSegment> segs, const std::vector<double>& p) {
  for (std::size_t k = 0; k < segs.size(); ++k)
    for (Chamber& c : segs[k].chambers) c.pressure = p[k];
  return segs;
}

struct FingerRun {
  const FingerSpec* spec = nullptr;
  FingerGoal goal;
  double alpha_i = 0.0, fsr = 0.0, creep = 0.0;
  std::vector<double> pressures;
  std::vector<double> carry;  // the quantizer's rounding carried (Pa)
  std::vector<double> theta;  // the last equilibrium (warm start)
  ContactState contact;
  bool in_range = true;
};

ContactInput contact_input(const FingerRun& f, const CapProfile& cap, const CapSpec& cs, double shift) {
  ContactInput in;
  in.segments = pressurised(f.spec->segments, f.pressures);
  in.base_u = f.goal.base_u;
  in.thickness = f.spec->thickness;
  in.cap = &cap;
  in.cap_shift = shift;
  in.creep = f.creep;
  in.contact_stiffness = cs.contact_stiffness;
  return in;
}

// The cap's horizontal equilibrium: sum_f (finger f's radial force on the cap) e_f + push - k_stem d = 0,
// each finger seeing the cap moved by d . e_f in its plane; Newton with each finger's contact stiffness
// by a finite difference.
V2 cap_residual(std::vector<FingerRun>& fingers, const CapProfile& cap, const CapSpec& cs, const V2& push, const V2& d, Eigen::Matrix2d* J) {
  constexpr double kShift = 1e-6;
  V2 residual = push - cs.stem_stiffness * d;
  if (J) *J = -cs.stem_stiffness * Eigen::Matrix2d::Identity();
  for (FingerRun& f : fingers) {
    const V2 e = radial(*f.spec);
    f.contact = solve_contact(contact_input(f, cap, cs, d.dot(e)), *f.spec, f.theta);
    f.theta = f.contact.theta;
    residual += f.contact.on_cap.x() * e;
    if (J) {
      const ContactState moved = solve_contact(contact_input(f, cap, cs, d.dot(e) + kShift), *f.spec, f.theta);
      *J += (moved.on_cap.x() - f.contact.on_cap.x()) / kShift * e * e.transpose();
    }
  }
  return residual;
}

// The cap's horizontal equilibrium: sum_f (finger f's radial force on the cap) e_f + push - k_stem d = 0,
// each finger seeing the cap moved by d . e_f in its plane. Newton with each finger's contact stiffness
// by a finite difference, in steps of at most 0.5 mm, halved until the residual falls.
V2 cap_equilibrium(std::vector<FingerRun>& fingers, const CapProfile& cap, const CapSpec& cs, const V2& push, V2 d) {
  Eigen::Matrix2d J;
  V2 r = cap_residual(fingers, cap, cs, push, d, &J);
  for (int it = 0; it < 20 && r.norm() >= 1e-6; ++it) {
    V2 step = -J.fullPivLu().solve(r);
    if (!step.allFinite()) break;
    if (step.norm() > 5e-4) step *= 5e-4 / step.norm();
    const std::vector<FingerRun> saved = fingers;
    for (int half = 0; half < 8; ++half, step *= 0.5) {
      Eigen::Matrix2d Jn;
      const V2 rn = cap_residual(fingers, cap, cs, push, d + step, &Jn);
      if (rn.norm() < r.norm() || half == 7) {
        d += step, r = rn, J = Jn;
        break;
      }
      fingers = saved;
    }
  }
  return d;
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
      return contour_cap(pts);
    }
  }
  return Error{"cap.shape", "", "is unknown"};
}

Result<GraspResult> simulate_grasp(const GraspScene& scene) {
  Result<CapProfile> cap = cap_profile(scene.cap);
  if (!cap) return cap.error();
  const ControlSpec& ctl = scene.control;
  GraspResult out;
  std::vector<FingerRun> runs;
  for (std::size_t i = 0; i < scene.gripper.fingers.size(); ++i) {
    const FingerSpec& fs = scene.gripper.fingers[i];
    const std::string field = "gripper.fingers[" + std::to_string(i) + "]";
    Result<FingerGoal> goal = finger_goal(*cap, fs.segments, fs.thickness);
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
    if (!r.reachable) out.messages.push_back(fs.name + ": the goal's pressures are out of range");
    r.approach = approach_finger(r.goal, *cap, fs.thickness, scene.approach);
    if (r.approach.min_clearance < 0) {
      out.approach_clear = false;
      out.messages.push_back(fs.name + ": cut into the cap during the approach by " + format_rounded(-1e3 * r.approach.min_clearance, 3) + " mm");
    }
    if (!r.approach.converged) out.messages.push_back(fs.name + ": the approach did not reach the goal");
    out.fingers.push_back(r);
    FingerRun run;
    run.spec = &fs;
    run.goal = *goal;
    run.pressures = command(run.goal, fs.segments, 0.0);  // the approach ends on the goal's pressures
    run.carry.assign(fs.segments.size(), 0.0);
    runs.push_back(run);
  }
  // the regulation: the PI on each finger's pressure scale holds its FSR at the set point [5.5.2]
  const int steps = static_cast<int>(std::lround(ctl.duration / ctl.dt));
  const double reg = 1.0 - std::exp(-ctl.dt / ctl.regulator_lag), fsr = 1.0 - std::exp(-ctl.dt / ctl.fsr_lag);
  V2 d = V2::Zero();
  for (int n = 0; n <= steps; ++n) {
    const double t = n * ctl.dt;
    Vec3 push = Vec3::Zero();
    if (scene.push && t >= scene.push->start && t < scene.push->start + scene.push->duration) push = scene.push->force;
    for (FingerRun& f : runs) {
      const double e = (ctl.force_setpoint - f.fsr) / ctl.force_setpoint;
      const std::vector<double> target = quantized(command(f.goal, f.spec->segments, f.alpha_i + ctl.kp * e), f.carry, ctl.regulator_step, f.spec->segments);
      for (std::size_t k = 0; k < target.size(); ++k) f.pressures[k] += reg * (target[k] - f.pressures[k]);
    }
    d = cap_equilibrium(runs, *cap, scene.cap, push.head<2>(), d);
    GraspSample sample;
    sample.t = t;
    sample.cap_shift = d;
    sample.push = push;
    for (FingerRun& f : runs) {
      f.fsr += fsr * (f.contact.fsr - f.fsr);
      f.creep += ctl.dt * (f.contact.on_cap.norm() / scene.cap.creep_stiffness - f.creep) / scene.cap.creep_time;
      // anti-windup: no integration further into a saturated range
      const double e = (ctl.force_setpoint - f.fsr) / ctl.force_setpoint;
      const int sat = saturation(f.goal, f.spec->segments, f.alpha_i + ctl.ki * e * ctl.dt);
      if (sat > 0) f.in_range = false;
      if (!(sat > 0 && e > 0) && !(sat < 0 && e < 0)) f.alpha_i += ctl.ki * e * ctl.dt;
      sample.fingers.push_back({f.pressures, f.fsr, f.contact.bend, f.contact.nodes});
    }
    out.samples.push_back(std::move(sample));
  }
  // the hold is judged from 2 s after the push (or over the last half of the run without one)
  out.settle_from = scene.push ? scene.push->start + scene.push->duration + 2.0 : 0.5 * ctl.duration;
  out.holds = out.approach_clear;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    FingerResult& r = out.fingers[i];
    r.pressures = runs[i].pressures;
    r.contact_force = runs[i].fsr;
    r.contact = runs[i].contact;
    r.in_range = runs[i].in_range;
    for (double f : r.contact.force) r.total_contact_force += f;
    for (const GraspSample& s : out.samples)
      if (s.t >= out.settle_from)
        r.max_force_deviation_after_push = std::max(r.max_force_deviation_after_push, std::abs(s.fingers[i].fsr - ctl.force_setpoint) / ctl.force_setpoint);
    if (r.max_force_deviation_after_push > 0.1) {
      out.holds = false;
      out.messages.push_back(r.name + ": the force left the set point by " + format_rounded(100 * r.max_force_deviation_after_push, 3) + " %");
    }
    if (!r.reachable) out.holds = false;
  }
  return out;
}

}  // namespace ph::gripper
