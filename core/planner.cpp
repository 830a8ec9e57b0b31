#include "core/planner.hpp"

#include <algorithm>
#include <cmath>

#include "core/bernstein.hpp"
#include "core/validation.hpp"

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
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) best = std::min(best, segment_distance(x, pts[k], pts[k + 1]));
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

BackboneOptions backbone_options(const Scene& s, int steps) {
  BackboneOptions bo;
  bo.length = s.robot.length, bo.kappa_max = s.robot.kappa_max, bo.steps = steps;
  bo.kappa_profile = s.robot.kappa_profile, bo.self_avoidance = s.robot.self_avoidance, bo.k_rep = s.planner.k_rep;
  return bo;
}

PlannerState initial_state(const Scene& s) {
  PlannerState st;
  st.base = s.robot.base_point;
  st.heading = s.robot.heading;
  return st;
}

namespace {

// The thesis's base law [3.50, 3.57-3.59]: along -grad_xy Phi at the base, speed regulated by the tip.
void thesis_base_update(const Scene& s, PlannerState& st, const PotentialField& f, PlanStep& out) {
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
  out.base_speed = std::abs(v);
  out.base_velocity = v * u;
  out.yaw_rate = wrap(heading - st.heading) / s.planner.dt;  // Omega_d = v_d kappa_0 [3.59]
  st.base += v * s.planner.dt * u;
  st.heading = heading;
}

constexpr double kGuidedYawRate = 1.0;    // rad/s: the arm's tip sweeps at most L rad/s
constexpr double kBarrierLookahead = 0.5; // s: moving obstacles are also taken where they will be then
// Lengths for the thesis's arm (L = 0.33 m), scaled with the scene's L:
double barrier(const Scene& s) { return 0.02 * s.robot.length / 0.33; }    // below this clearance the arm's repulsion moves the base
double lookahead(const Scene& s) { return 0.06 * s.robot.length / 0.33; }  // the route point steered to, beyond the nearest

// The point on the polyline `route` `ahead` beyond the point nearest to x, how far the route goes on
// from the nearest point, and how far x is from it.
struct Carrot {
  Vec3 aim;
  double remaining = 0.0, off = 0.0;
};
Carrot carrot(const std::vector<Vec3>& route, const Vec3& x, double ahead) {
  std::size_t seg = 0;
  double u = 0.0, best = 1e300;
  for (std::size_t k = 0; k + 1 < route.size(); ++k) {
    const Vec3 d = route[k + 1] - route[k];
    const double a = d.squaredNorm() > 0.0 ? std::clamp((x - route[k]).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    const double dist = (x - route[k] - a * d).norm();
    if (dist < best) best = dist, seg = k, u = a;
  }
  double remaining = 0.0;
  for (std::size_t k = seg; k + 1 < route.size(); ++k) remaining += (route[k + 1] - route[k]).norm();
  remaining -= u * (route.size() > 1 ? (route[seg + 1] - route[seg]).norm() : 0.0);
  double left = ahead;
  Vec3 p = route.size() > 1 ? Vec3(route[seg] + u * (route[seg + 1] - route[seg])) : route.front();
  if (route.size() == 1) best = (x - route.front()).norm();
  for (std::size_t k = seg; k + 1 < route.size() && left > 0.0; ++k) {
    const Vec3 q = route[k + 1];
    const double d = (q - p).norm();
    if (d >= left) return {p + left / d * (q - p), remaining, best};
    left -= d, p = q;
  }
  return {p, remaining, best};
}

// The approach (guided): Gauss-Newton on the tip. J = d tip / d base_xy (3 x 2) by forward differences of
// the backbone (1 mm, the base facing the target); the base velocity is v_t,xy + u with u solving
// J u = (v_d / approach) e, e = p_d - tip on the reported curve, in damped least squares
// (J^T J + 0.3^2 I) u = J^T (...): e decays like exp(-v_d t / approach) along what the base changes well
// (|J| ~ 1); a direction it barely changes (the tip's height, often) gets no large motion; the target's
// ground velocity is fed forward as it is (the arm translates with the base). The arm's repulsion is in J: near an obstacle the base goes where the bent arm reaches.
Vec3 approach_velocity(const Scene& s, const PlannerState& st, const PotentialField& f, const PlanStep& out) {
  const BackboneOptions bo = backbone_options(s, s.planner.arc_steps);
  const auto tip = [&](const Vec3& b) {
    return sliding_mode_backbone(b, world_direction(s, facing_heading(b, f.target, st.heading)), f, bo).points.back();
  };
  constexpr double h = 1e-3;
  const Vec3 t0 = tip(st.base);
  Eigen::Matrix<double, 3, 2> J;
  J.col(0) = (tip(st.base + Vec3(h, 0, 0)) - t0) / h;
  J.col(1) = (tip(st.base + Vec3(0, h, 0)) - t0) / h;
  const Vec3 e = f.target - out.tip;
  // the gain, at most 0.5 / dt: a step never moves the base by more than half the error (no overshoot)
  const Vec3 want = std::min(s.robot.base_speed / s.planner.approach, 0.5 / s.planner.dt) * e;
  // damped (Levenberg): a direction the base barely changes (the tip's height, often) gets no large motion
  constexpr double kDamping = 0.3;
  const Eigen::Vector2d u = (J.transpose() * J + kDamping * kDamping * Eigen::Matrix2d::Identity()).ldlt().solve(J.transpose() * want);
  return Vec3(u.x() + s.target.velocity.x(), u.y() + s.target.velocity.y(), 0.0);  // the arm moves with the base
}

// The guided base law (issue 18): the holonomic Robotino-XT base [3.57] follows the guide's route, then
// regulates the reported tip onto the target; the arm's repulsion reaches the base as a barrier.
void guided_base_update(const Scene& s, PlannerState& st, const PotentialField& f, PlanStep& out) {
  const double dt = s.planner.dt, vd = s.robot.base_speed;
  bool moving_obstacles = false;
  for (const Obstacle& o : s.obstacles) moving_obstacles = moving_obstacles || o.velocity.squaredNorm() > 0.0;
  // Replanning: every 5 steps when anything moves; in a still scene the route stays valid, so only when
  // the base has been pushed more than a cell off it (the barrier) or ran off its end.
  const bool still = !moving_obstacles && s.target.velocity.squaredNorm() == 0.0;
  const double cell = st.route.cell > 0.0 ? st.route.cell : guide_options(s).cell;
  bool replan = st.route_step < 0;
  if (!replan && !still) replan = st.step - st.route_step >= 5;
  if (!replan && still) replan = carrot(st.route.points, st.base, lookahead(s)).off > cell;
  if (replan) {
    st.route = plan_guide(s, st.base, out.t, true, guide_options(s));
    if (!st.route.found && moving_obstacles) {
      GuideRoute now = plan_guide(s, st.base, out.t, false, guide_options(s));  // a way once the moving ones have passed
      if (now.found) st.route = now, st.route.waits_on_moving = true;
    }
    st.route_step = st.step;
  }
  out.route = st.route.found ? RouteState::found : st.route.waits_on_moving ? RouteState::waiting : RouteState::none;
  const Vec3 vt(s.target.velocity.x(), s.target.velocity.y(), 0.0);
  Vec3 v = Vec3::Zero();
  const Carrot follow = carrot(st.route.points, st.base, lookahead(s));
  const Vec3 aim = follow.aim;
  const double remaining = follow.remaining;
  if (st.route.waits_on_moving) {
    // no route clears the moving obstacles' sweeps, one clears them where they are: hold (the barrier
    // below still moves the base out of an obstacle's way) until a replan finds a way through
  } else if (st.route.found && remaining < 1.5 * cell) {
    v = approach_velocity(s, st, f, out);
  } else if (st.route.points.size() > 1 || remaining > 0.0) {
    const Vec3 d = aim - st.base;
    if (d.norm() > 1e-9) v = vd * std::min(1.0, d.norm() / lookahead(s) + 0.5) * d / d.norm();
  }
  // the barrier: the reported arm's clearance now and kBarrierLookahead ahead
  double c = 1e300;
  Vec3 away = Vec3::Zero();
  const PowerPoly<Vec3> curve(out.control_points);
  for (int i = 0; i <= 32; ++i) {
    const Vec3 p = curve(i / 32.0);
    for (const Obstacle& o : s.obstacles)
      for (const double tau : {0.0, kBarrierLookahead}) {
        const Vec3 q = o.center_at(out.t + tau);
        const double d = (p - q).norm() - o.radius;
        if (d < c) c = d, away = Vec3(p.x() - q.x(), p.y() - q.y(), 0.0);
      }
  }
  if (c < barrier(s) && away.norm() > 1e-9) {
    const Vec3 n = away.normalized();
    const double alpha = std::clamp((barrier(s) - c) / barrier(s), 0.0, 1.0);
    const double vn = v.dot(n);
    if (vn < 0.0) v -= alpha * vn * n;
    v += alpha * vd * n;
  }
  const double vmax = vd + vt.norm();
  if (v.norm() > vmax) v *= vmax / v.norm();
  const double desired = facing_heading(st.base, f.target, st.heading);
  const double heading = st.heading + std::clamp(wrap(desired - st.heading), -kGuidedYawRate * dt, kGuidedYawRate * dt);
  out.base_velocity = v, out.base_speed = v.norm();
  out.yaw_rate = wrap(heading - st.heading) / dt;
  // progress: the base getting on along its route (the route left shorter than on any step since it was
  // planned, by 1 % of a cell), or waiting for a moving obstacle to clear the way
  if (replan) st.best_remaining = 1e300;
  if (st.route.found && remaining < st.best_remaining - 0.01 * cell) st.best_remaining = remaining, st.last_progress = st.step;
  if (st.route.waits_on_moving) st.last_progress = st.step;
  st.base += dt * v;
  st.heading = heading;
}

}  // namespace

const char* mode_name(PlannerMode m) { return m == PlannerMode::thesis ? "thesis" : "guided"; }

const char* route_name(RouteState r) {
  return r == RouteState::found ? "found" : r == RouteState::waiting ? "waiting" : r == RouteState::none ? "none" : nullptr;
}

PlanStep plan_step(const Scene& s, PlannerState& st) {
  PlanStep out;
  out.t = st.step * s.planner.dt;
  const PotentialField f = field_at(s, out.t);
  out.base = st.base, out.heading = st.heading, out.target = f.target, out.mode = s.planner.mode;
  const BackboneOptions bo = backbone_options(s, s.planner.arc_steps);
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
  int nearest = -1;
  for (int i = 0; i <= 128; ++i) {
    const Vec3 p = curve(i / 128.0);
    for (std::size_t k = 0; k < f.obstacles.size(); ++k) {
      const double c = surface_distance(p, f.obstacles[k]);
      if (!out.min_clearance || c < *out.min_clearance) out.min_clearance = c, nearest = static_cast<int>(k);
    }
    st.delta_max = std::max(st.delta_max, polyline_distance(p, out.control_points));
  }
  if (out.min_clearance) {
    st.min_clearance = std::min(st.min_clearance, *out.min_clearance);
    if (*out.min_clearance <= 0.0 && !st.collided) st.collided = true, st.collided_step = st.step, st.collided_obstacle = nearest;
  }
  // reached: within tolerance at every step over settle_time
  if (out.tip_error <= s.planner.tolerance && !st.collided) {  // a run that touched an obstacle never reaches
    if (st.within_since < 0) st.within_since = st.step;
    if ((st.step - st.within_since) * s.planner.dt >= s.planner.settle_time - 1e-9) st.reached = true;
  } else {
    st.within_since = -1;
  }
  if (out.tip_error < st.best_error - 0.01 * s.planner.tolerance) st.best_error = out.tip_error, st.best_step = st.step;
  if (st.best_step == st.step || st.within_since >= 0) st.last_progress = st.step;  // settling is progress
  if (s.robot.kind == RobotKind::mobile && !st.reached) {
    if (s.planner.mode == PlannerMode::thesis) thesis_base_update(s, st, f, out);
    else guided_base_update(s, st, f, out);
  }
  const double window = std::max(1.0, std::ceil(s.planner.stall_time / s.planner.dt));  // steps (up to 1e12)
  if (!st.reached && st.step - st.last_progress >= window) st.stalled = true;
  ++st.step;
  return out;
}

bool plan_done(const Scene& s, const PlannerState& st, int max_steps) {
  (void)s;
  return st.reached || st.stalled || st.collided || st.step >= max_steps;  // a collision ends the run
}

namespace {

std::string mm(double metres) { return format_rounded(std::round(metres * 1e4) / 10.0, 6) + " mm"; }  // to 0.1 mm

std::string list(const std::vector<int>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) out += (i ? (i + 1 == ids.size() ? " and " : ", ") : "") + std::to_string(ids[i]);
  return (ids.size() > 1 ? "obstacles " : "obstacle ") + out;
}


}  // namespace

