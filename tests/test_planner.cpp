// Motion planning (math-spec 5): potentials and gradients, the sliding-mode backbone, the presets,
// determinism and scene format v1.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/bernstein.hpp"
#include "core/planner.hpp"
#include "core/scene_json.hpp"
#include "tests/test_util.hpp"

namespace ph {
namespace {

PotentialField random_field(std::mt19937_64& rng) {
  PotentialField f;
  f.target = test::random_unit(rng);
  f.gains = {2.0, 2.0};
  for (int i = 0; i < 3; ++i) f.obstacles.push_back({0.5 * test::random_unit(rng), 0.05, 0.1, Vec3::Zero()});
  return f;
}

// Central differences with h = 1e-6 m: truncation ~ h^2 |Phi'''| and round-off ~ eps |Phi| / h; near a
// surface Phi''' grows like rho^-5, so points closer than 5 mm to a surface are skipped.
TEST(Potential, GradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(81);
  int checked = 0;
  for (int t = 0; t < 2000; ++t) {
    const PotentialField f = random_field(rng);
    const Vec3 p = 0.6 * test::random_unit(rng) * std::cbrt(std::uniform_real_distribution<double>(0, 1)(rng));
    bool near = false;
    for (const Obstacle& o : f.obstacles) near = near || std::abs(surface_distance(p, o)) < 5e-3 || std::abs(surface_distance(p, o) - o.influence) < 1e-4;
    if (near) continue;
    const Vec3 g = potential_gradient(p, f);
    const double h = 1e-6;
    for (int c = 0; c < 3; ++c) {
      Vec3 e = Vec3::Zero();
      e[c] = h;
      const double phi_p = potential(p + e, f), phi_m = potential(p - e, f);
      if (!std::isfinite(phi_p) || !std::isfinite(phi_m)) continue;
      const double fd = (phi_p - phi_m) / (2 * h);
      EXPECT_NEAR(g[c], fd, 1e-5 * (1.0 + std::abs(fd))) << t << " " << c;
    }
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST(Potential, ZeroBeyondInfluenceInfiniteOnTheSurface) {  // [3.47], [3.60]
  const Obstacle o{Vec3::Zero(), 0.1, 0.05, Vec3::Zero()};
  EXPECT_EQ(repulsive_potential(Vec3(0.151, 0, 0), o, 2.0), 0.0);
  EXPECT_EQ(repulsive_gradient(Vec3(0.151, 0, 0), o, 2.0), Vec3::Zero());
  EXPECT_TRUE(std::isinf(repulsive_potential(Vec3(0.1, 0, 0), o, 2.0)));
  EXPECT_TRUE(std::isinf(repulsive_potential(Vec3(0.05, 0, 0), o, 2.0)));
  // rho = 0.025: 1/2 k (1/rho - 1/rho0)^2 = (40 - 20)^2 = 400 for k = 2
  EXPECT_NEAR(repulsive_potential(Vec3(0, 0.125, 0), o, 2.0), 400.0, 1e-9);
  EXPECT_GT(repulsive_gradient(Vec3(0.05, 0, 0), o, 2.0).x(), -1e300);  // finite, pushing outward
  EXPECT_LT(repulsive_gradient(Vec3(0.05, 0, 0), o, 2.0).x(), 0.0);
  EXPECT_EQ(attractive_potential(Vec3(1, 2, 3), Vec3(1, 2, 3), 2.0), 0.0);
  EXPECT_NEAR(attractive_potential(Vec3(1, 0, 0), Vec3::Zero(), 2.0), 1.0, 1e-15);
}

// With only the attractor and the base pointing at it, the backbone is on the sliding manifold from the
// start [3.53]: straight, sigma = 0 all along. Pointing away, it turns at exactly kappa_max until it
// faces the target, and never faster.
TEST(Backbone, SlidingModeAndTheCurvatureBound) {
  PotentialField f;
  f.target = Vec3(1.0, 0, 0);
  BackboneOptions o;  // L = 0.33, kappa_max = 2, 256 steps
  o.length = 0.33, o.kappa_max = 2.0, o.steps = 256;
  const Backbone straight = sliding_mode_backbone(Vec3::Zero(), Vec3::UnitX(), f, o);
  EXPECT_LT((straight.points.back() - Vec3(0.33, 0, 0)).norm(), 1e-14);
  for (double s : straight.sigma) EXPECT_LT(s, 1e-12);
  std::mt19937_64 rng(82);
  for (int t = 0; t < 200; ++t) {
    const PotentialField g = random_field(rng);
    const Backbone b = sliding_mode_backbone(0.8 * test::random_unit(rng), test::random_unit(rng), g, o);
    for (std::size_t i = 0; i + 1 < b.tangents.size(); ++i) {
      EXPECT_NEAR(b.tangents[i].norm(), 1.0, 1e-12);
      const double angle = std::acos(std::clamp(b.tangents[i].dot(b.tangents[i + 1]), -1.0, 1.0));
      EXPECT_LE(angle / b.ds, 2.0 * (1 + 1e-6) + 1e-6) << t << " " << i;  // acos loses half the digits
      // each piece is a circular arc of length ds: its chord is 2 sin(a / 2) / a ds
      const double a = b.turn[i], chord = a > 0 ? 2 * std::sin(a / 2) / a * b.ds : b.ds;
      EXPECT_NEAR((b.points[i + 1] - b.points[i]).norm(), chord, 1e-15);
    }
    EXPECT_LE(b.max_curvature, 2.0 * (1 + 1e-15));
  }
  // pointing away from the target: full curvature at the start
  const Backbone away = sliding_mode_backbone(Vec3::Zero(), Vec3::UnitY(), f, o);
  EXPECT_NEAR(away.turn.front() / away.ds, 2.0, 1e-12);
}

// xi at arc length s: the exact (polynomial) arc length of [0, xi] is s, ends included.
TEST(Backbone, ParameterAtArcLength) {
  std::mt19937_64 rng(83);
  for (int t = 0; t < 100; ++t) {
    const PhCurve c = test::random_curve(rng, 3);
    const double L = arc_length(c);
    EXPECT_EQ(parameter_at_arc_length(c, 0.0), 0.0);
    EXPECT_NEAR(parameter_at_arc_length(c, L), 1.0, 1e-12);
    for (double f : {0.1, 0.37, 0.5, 0.9}) {
      const double xi = parameter_at_arc_length(c, f * L);
      const std::vector<double> sig = speed_coefficients(c.preimage);
      std::vector<double> cum{0.0};
      for (double v : sig) cum.push_back(cum.back() + v / sig.size());
      EXPECT_NEAR(de_casteljau(cum, xi), f * L, 1e-13 * L) << t;
    }
  }
}

// kappa_max(s) [3.46]: a profile falling from 4 to 1 / m along the arc. Pointing away from the target,
// the backbone turns at the local bound, never above it.
TEST(Backbone, CurvatureProfileIsRespected) {
  PotentialField f;
  f.target = Vec3(1.0, 0, 0);
  BackboneOptions o;
  o.kappa_profile = {4.0, 2.5, 1.0};
  const Backbone b = sliding_mode_backbone(Vec3::Zero(), -Vec3::UnitY(), f, o);
  for (std::size_t i = 0; i < b.turn.size(); ++i)
    EXPECT_LE(b.turn[i] / b.ds, o.kappa_at((i + 0.5) * b.ds) * (1 + 1e-12)) << i;
  EXPECT_NEAR(b.turn.front() / b.ds, o.kappa_at(0.5 * b.ds), 1e-12);  // saturated where it must turn
  EXPECT_NEAR(o.kappa_at(0.0), 4.0, 1e-15);
  EXPECT_NEAR(o.kappa_at(0.165), 2.5, 1e-12);
  EXPECT_NEAR(o.kappa_at(0.33), 1.0, 1e-15);
}

double nonlocal_distance(const Backbone& b, double gap) {
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < b.points.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if ((i - j) * b.ds > gap) m = std::min(m, (b.points[i] - b.points[j]).norm());
  return m;
}

// Self-avoidance: a target just behind the base and kappa_max = 40 / m (radius 25 mm): the pursuit
// curls around and nearly crosses itself (0.2 mm between centre lines). With the arm's own points as
// obstacles (radius 5 mm, influence 20 mm) it stays clear of its own centre line by more than a radius.
// (APF gives no guarantee; the sections of radius r still overlap slightly here.)
TEST(Backbone, SelfAvoidanceKeepsTheArmOffItself) {
  PotentialField f;
  f.target = Vec3(-0.05, 0.02, 0.0);
  BackboneOptions o;
  o.kappa_max = 40.0;
  const double gap = 3 * (2 * 0.005 + 0.02);
  const double without = nonlocal_distance(sliding_mode_backbone(Vec3::Zero(), Vec3::UnitX(), f, o), gap);
  o.self_avoidance = SelfAvoidance{0.005, 0.02};
  const double with = nonlocal_distance(sliding_mode_backbone(Vec3::Zero(), Vec3::UnitX(), f, o), gap);
  EXPECT_LT(without, 0.1 * 0.005);
  EXPECT_GT(with, 0.005);
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Scene load_preset(const std::string& name) {
  const std::string text = read_file(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/" + name + ".json");
  return scene_from_json(parse_json_text(text, name).value()).value();
}

struct Trace {
  std::vector<PlanStep> steps;
  PlanSummary summary;
  std::string text;
};

Trace run(const Scene& s) {
  Trace tr;
  PlannerState st = initial_state(s);
  do {
    tr.steps.push_back(plan_step(s, st));
    tr.text += plan_step_to_json(tr.steps.back()).dump() + "\n";
    tr.steps.back().backbone = Backbone{};  // keep the trace small
  } while (!plan_done(s, st, s.planner.max_steps));
  tr.summary = summarize(s, st, tr.steps.back());
  tr.text += plan_summary_to_json(tr.summary).dump();
  return tr;
}

// Every reachable preset: the tip ends within 2 mm, the arm (the ROM curve) never enters an obstacle, the
// backbone never bends beyond kappa_max, the ROM curve's length is L to 1e-9 and its error below 1 % L
// (measured: 0.43 % L at worst, in the three-obstacle preset).
TEST(Planner, ReachablePresetsReachWithoutCollision) {
  for (const char* name : {"three_obstacles", "one_obstacle", "moving_obstacle"}) {
    const Scene s = load_preset(name);
    const Trace tr = run(s);
    EXPECT_TRUE(tr.summary.reached) << name;
    EXPECT_FALSE(tr.summary.collided) << name;
    EXPECT_LT(tr.summary.final_tip_error, 2e-3) << name;
    for (const PlanStep& p : tr.steps) {
      ASSERT_TRUE(p.min_clearance.has_value());
      EXPECT_GT(*p.min_clearance, 0.0) << name << " t " << p.t;
      EXPECT_LE(p.max_curvature, s.robot.kappa_max * (1 + 1e-12)) << name;
      EXPECT_NEAR(p.length, s.robot.length, 1e-9 * s.robot.length) << name << " t " << p.t;
      EXPECT_LT(p.rom_error, 0.01 * s.robot.length) << name << " t " << p.t;
      EXPECT_LT(p.energy, 2.0 * 0.5 * s.robot.kappa_max * s.robot.kappa_max * s.robot.length) << name;  // no wiggles
      ASSERT_EQ(p.control_points.size(), 8u);
    }
  }
}

// --- Every figure on the reported curve (issue 18): the ROM septic, measured here from its 8 Bezier
// control points alone, with the target and obstacles where they are at the step's time.

// The Bezier curve's point, and its curvature |r' x r''| / |r'|^3 from the control points' differences.
Vec3 bezier_point(const std::vector<Vec3>& cp, double t) { return de_casteljau(cp, t); }
double bezier_curvature(const std::vector<Vec3>& cp, double t) {
  const std::vector<Vec3> d1 = bernstein_derivative(cp), d2 = bernstein_derivative(d1);
  const Vec3 a = de_casteljau(d1, t), b = de_casteljau(d2, t);
  return a.cross(b).norm() / std::pow(a.norm(), 3);
}

Scene load_test_scene(const std::string& name) {
  const std::string text = read_file(std::string(PHSTUDIO_SOURCE_DIR) + "/tests/scenes/" + name + ".json");
  return scene_from_json(parse_json_text(text, name).value()).value();
}

// kappa_max(s), as the scene states it (a number, or a profile at equally spaced s).
double bound_at(const Scene& s, double arc) {
  const std::vector<double>& k = s.robot.kappa_profile;
  if (k.size() < 2) return s.robot.kappa_max;
  const double x = std::clamp(arc / s.robot.length, 0.0, 1.0) * (k.size() - 1);
  const std::size_t j = std::min(static_cast<std::size_t>(x), k.size() - 2);
  return k[j] + (x - j) * (k[j + 1] - k[j]);
}

// rom_curvature: its largest curvature is the curve's at the 129 samples (here from the Bezier control
// points), and its verdict changes between 1.049 and 1.051 times the bound, on both sides of the 1.05.
TEST(Backbone, RomCurvatureCheckOnBothSidesOfItsTolerance) {
  std::mt19937_64 rng(18);
  for (int trial = 0; trial < 20; ++trial) {
    const PhCurve c = test::random_curve(rng, 3);
    const std::vector<Vec3> cp = control_points(c);
    double peak = 0.0;
    for (int i = 0; i <= 128; ++i) peak = std::max(peak, bezier_curvature(cp, i / 128.0));
    BackboneOptions bound;
    bound.length = arc_length(c);
    bound.kappa_max = peak / 1.049;
    const CurvatureCheck inside = rom_curvature(c, bound);
    EXPECT_NEAR(inside.max_curvature, peak, 1e-9 * peak);
    EXPECT_NEAR(inside.worst_ratio, 1.049, 1e-9);
    EXPECT_TRUE(inside.ok);
    bound.kappa_max = peak / 1.051;
    EXPECT_FALSE(rom_curvature(c, bound).ok);
  }
}

// On every step of every mobile preset: the tip is the ROM curve's end and the tip error is measured to
// the target where it is at t; the clearance is the ROM curve's to the obstacles where they are at t
// (1025 samples here against the planner's 129: they agree within the sampling's 0.2 mm); the ROM curve
// keeps kappa_max(s) within 5 % (the stated tolerance, kRomCurvatureTolerance) at 1025 samples, so its
// energy is at most 1/2 (1.05 kappa_max)^2 L; and `reached` agrees with the tip errors printed (within
// tolerance at every step over the settle time, and not one step before the run ends).
TEST(Planner, EveryFigureIsMeasuredOnTheReportedCurve) {
  for (const char* name : {"three_obstacles", "one_obstacle", "moving_obstacle", "concave_trap", "cbha_table"}) {
    const Scene s = load_preset(name);
    const Trace tr = run(s);
    int within = 0;
    for (std::size_t k = 0; k < tr.steps.size(); ++k) {
      const PlanStep& p = tr.steps[k];
      const Vec3 target = s.target.point + p.t * s.target.velocity;
      ASSERT_EQ(p.tip, p.control_points.back()) << name;
      ASSERT_EQ(p.tip, bezier_point(p.control_points, 1.0)) << name;
      EXPECT_NEAR(p.tip_error, (p.tip - target).norm(), 1e-15) << name;
      EXPECT_NEAR(p.backbone_tip_error, (p.backbone_tip - target).norm(), 1e-15) << name;
      double clearance = 1e300, worst = 0.0, arc = 0.0;
      Vec3 prev = p.control_points.front();
      for (int i = 0; i <= 1024; ++i) {
        const double t = i / 1024.0;
        const Vec3 x = bezier_point(p.control_points, t);
        arc += (x - prev).norm(), prev = x;
        for (const Obstacle& o : s.obstacles) clearance = std::min(clearance, (x - (o.center + p.t * o.velocity)).norm() - o.radius);
        worst = std::max(worst, bezier_curvature(p.control_points, t) / bound_at(s, arc));
      }
      if (!s.obstacles.empty()) {
        ASSERT_TRUE(p.min_clearance.has_value());
        EXPECT_NEAR(*p.min_clearance, clearance, 2e-4) << name << " t " << p.t;
      }
      EXPECT_TRUE(p.rom_curvature_ok) << name << " t " << p.t << ": " << p.rom_max_curvature;
      EXPECT_LE(worst, kRomCurvatureTolerance) << name << " t " << p.t;
      const double top = s.robot.kappa_profile.empty() ? s.robot.kappa_max : *std::max_element(s.robot.kappa_profile.begin(), s.robot.kappa_profile.end());
      EXPECT_LE(p.energy, 0.5 * std::pow(kRomCurvatureTolerance * top, 2) * s.robot.length * (1 + 1e-9)) << name;
      // the run of consecutive steps within tolerance, ending here: reached once it spans settle_time
      within = p.tip_error <= s.planner.tolerance ? within + 1 : 0;
      if (k + 1 < tr.steps.size()) {
        EXPECT_LT((within - 1) * s.planner.dt, s.planner.settle_time - 1e-9) << name << ": reached earlier than reported";
      }
    }
    EXPECT_EQ(tr.summary.reached, (within - 1) * s.planner.dt >= s.planner.settle_time - 1e-9) << name;
    EXPECT_EQ(tr.summary.final_tip_error, tr.steps.back().tip_error);
    EXPECT_EQ(tr.summary.rom_curvature_violations, 0) << name;
  }
}

// A sphere of 20 mm sweeps at 0.1 m/s across the middle of a fixed, straight arm (the target straight
// ahead, out of reach; an influence range of 1 mm, so the arm feels it only once inside). Its surface
// meets the arm's line at t* = (0.1225 - 0.02) / 0.1 = 1.025 s: at step 20 (t = 1.0) the clearance is
// +2.5 mm, at step 21 (t = 1.05) -2.5 mm, and that is the first collided step. Measured against where the
// sphere started (0.1 m away) no step would collide.
TEST(Planner, AnObstacleSweepingThroughAStillArmCollidesAtItsStep) {
  const Scene s = load_test_scene("sweep_through_still_arm");
  const Trace tr = run(s);
  ASSERT_GE(tr.steps.size(), 22u);
  int first = -1;
  for (std::size_t k = 0; k < tr.steps.size() && first < 0; ++k)
    if (*tr.steps[k].min_clearance <= 0.0) first = static_cast<int>(k);
  EXPECT_EQ(first, 21);
  EXPECT_NEAR(*tr.steps[20].min_clearance, 2.5e-3, 1e-5);  // the arm is still: straight to 1e-5
  // inside, the backbone turns away at kappa_max (the gradient points out): never deeper than the straight arm
  EXPECT_LT(*tr.steps[21].min_clearance, 0.0);
  EXPECT_GT(*tr.steps[21].min_clearance, -2.5e-3 - 1e-5);
  EXPECT_NEAR(*tr.steps[0].min_clearance, 0.1025, 1e-5);
  EXPECT_TRUE(tr.summary.collided);
  EXPECT_LT(*tr.summary.min_clearance, 0.0);
}

// The concave trap: the base walks into the cup and stops there (its speed falls with the arm's
// clearance); the planner says it stalled, and the arm never touched an obstacle.
TEST(Planner, ConcaveTrapReportsAStall) {
  Scene s = load_preset("concave_trap");
  s.planner.mode = PlannerMode::thesis;  // the thesis's law (the guided planner goes round: test_planner_generated)
  const Trace tr = run(s);
  EXPECT_TRUE(tr.summary.stalled);
  EXPECT_FALSE(tr.summary.reached);
  EXPECT_FALSE(tr.summary.collided);
  EXPECT_LT(tr.summary.steps, s.planner.max_steps);  // it stopped, not ran out
}

// The trap explains itself: the obstacles within their influence range of the reported arm (computed
// here from the last step's control points) are named, with their neighbours closer than both influence
// ranges (the cup: no way between), and the base, outside every influence range, is said not to feel them.
TEST(Planner, TheTrapSaysWhichObstaclesHoldTheArmAndWhy) {
  Scene s = load_preset("concave_trap");
  s.planner.mode = PlannerMode::thesis;
  const Trace tr = run(s);
  ASSERT_TRUE(tr.summary.stall.has_value());
  const StallReport& why = *tr.summary.stall;
  EXPECT_EQ(why.cause, "blocked");
  const PlanStep& last = tr.steps.back();
  std::vector<int> near;
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    double c = 1e300;
    for (int k = 0; k <= 1024; ++k) c = std::min(c, surface_distance(bezier_point(last.control_points, k / 1024.0), s.obstacles[i]));
    if (c < s.obstacles[i].influence) near.push_back(static_cast<int>(i));
    EXPECT_GE(surface_distance(last.base, s.obstacles[i]), s.obstacles[i].influence);  // the base feels none
  }
  ASSERT_FALSE(near.empty());
  EXPECT_EQ(why.obstacles.front(), near.front());
  std::vector<int> named = why.obstacles;
  std::sort(named.begin(), named.end());
  EXPECT_EQ(named, (std::vector<int>{0, 1, 2, 3, 4}));  // the cup's five spheres overlap their neighbours' ranges
  EXPECT_NE(why.reason.find("obstacles 0, 1, 2, 3 and 4"), std::string::npos) << why.reason;
  EXPECT_NE(why.reason.find("which they do not reach"), std::string::npos) << why.reason;
  EXPECT_FALSE(why.suggestion.empty());
  EXPECT_EQ(plan_summary_to_json(tr.summary)["summary"]["reason"], why.reason);
}

// explain_stall's thresholds on both sides, on a straight arm from the origin along x (L = 0.33) with the
// target 0.5 m ahead and one sphere (R 20 mm, rho0 50 mm): the target 49 / 51 mm from its surface
// (inside / outside its influence), the sphere 49 / 51 mm from the arm off the line to the target, a
// second sphere whose gap to the first is just under / over their two influence ranges, and a fixed base
// with the target just beyond / within its reach.
TEST(Planner, StallCausesOnBothSidesOfTheirThresholds) {
  Scene s;
  s.robot.kind = RobotKind::mobile;
  s.robot.length = 0.33;
  s.robot.base_point = Vec3::Zero();
  s.target.point = Vec3(0.83, 0, 0);
  PlannerState st = initial_state(s);
  st.best_error = 0.5;
  PlanStep last;
  last.base = Vec3::Zero();
  for (int k = 0; k < 8; ++k) last.control_points.push_back(Vec3(0.33 * k / 7.0, 0, 0));
  last.tip = last.control_points.back();
  last.tip_error = 0.5;
  const auto cause = [&](const std::vector<Obstacle>& obs) {
    s.obstacles = obs;
    return explain_stall(s, st, last).cause;
  };
  const double R = 0.02, rho = 0.05;
  // the target inside / outside the influence range (the sphere beyond the target, off the arm's line)
  EXPECT_EQ(cause({{Vec3(0.83 + R + 0.049, 0, 0), R, rho, Vec3::Zero()}}), "target_in_influence");
  EXPECT_NE(cause({{Vec3(0.83 + R + 0.051, 0, 0.0), R, rho, Vec3::Zero()}}), "target_in_influence");
  // a sphere beside the arm (above its middle), 49 / 51 mm from it and from the line to the target
  EXPECT_EQ(cause({{Vec3(0.165, 0, R + 0.049), R, rho, Vec3::Zero()}}), "blocked");
  EXPECT_EQ(cause({{Vec3(0.165, 0, R + 0.051), R, rho, Vec3::Zero()}}), "no_progress");
  // the wall: a second sphere 0.099 / 0.101 m from the first's surface (two influence ranges: 0.1 m)
  const Obstacle first{Vec3(0.165, 0, R + 0.03), R, rho, Vec3::Zero()};
  s.obstacles = {first, {first.center + Vec3(0, 0, 2 * R + 0.099), R, rho, Vec3::Zero()}};
  EXPECT_EQ(explain_stall(s, st, last).obstacles, (std::vector<int>{0, 1}));
  s.obstacles = {first, {first.center + Vec3(0, 0, 2 * R + 0.101), R, rho, Vec3::Zero()}};
  EXPECT_EQ(explain_stall(s, st, last).obstacles, (std::vector<int>{0}));
  // a fixed base: the target 0.331 m away is out of reach, 0.329 m is not
  s.robot.kind = RobotKind::fixed;
  s.obstacles.clear();
  s.target.point = Vec3(0.331, 0, 0);
  EXPECT_EQ(explain_stall(s, st, last).cause, "out_of_reach");
  s.target.point = Vec3(0.329, 0, 0);
  EXPECT_EQ(explain_stall(s, st, last).cause, "no_progress");
}

// A fixed robot never moves its base. With the target straight ahead at exactly L the backbone is
// straight and ends on it: reached at once. Put it out of reach and the planner stalls, and says so.
TEST(Planner, FixedRobotReachesOrStalls) {
  Scene s = load_preset("three_obstacles");
  s.robot.kind = RobotKind::fixed;
  s.obstacles.clear();
  s.target.point = s.robot.base_point + s.robot.length * s.robot.base_direction;
  const Trace reached = run(s);
  EXPECT_TRUE(reached.summary.reached);
  EXPECT_EQ(reached.summary.steps, 1 + static_cast<int>(std::round(s.planner.settle_time / s.planner.dt)));  // settled
  EXPECT_LT(reached.summary.final_tip_error, 1e-12);
  s.target.point = s.robot.base_point + Vec3(1.0, 0.5, 0.0);
  const Trace out_of_reach = run(s);
  EXPECT_TRUE(out_of_reach.summary.stalled);
  EXPECT_FALSE(out_of_reach.summary.reached);
  ASSERT_TRUE(out_of_reach.summary.stall.has_value());
  EXPECT_EQ(out_of_reach.summary.stall->cause, "out_of_reach") << out_of_reach.summary.stall->reason;
  for (const PlanStep& p : out_of_reach.steps) EXPECT_EQ(p.base, s.robot.base_point);
}

TEST(Planner, SameSceneSameTrace) {
  const Scene s = load_preset("three_obstacles");
  EXPECT_EQ(run(s).text, run(s).text);
}

// [3.61]: rho0 <= 1/kappa_max - Delta_max. With kappa_max = 2 / m the limit is ~0.48 m; an obstacle with
// a 0.6 m influence range violates it and is reported.
TEST(Planner, SafetyDistanceViolationIsReported) {
  Scene s = load_preset("three_obstacles");
  s.planner.max_steps = 3;
  s.obstacles[1].influence = 0.6;
  const Trace tr = run(s);
  ASSERT_EQ(tr.summary.safety_violations.size(), 1u);
  EXPECT_EQ(tr.summary.safety_violations[0], 1);
  EXPECT_NEAR(tr.summary.safety_limit, 0.5 - tr.summary.delta_max, 1e-15);
}

TEST(Scene, PresetsRoundTrip) {
  for (const char* name : {"three_obstacles", "one_obstacle", "moving_obstacle", "concave_trap"}) {
    const Scene s = load_preset(name);
    const std::string once = scene_to_json(s).dump();
    const Scene back = scene_from_json(Json::parse(once)).value();
    EXPECT_EQ(scene_to_json(back).dump(), once) << name;
  }
}

std::string error_of(const std::string& text) {
  const Result<Scene> s = scene_from_json(Json::parse(text));
  return s ? "" : s.error().message();
}

TEST(Scene, ErrorsNameTheJsonPath) {
  Json j = Json::parse(scene_to_json(load_preset("three_obstacles")).dump());
  const auto with = [&](const std::string& pointer, const Json& v) {
    Json k = j;
    k[Json::json_pointer(pointer)] = v;
    return error_of(k.dump());
  };
  EXPECT_EQ(with("/obstacles/2/radius", -1), "obstacles[2].radius: must be > 0, got -1");
  EXPECT_EQ(with("/obstacles/0/influence", 0), "obstacles[0].influence: must be > 0, got 0");
  EXPECT_EQ(with("/version", 2), "version: must be 1 (the only scene format version), got 2");
  EXPECT_EQ(with("/robot/kind", "legged"), "robot.kind: must be \"mobile\" or \"fixed\", got \"legged\"");
  EXPECT_EQ(with("/robot/length", -0.3), "robot.length: must be > 0, got -0.3");
  EXPECT_EQ(with("/robot/base/direction", Json::array({0, 0, 0})), "robot.base.direction: must not be the zero vector, got [0, 0, 0]");
  EXPECT_EQ(with("/planner/max_steps", 2.5), "planner.max_steps: must be an integer from 1 to 1000000, got 2.5");
  EXPECT_EQ(with("/planner/dt", "fast").substr(0, 11), "planner.dt:");
  EXPECT_NE(with("/obstacles/1/colour", "red").find("colour"), std::string::npos);  // unknown fields are reported
  EXPECT_NE(with("/robot/base/tilt", 1).find("tilt"), std::string::npos);
  // physical ranges (a hostile-input review crashed the planner with 5e-324 and 1e300)
  EXPECT_EQ(with("/robot/length", 5e-324), "robot.length: must be from 0.001 to 100 m, got 5e-324");
  EXPECT_EQ(with("/robot/length", 1e300), "robot.length: must be from 0.001 to 100 m, got 1e+300");
  EXPECT_EQ(with("/planner/dt", 1e300), "planner.dt: must be from 1e-06 to 10 s, got 1e+300");
  EXPECT_EQ(with("/planner/arc_steps", 100000), "planner.arc_steps: must be an integer from 200 to 10000, got 100000");
  EXPECT_EQ(with("/robot/base/point", Json::array({1e300, 0, 0})),
            "robot.base.point: must have coordinates within ±10000 m, got [1e+300, 0, 0]");
  EXPECT_EQ(with("/robot/base/direction", Json::array({1e-200, 0, 0})), "");  // tiny but not zero: accepted
  EXPECT_EQ(with("/robot/kappa_max", Json::array({2.0})), "robot.kappa_max: must be a number or an array of 2 to 1000 "
            "numbers (kappa_max at equally spaced s from 0 to L), got [2.0]");
  EXPECT_EQ(with("/robot/kappa_max", Json::array({2.0, -1})), "robot.kappa_max[1]: must be from 0.001 to 10000 1/m, got -1");
  EXPECT_EQ(with("/robot/self_avoidance", Json{{"radius", 0.01}}), "robot.self_avoidance.influence: is required");
  {  // a profile and self-avoidance round-trip
    Json k = j;
    k["robot"]["kappa_max"] = Json::array({3.0, 2.0, 1.5});
    k["robot"]["self_avoidance"] = Json{{"radius", 0.01}, {"influence", 0.02}};
    const Scene sc = scene_from_json(k).value();
    EXPECT_EQ(sc.robot.kappa_max, 3.0);
    EXPECT_EQ(scene_to_json(scene_from_json(Json::parse(scene_to_json(sc).dump())).value()).dump(), scene_to_json(sc).dump());
  }
  Json k = j;
  k["robot"].erase("base_speed");
  EXPECT_EQ(error_of(k.dump()), "robot.base_speed: is required for a mobile robot, got missing");
}

}  // namespace
}  // namespace ph
