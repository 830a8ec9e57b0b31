#pragma once
// Seeded scenes for the planner's tests (issue 18): each built around a *witness*, a smooth collision-free
// motion of the base and the arm, so every generated scene is solvable by the robot as modelled, and
// traps, a target enclosed by obstacles. The robot is the thesis's Robotino-XT (Table 3.2: L = 0.33 m,
// kappa_max = 2 1/m, v_d = 0.1 m/s, k_att = k_rep = 2, rho0 = 50 mm).
//
// The witness: the base runs along a cubic Bezier from the start to a final pose at 70 % of v_d, facing the
// target (at most 1 rad/s of yaw, the guided planner's limit), and then moves with the target for the
// settle time and 4 s more; the arm is the sliding-mode backbone from the base [3.52-3.54] in the scene's
// whole field (the obstacles' repulsion included). The final pose is chosen so that this arm ends at the
// target (bisection on the distance, 0.2 mm). Obstacles (0-6, radius 20-80 mm, a third of them moving at
// 10-60 mm/s) are placed near the straight line from the start to the target, where they are in the way,
// and kept only if the witness's arm, recomputed with them, keeps >= 20 mm + 5 mm (the arm and the
// obstacles move at most 5 mm between the 0.05 s samples) from every obstacle at every sample and still
// ends within 0.5 mm of the target through the hold. Targets move at up to 20 mm/s.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/planner.hpp"

