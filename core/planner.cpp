#include "core/planner.hpp"

#include <algorithm>
#include <cmath>

#include "core/bernstein.hpp"

namespace ph {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) {
  double r = std::fmod(a + kPi, 2.0 * kPi);
  if (r < 0.0) r += 2.0 * kPi;
  return r - kPi;
}

// Distance from x to the polyline through pts.
double polyline_distance(const Vec3& x, const std::vector<Vec3>& pts) {
  double best = 1e300;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const Vec3 d = pts[k + 1] - pts[k];
    const double u = d.squaredNorm() > 0.0 ? std::clamp((x - pts[k]).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (x - pts[k] - u * d).norm());
  }
  return best;
}

}  // namespace

Vec3 world_direction(const Scene& s, double heading) {
  const Vec3 d = s.robot.base_direction.normalized();
  const double c = std::cos(heading), sn = std::sin(heading);
  return {c * d.x() - sn * d.y(), sn * d.x() + c * d.y(), d.z()};
}

PotentialField field_at(const Scene& s, double t) {
  PotentialField f;
  f.target = s.target.point + t * s.target.velocity;
  f.gains = {s.planner.k_att, s.planner.k_rep};
  for (Obstacle o : s.obstacles) {
    o.center = o.center_at(t);
    f.obstacles.push_back(o);
  }
  return f;
}

PlannerState initial_state(const Scene& s) {
  PlannerState st;
  st.base = s.robot.base_point;
  st.heading = s.robot.heading;
  return st;
}