// What the guide's last search found (guided, no route): how far it looked and the nearest it got.
static std::string guide_searched(const Scene& s, const PlannerState& st) {
  return std::string(st.route.exhausted ? "the guide's search stopped at its budget of " : "the guide searched ") + std::to_string(st.route.cells_evaluated) +
         " base positions and found none reachable without collision from which the arm, facing the target, ends within " + mm(guide_options(s).goal_error) +
         " of it (the nearest it can get: " + mm(st.route.end_tip_error) + "); ";
}

StallReport explain_stall(const Scene& s, const PlannerState& st, const PlanStep& last) {
  StallReport r;
  const PotentialField f = field_at(s, last.t);
  r.base = last.base, r.tip = last.tip, r.tip_error = last.tip_error;
  r.best_tip_error = st.best_error, r.best_t = st.best_step * s.planner.dt;
  const std::string head = "no progress for " + format_rounded(s.planner.stall_time, 4) + " s: ";
  const std::string state_text = "the tip is " + mm(last.tip_error) + " from the target (the best, " + mm(st.best_error) + ", at t = " +
                                 format_rounded(r.best_t, 4) + " s)";
  // a fixed base: is the target within the arm's reach at all?
  if (s.robot.kind == RobotKind::fixed && (f.target - last.base).norm() > s.robot.length) {
    r.cause = "out_of_reach";
    r.reason = head + "the target is " + mm((f.target - last.base).norm()) + " from the fixed base, beyond the arm's length (" + mm(s.robot.length) + "); " + state_text + ".";
    r.suggestion = "Move the target within " + mm(s.robot.length) + " of the base, or make the robot mobile.";
    return r;
  }
  // the target inside an obstacle's influence range
  for (std::size_t i = 0; i < f.obstacles.size(); ++i)
    if (surface_distance(f.target, f.obstacles[i]) < f.obstacles[i].influence) r.obstacles.push_back(static_cast<int>(i));
  if (!r.obstacles.empty()) {
    r.cause = "target_in_influence";
    r.reason = head + "the target lies within the influence range of " + list(r.obstacles) + ", where their repulsion balances the attraction before the tip gets there [2.3.4]; " + state_text + ".";
    r.suggestion = "Move the target at least one influence range (rho0) from the obstacles' surfaces, or reduce their influence.";
    return r;
  }
  // obstacles within their influence range of the reported arm and between it and the target
  std::vector<std::pair<double, int>> near;
  const PowerPoly<Vec3> curve(last.control_points);
  for (std::size_t i = 0; i < f.obstacles.size(); ++i) {
    double c = 1e300;
    for (int k = 0; k <= 128; ++k) c = std::min(c, surface_distance(curve(k / 128.0), f.obstacles[i]));
    const double ahead = segment_distance(f.obstacles[i].center, last.tip, f.target) - f.obstacles[i].radius;
    if (c < f.obstacles[i].influence || ahead < f.obstacles[i].influence) near.emplace_back(c, static_cast<int>(i));
  }
  std::sort(near.begin(), near.end());
  for (const auto& [c, i] : near) r.obstacles.push_back(i);
  // with their neighbours closer to them than both influence ranges: no way between (the arm would be
  // inside both at once), so they block as one wall or cup
  const std::size_t direct = r.obstacles.size();
  for (std::size_t k = 0; k < r.obstacles.size(); ++k)
    for (std::size_t j = 0; j < f.obstacles.size(); ++j) {
      const Obstacle &a = f.obstacles[r.obstacles[k]], &b = f.obstacles[j];
      const bool named = std::find(r.obstacles.begin(), r.obstacles.end(), static_cast<int>(j)) != r.obstacles.end();
      if (!named && (a.center - b.center).norm() - a.radius - b.radius < a.influence + b.influence) r.obstacles.push_back(static_cast<int>(j));
    }
  if (!near.empty()) {
    r.cause = "blocked";
    const bool one = r.obstacles.size() == 1;
    std::vector<int> sorted = r.obstacles;
    std::sort(sorted.begin(), sorted.end());
    const std::string what = r.obstacles.size() > direct ? list(sorted) + ", with gaps narrower than their influence ranges, form a wall"
                                                         : list(r.obstacles) + (one ? " stands" : " stand");
    bool base_feels = false;  // is the base within any influence range (does the field at the base see them)?
    for (int i : r.obstacles) base_feels = base_feels || surface_distance(last.base, f.obstacles[i]) < f.obstacles[i].influence;
    const std::string them = one ? "it" : "them";
    // caught by the arm's clearance, or only by the line from the tip to the target
    const bool on_line = near.front().first >= f.obstacles[near.front().second].influence;
    r.reason = head + what + " between the arm and the target, " +
               (one ? mm(near.front().first) + " from the arm" : "the nearest " + mm(near.front().first) + " from the arm (obstacle " + std::to_string(near.front().second) + ")") +
               (on_line ? std::string(" and within ") + (one ? "its" : "its own") + " influence range of the line from the tip to the target" : std::string()) + "; " +
               (s.robot.kind != RobotKind::mobile ? "the fixed arm cannot bend past " + them + " within kappa_max; "
                : s.planner.mode == PlannerMode::thesis
                    ? std::string("the base follows the field at the base") + (base_feels ? "" : std::string(", which ") + (one ? "it does" : "they do") + " not reach,") +
                          " and stops before it pushes the arm into " + them + " (a local minimum of APF [2.3.4]); "
                : st.route.found ? (near.front().first < barrier(s) ? "the base has a route from the guide, but the arm's clearance barrier (" + mm(barrier(s)) + ") holds it back from " + them + "; "
                                    : on_line ? "the base has a route from the guide, but the repulsion ahead of the tip balances the attraction before the tip gets there [2.3.4]; "
                                              : "the base has a route from the guide, but within " + std::string(one ? "its" : "their") + " influence range the repulsion bends the arm away from the target faster than the base's approach brings it back; ")
                    : guide_searched(s, st)) +
               state_text + (s.robot.kind == RobotKind::mobile ? ", the base at (" + mm(last.base.x()) + ", " + mm(last.base.y()) + ")" : std::string()) + ".";
    r.suggestion = s.planner.mode == PlannerMode::guided && s.robot.kind == RobotKind::mobile
                       ? "Open a way in: move one of these obstacles so that the arm can pass between them to the target, or move the target out of their enclosure."
                       : "Give the arm a way round: move the target or the base to the side, or move an obstacle out of the line from the arm to the target.";
    return r;
  }
  if (s.robot.kind == RobotKind::mobile && s.planner.mode == PlannerMode::guided && st.route_step >= 0 && !st.route.found) {
    r.cause = "no_route";
    r.reason = head + guide_searched(s, st) + state_text + ", the base at (" + mm(last.base.x()) + ", " + mm(last.base.y()) + "); no obstacle is within its influence range of the arm or the line to the target.";
    r.suggestion = "Move the target where the arm, facing it, can reach it from ground the base can cover: its height, L and kappa_max bound what the arm reaches.";
    return r;
  }
  r.cause = "no_progress";
  r.reason = head + state_text + ": no obstacle is within its influence range of the arm or the line to the target, so the tip has settled in a local minimum of the field or against the curvature bound (kappa_max).";
  r.suggestion = "Check that the target can be reached with the arm's length and kappa_max from where the base can go.";
  return r;
}