namespace ph::test {

// Uniform in [a, b) from the generator's raw bits (the same numbers with every standard library).
inline double uniform(std::mt19937_64& rng, double a, double b) { return a + (b - a) * static_cast<double>(rng() >> 11) * 0x1.0p-53; }

struct WitnessScene {
  Scene scene;
  std::vector<Vec3> witness_base;  // the witness's base at t = k dt
  double witness_clearance = 0.0;  // its arm's smallest clearance (m)
  double witness_time = 0.0;       // when its base arrives (s)
  double max_yaw_rate = 0.0;       // its heading's fastest turn (rad/s), facing the target
  int attempts = 0;                // obstacle placements tried
};

inline Scene robotino(std::mt19937_64& rng) {
  Scene s;
  s.robot.kind = RobotKind::mobile;
  s.robot.length = 0.33, s.robot.kappa_max = 2.0, s.robot.base_speed = 0.1;
  s.robot.base_point = Vec3(0.0, 0.0, 0.32);
  const double tilt = uniform(rng, 0.0, 0.4);  // the arm's clamped direction, up to 23 degrees above horizontal
  s.robot.base_direction = Vec3(std::cos(tilt), 0.0, std::sin(tilt));
  s.planner.k_att = 2.0, s.planner.k_rep = 2.0, s.planner.dt = 0.05;
  return s;
}

// The backbone the robot as modelled has with its base at b facing the target, at time t.
inline Backbone witness_arm(const Scene& s, const Vec3& b, double t) {
  const PotentialField f = field_at(s, t);
  return sliding_mode_backbone(b, world_direction(s, facing_heading(b, f.target, 0.0)), f, backbone_options(s, s.planner.arc_steps));
}

inline double clearance(const Backbone& arm, const Obstacle& o, double t) {
  double c = 1e300;
  for (const Vec3& p : arm.points) c = std::min(c, (p - o.center_at(t)).norm() - o.radius);
  return c;
}

inline WitnessScene generate_witness_scene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  WitnessScene w;
  Scene& s = w.scene;
  s = robotino(rng);
  s.name = "generated witness scene, seed " + std::to_string(seed);
  const Vec3 b0 = s.robot.base_point;
  constexpr double kPi = 3.14159265358979323846;
  // the final pose and the target it reaches (no obstacles yet): bisection on the horizontal distance
  Vec3 b1, target;
  for (;;) {
    const double dist = uniform(rng, 0.6, 1.8), alpha = uniform(rng, -kPi, kPi);
    b1 = b0 + dist * Vec3(std::cos(alpha), std::sin(alpha), 0.0);
    const double psi = alpha + uniform(rng, -0.6, 0.6), dz = uniform(rng, -0.04, 0.12);
    const Vec3 u(std::cos(psi), std::sin(psi), 0.0);
    double lo = 0.05, hi = s.robot.length + 0.01;  // e > 0 beyond the reach, < 0 within it
    for (int k = 0; k < 50; ++k) {
      const double d = 0.5 * (lo + hi);
      s.target.point = b1 + d * u + Vec3(0, 0, dz);
      const Backbone a = witness_arm(s, b1, 0.0);
      ((s.target.point - a.points.back()).dot(a.tangents.back()) > 0.0 ? hi : lo) = d;
    }
    s.target.point = b1 + 0.5 * (lo + hi) * u + Vec3(0, 0, dz);
    if ((witness_arm(s, b1, 0.0).points.back() - s.target.point).norm() < 2e-4) break;
  }
  target = s.target.point;
  // the target's motion: 40 % of the scenes, horizontal, up to 20 mm/s
  Vec3 vt = Vec3::Zero();
  if (uniform(rng, 0, 1) < 0.4) {
    const double a = uniform(rng, -kPi, kPi), sp = uniform(rng, 0.002, 0.02);
    vt = sp * Vec3(std::cos(a), std::sin(a), 0.0);
  }
  // the base's route: a cubic Bezier from b0 to b1 bent to the side, at 70 % of v_d
  const Vec3 along = b1 - b0, side = Vec3(-along.y(), along.x(), 0.0).normalized();
  const Vec3 c1 = b0 + along / 3.0 + uniform(rng, -0.4, 0.4) * along.norm() * side;
  const Vec3 c2 = b0 + 2.0 * along / 3.0 + uniform(rng, -0.4, 0.4) * along.norm() * side;
  const auto bezier = [&](double u) {
    const double v = 1 - u;
    return Vec3(v * v * v * b0 + 3 * v * v * u * c1 + 3 * v * u * u * c2 + u * u * u * b1);
  };
  std::vector<Vec3> dense;
  for (int k = 0; k <= 2000; ++k) dense.push_back(bezier(k / 2000.0));
  std::vector<double> arc{0.0};
  for (std::size_t k = 1; k < dense.size(); ++k) arc.push_back(arc.back() + (dense[k] - dense[k - 1]).norm());
  const double speed = 0.7 * s.robot.base_speed, dt = s.planner.dt;
  w.witness_time = arc.back() / speed;
  const double hold = s.planner.settle_time + 4.0, t_end = w.witness_time + hold;
  s.target.velocity = vt;
  s.target.point = target - w.witness_time * vt;  // at the target's place when the base arrives
  const int samples = static_cast<int>(std::ceil(t_end / dt));
  for (int k = 0; k <= samples; ++k) {
    const double t = k * dt;
    if (t >= w.witness_time) {
      w.witness_base.push_back(b1 + (t - w.witness_time) * vt);
      continue;
    }
    const double a = t * speed;
    const std::size_t i = std::min<std::size_t>(std::lower_bound(arc.begin(), arc.end(), a) - arc.begin(), arc.size() - 1);
    w.witness_base.push_back(dense[i]);
  }
  s.robot.heading = facing_heading(b0, s.target.point, 0.0);
  s.planner.max_steps = 2 * samples + 400;
  // the witness's arms, in the current field
  const auto arms = [&](const Scene& sc) {
    std::vector<Backbone> out;
    for (int k = 0; k <= samples; ++k) out.push_back(witness_arm(sc, w.witness_base[k], k * dt));
    return out;
  };
  std::vector<Backbone> witness = arms(s);
  constexpr double kClearance = 0.02 + 0.005;
  const int count = static_cast<int>(uniform(rng, 0, 7));
  const int hold_from = static_cast<int>(std::ceil(w.witness_time / dt));
  for (int n = 0; n < count; ++n)
    for (int attempt = 0; attempt < 60; ++attempt) {
      ++w.attempts;
      Obstacle o;
      o.radius = uniform(rng, 0.02, 0.08), o.influence = 0.05;
      const double u = uniform(rng, 0.15, 1.0);
      const Vec3 q = b0 + u * (target - b0) + uniform(rng, -0.15, 0.15) * side;
      const Vec3 at(q.x(), q.y(), b0.z() + uniform(rng, -0.06, 0.1));
      if (uniform(rng, 0, 1) < 1.0 / 3.0) {
        const double a = uniform(rng, -kPi, kPi), sp = uniform(rng, 0.01, 0.06);
        o.velocity = sp * Vec3(std::cos(a), std::sin(a), 0.0);
        o.center = at - uniform(rng, 0.0, t_end) * o.velocity;  // it passes `at` during the run
      } else {
        o.center = at;
      }
      bool clear = true;  // against the current witness first (cheap), then with the obstacle's own field
      for (int k = 0; k <= samples && clear; ++k) clear = clearance(witness[k], o, k * dt) >= kClearance;
      if (!clear) continue;
      Scene with = s;
      with.obstacles.push_back(o);
      std::vector<Backbone> again = arms(with);
      for (int k = 0; k <= samples && clear; ++k) {
        for (const Obstacle& ob : with.obstacles) clear = clear && clearance(again[k], ob, k * dt) >= kClearance;
        if (k >= hold_from) clear = clear && (again[k].points.back() - field_at(with, k * dt).target).norm() <= 5e-4;
      }
      if (!clear) continue;
      s = with, witness = std::move(again);
      break;
    }
  for (int k = 1; k <= samples; ++k) {
    const double a = facing_heading(w.witness_base[k - 1], field_at(s, (k - 1) * dt).target, 0.0);
    const double b = facing_heading(w.witness_base[k], field_at(s, k * dt).target, 0.0);
    w.max_yaw_rate = std::max(w.max_yaw_rate, std::abs(std::remainder(b - a, 2.0 * kPi)) / dt);
  }
  w.witness_clearance = 1e300;
  for (int k = 0; k <= samples; ++k)
    for (const Obstacle& ob : s.obstacles) w.witness_clearance = std::min(w.witness_clearance, clearance(witness[k], ob, k * dt));
  return w;
}