PlanStep plan_step(const Scene& s, PlannerState& st) {
  PlanStep out;
  out.t = st.step * s.planner.dt;
  const PotentialField f = field_at(s, out.t);
  out.base = st.base, out.heading = st.heading, out.target = f.target;
  BackboneOptions bo;
  bo.length = s.robot.length, bo.kappa_max = s.robot.kappa_max, bo.steps = s.planner.arc_steps;
  bo.kappa_profile = s.robot.kappa_profile, bo.self_avoidance = s.robot.self_avoidance, bo.k_rep = s.planner.k_rep;
  out.backbone = sliding_mode_backbone(st.base, world_direction(s, st.heading), f, bo);
  const Rom rom = reduced_order_model(out.backbone, st.rom, bo);
  st.rom.septic = rom.curve.preimage;
  st.rom.kind = rom.kind;
  st.rom.steps_since_exact_try = rom.tried_exact ? 0 : st.rom.steps_since_exact_try + 1;
  out.control_points = rom.control_points;
  out.tip = rom.control_points.back();  // the ROM curve's end: a fit need not pass the GL polygon's end
  out.tip_error = (out.tip - f.target).norm();
  out.rom_max_curvature = rom.max_curvature, out.rom_curvature_ok = rom.curvature_ok;
  if (!rom.curvature_ok) ++st.rom_curvature_violations;
  out.backbone_tip = out.backbone.points.back();
  out.backbone_tip_error = (out.backbone_tip - f.target).norm();
  for (const Vec3& p : out.backbone.points)
    for (const Obstacle& o : f.obstacles) {
      const double c = surface_distance(p, o);
      out.backbone_min_clearance = out.backbone_min_clearance ? std::min(*out.backbone_min_clearance, c) : c;
    }
  out.max_curvature = out.backbone.max_curvature;
  out.length = arc_length(rom.curve);
  out.energy = rom.energy;
  out.sigma_max = *std::max_element(out.backbone.sigma.begin(), out.backbone.sigma.end());
  out.polygon_error = rom.polygon_error;
  out.rom_error = rom.error, out.rom_kind = rom.kind, out.septic_exact = rom.septic_exact;
  out.existence_fraction = out.backbone.existence_fraction;
  // clearance of the arm (the ROM curve, densely sampled) and the curve-to-polygon distance [3.61]
  const PowerPoly<Vec3> curve(out.control_points);
  for (int i = 0; i <= 128; ++i) {
    const Vec3 p = curve(i / 128.0);
    for (const Obstacle& o : f.obstacles) {
      const double c = surface_distance(p, o);
      out.min_clearance = out.min_clearance ? std::min(*out.min_clearance, c) : c;
    }
    st.delta_max = std::max(st.delta_max, polyline_distance(p, out.control_points));
  }
  if (out.min_clearance) {
    st.min_clearance = std::min(st.min_clearance, *out.min_clearance);
    if (*out.min_clearance <= 0.0) st.collided = true;
  }
  if (out.tip_error <= s.planner.tolerance) st.reached = true;
  if (out.tip_error < st.best_error - 0.01 * s.planner.tolerance) st.best_error = out.tip_error, st.best_step = st.step;
  const int window = std::max(1, static_cast<int>(std::ceil(s.planner.stall_time / s.planner.dt)));
  if (!st.reached && st.step - st.best_step >= window) st.stalled = true;
  // the base [3.50, 3.57-3.59]
  if (s.robot.kind == RobotKind::mobile && !st.reached) {
    Vec3 g = potential_gradient(st.base, f);
    g.z() = 0.0;  // the ground plane
    double heading = st.heading;
    if (g.norm() > 1e-12) heading = std::atan2(-g.y(), -g.x());  // [3.58]
    // the yaw swings the whole arm: at most kappa_max of path curvature, Omega <= base_speed kappa_max
    const double max_yaw = s.robot.base_speed * s.robot.kappa_max * s.planner.dt;
    heading = st.heading + std::clamp(wrap(heading - st.heading), -max_yaw, max_yaw);
    const Vec3 tipT = out.backbone.tangents.back();
    const double ahead = (f.target - out.backbone.points.back()).dot(tipT);
    double v = s.robot.base_speed * std::clamp(ahead / s.planner.approach, -1.0, 1.0);
    // The base carries the arm forward into whatever lies ahead of it, and the arm can bend away only
    // at kappa_max: forward speed is scaled by the arm's clearance over the smallest influence range,
    // so the base stops before it pushes the arm into an obstacle (a stall, reported, not a collision).
    if (v > 0.0 && out.min_clearance) {
      double rho0 = 1e300;
      for (const Obstacle& o : s.obstacles) rho0 = std::min(rho0, o.influence);
      v *= std::clamp((*out.min_clearance - 0.2 * rho0) / (0.8 * rho0), 0.0, 1.0);  // stops 0.2 rho0 away
    }
    const Vec3 u(std::cos(heading), std::sin(heading), 0.0);  // the base moves along its heading
    out.base_speed = v;
    out.yaw_rate = wrap(heading - st.heading) / s.planner.dt;  // Omega_d = v_d kappa_0 [3.59]
    st.base += v * s.planner.dt * u;
    st.heading = heading;
  }
  ++st.step;
  return out;
}

bool plan_done(const Scene& s, const PlannerState& st, int max_steps) {
  (void)s;
  return st.reached || st.stalled || st.step >= max_steps;
}

PlanSummary summarize(const Scene& s, const PlannerState& st, const PlanStep& last) {
  PlanSummary sum;
  sum.reached = st.reached, sum.stalled = st.stalled, sum.collided = st.collided;
  sum.steps = st.step;
  sum.final_tip_error = last.tip_error;
  sum.final_backbone_tip_error = last.backbone_tip_error;
  sum.rom_curvature_violations = st.rom_curvature_violations;
  if (!s.obstacles.empty()) sum.min_clearance = st.min_clearance;
  sum.delta_max = st.delta_max;
  sum.safety_limit = 1.0 / s.robot.kappa_max - st.delta_max;  // [3.61]
  for (std::size_t i = 0; i < s.obstacles.size(); ++i)
    if (s.obstacles[i].influence > sum.safety_limit) sum.safety_violations.push_back(static_cast<int>(i));
  return sum;
}

}  // namespace ph