PlanSummary summarize(const Scene& s, const PlannerState& st, const PlanStep& last) {
  PlanSummary sum;
  sum.reached = st.reached, sum.stalled = st.stalled, sum.collided = st.collided, sum.mode = s.planner.mode;
  sum.steps = st.step;
  sum.final_tip_error = last.tip_error;
  sum.final_backbone_tip_error = last.backbone_tip_error;
  sum.rom_curvature_violations = st.rom_curvature_violations;
  if (!s.obstacles.empty()) sum.min_clearance = st.min_clearance;
  sum.delta_max = st.delta_max;
  sum.safety_limit = 1.0 / s.robot.kappa_max - st.delta_max;  // [3.61]
  if (st.stalled) sum.stall = explain_stall(s, st, last), sum.reason = sum.stall->reason;
  if (st.collided)
    sum.reason = "the arm touched obstacle " + std::to_string(st.collided_obstacle) + " at t = " + format_rounded(st.collided_step * s.planner.dt, 6) +
                 " s (clearance " + mm(last.min_clearance.value_or(0.0)) + "): a collision ends the run";
  if (!st.reached && !st.stalled && !st.collided)
    sum.reason = "stopped after " + std::to_string(st.step) + " steps (max_steps) with the tip " + mm(last.tip_error) + " from the target, still making progress";
  for (std::size_t i = 0; i < s.obstacles.size(); ++i)
    if (s.obstacles[i].influence > sum.safety_limit) sum.safety_violations.push_back(static_cast<int>(i));
  return sum;
}

}  // namespace ph