// A trap: the target enclosed by a ring of 8-10 spheres at its height (neighbours overlap: no gap), with
// spheres above and below it (their surfaces 0.5 ring from the target, beyond its influence); with `gap`
// one sphere of the ring is left out (then the arm may get in). The ring's spheres come first.
inline Scene generate_trap(std::uint64_t seed, bool gap) {
  std::mt19937_64 rng(seed);
  Scene s = robotino(rng);
  s.name = "generated trap, seed " + std::to_string(seed);
  constexpr double kPi = 3.14159265358979323846;
  const double dist = uniform(rng, 0.8, 1.6), alpha = uniform(rng, -kPi, kPi);
  s.target.point = s.robot.base_point + dist * Vec3(std::cos(alpha), std::sin(alpha), 0.0) + Vec3(0, 0, uniform(rng, 0.0, 0.08));
  s.robot.heading = facing_heading(s.robot.base_point, s.target.point, 0.0);
  const int n = 8 + static_cast<int>(uniform(rng, 0, 3));
  const double ring = uniform(rng, 0.12, 0.16), phase = uniform(rng, 0, 2 * kPi);
  for (int k = 0; k < n; ++k) {
    if (gap && k == 0) continue;
    const double a = phase + 2 * kPi * k / n;
    Obstacle o;
    o.radius = 1.05 * ring * std::sin(kPi / n) + uniform(rng, 0.0, 0.01);  // neighbours touch or overlap
    o.influence = 0.05;
    o.center = s.target.point + ring * Vec3(std::cos(a), std::sin(a), 0.0);
    s.obstacles.push_back(o);
  }
  s.obstacles.push_back({s.target.point + Vec3(0, 0, 1.4 * ring), 0.9 * ring, 0.05, Vec3::Zero()});
  s.obstacles.push_back({s.target.point - Vec3(0, 0, 1.4 * ring), 0.9 * ring, 0.05, Vec3::Zero()});
  s.planner.max_steps = 1500;
  return s;
}

}  // namespace ph::test
