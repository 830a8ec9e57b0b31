// The planner on scenes nobody tuned it for (issue 18): seeded witness scenes (tests/scene_generator.hpp
// says why each is solvable) and traps, the settle rule on both sides, moving targets and obstacles, and
// the two modes side by side.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/bernstein.hpp"
#include "core/guide.hpp"
#include "core/planner.hpp"
#include "core/scene_json.hpp"
#include "tests/scene_generator.hpp"

namespace ph {
namespace {

struct PlanRun {
  PlanSummary summary;
  std::vector<PlanStep> steps;
  double worst_clearance = 1e300;  // of the reported (ROM) curve over every step
  double worst_length_error = 0.0; // |length - L| over every step
  double seconds = 0.0;            // wall clock of the steps
};

PlanRun run(const Scene& s, bool keep_steps = false) {
  PlanRun r;
  PlannerState st = initial_state(s);
  PlanStep last;
  const auto start = std::chrono::steady_clock::now();
  do {
    last = plan_step(s, st);
    if (last.min_clearance) r.worst_clearance = std::min(r.worst_clearance, *last.min_clearance);
    r.worst_length_error = std::max(r.worst_length_error, std::abs(last.length - s.robot.length));
    if (keep_steps) r.steps.push_back(last);
  } while (!plan_done(s, st, s.planner.max_steps));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.summary = summarize(s, st, last);
  return r;
}

Scene preset(const std::string& name) {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/" + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  return scene_from_json(parse_json_text(ss.str(), name).value()).value();
}

// 200 witness scenes: every one has a collision-free motion (its witness) that reaches the target and
// stays, so the planner must reach it (2 mm, settled for 1 s) in >= 98 % and never touch an obstacle;
// the reported curve keeps its length L to 1e-9 at every step.
TEST(GeneratedScenes, WitnessScenesAreReachedWithoutCollision) {
  constexpr int kScenes = 200;
  int reached = 0, with_obstacles = 0, moving_obstacles = 0, moving_targets = 0;
  double worst_clearance = 1e300, worst_witness = 1e300;
  std::vector<double> times;
  std::string failures;
  for (int seed = 1; seed <= kScenes; ++seed) {
    const test::WitnessScene w = test::generate_witness_scene(static_cast<std::uint64_t>(seed));
    const Scene& s = w.scene;
    with_obstacles += !s.obstacles.empty();
    for (const Obstacle& o : s.obstacles) moving_obstacles += o.velocity.squaredNorm() > 0.0;
    moving_targets += s.target.velocity.squaredNorm() > 0.0;
    if (!s.obstacles.empty()) worst_witness = std::min(worst_witness, w.witness_clearance);
    EXPECT_LE(w.max_yaw_rate, 1.0) << s.name << ": the witness turns faster than the robot as modelled";
    EXPECT_GE(w.witness_clearance, 0.02) << s.name;  // the witness's promise, checked
    const PlanRun r = run(s);
    times.push_back(r.seconds);
    EXPECT_FALSE(r.summary.collided) << s.name << ": clearance " << r.worst_clearance;
    EXPECT_GT(r.worst_clearance, 0.0) << s.name;
    EXPECT_LE(r.worst_length_error, 1e-9 * s.robot.length) << s.name;
    if (r.summary.reached) {
      ++reached;
      EXPECT_LE(r.summary.final_tip_error, s.planner.tolerance) << s.name;  // the verdict agrees with its number
    } else {
      failures += "  " + s.name + ": " + (r.summary.stall ? r.summary.stall->reason : "max steps") + "\n";
    }
    worst_clearance = std::min(worst_clearance, r.worst_clearance);
  }
  std::sort(times.begin(), times.end());
  std::printf("[ generated ] %d witness scenes (%d with obstacles, %d moving obstacles, %d moving targets): reached %d (%.1f %%), "
              "worst clearance %.1f mm (the witnesses' worst %.1f mm), median planning time %.3f s\n%s",
              kScenes, with_obstacles, moving_obstacles, moving_targets, reached, 100.0 * reached / kScenes, 1e3 * worst_clearance,
              1e3 * worst_witness, times[times.size() / 2], failures.c_str());
  EXPECT_GE(reached, 0.98 * kScenes);
  EXPECT_GT(with_obstacles, kScenes / 2);  // the generator does put obstacles in the way
  EXPECT_GT(moving_obstacles, 20);
  EXPECT_GT(moving_targets, 20);
}

// Traps: the target inside a ring of spheres with caps above and below, 20 closed and 5 with a gap. No run
// may touch an obstacle, and each either reaches (over the ring, or through the gap) or stalls before
// max_steps with a reason that names obstacles of the ring (the first indices) holding the arm.
TEST(GeneratedScenes, TrapsNeverCollideAndEndReachedOrExplained) {
  int reached = 0, explained = 0, traps = 0;
  for (int seed = 1; seed <= 25; ++seed, ++traps) {
    const bool gap = seed > 20;
    const Scene s = test::generate_trap(static_cast<std::uint64_t>(seed), gap);
    const int ring = static_cast<int>(s.obstacles.size()) - 2;
    const PlanRun r = run(s);
    EXPECT_FALSE(r.summary.collided) << s.name;
    EXPECT_TRUE(r.summary.reached || r.summary.stalled) << s.name << ": ran to max_steps";
    if (r.summary.reached) ++reached;
    if (r.summary.stalled) {
      ASSERT_TRUE(r.summary.stall.has_value()) << s.name;
      const StallReport& why = *r.summary.stall;
      EXPECT_EQ(why.cause, "blocked") << s.name << ": " << why.reason;
      const bool names_ring = std::any_of(why.obstacles.begin(), why.obstacles.end(), [&](int i) { return i < ring; });
      EXPECT_TRUE(names_ring) << s.name << ": " << why.reason;
      EXPECT_NE(why.reason.find("obstacle"), std::string::npos) << why.reason;
      explained += why.cause == "blocked" && names_ring;
    }
  }
  std::printf("[ generated ] %d traps (20 closed, 5 with a gap): reached %d, stalled blocked by the ring's obstacles %d\n", traps, reached, explained);
  EXPECT_EQ(reached + explained, traps);
}

// The guide's contract with moving obstacles: along its route, the arm at each point (coarse, facing the
// target, as the guide models it) clears each obstacle where that obstacle will be when the base gets
// there at v_d. A sphere crosses the straight route 6 s in, when the arm would be there, and is 0.3 m to
// the side at t = 0: the route that leaves it out runs into it at those times, the swept one does not.
TEST(Guide, ARouteClearsMovingObstaclesWhereTheyWillBeOnArrival) {
  Scene s = preset("one_obstacle");
  s.target.point = Vec3(1.2, 0.0, 0.36);
  s.obstacles = {{Vec3(0.9, -0.3, 0.33), 0.06, 0.05, Vec3(0.0, 0.05, 0.0)}};
  const GuideOptions opt = guide_options(s);
  const auto worst = [&](const GuideRoute& r) {
    double len = 0.0, c = 1e300;
    const BackboneOptions bo = backbone_options(s, opt.arc_steps);
    for (std::size_t k = 0; k < r.points.size(); ++k) {
      if (k > 0) len += (r.points[k] - r.points[k - 1]).norm();
      const double t_a = len / s.robot.base_speed;
      const PotentialField f = field_at(s, t_a);
      const Backbone arm = sliding_mode_backbone(r.points[k], world_direction(s, facing_heading(r.points[k], f.target, 0.0)), f, bo);
      for (const Vec3& p : arm.points) c = std::min(c, surface_distance(p, f.obstacles[0]));
    }
    return c;
  };
  const GuideRoute swept = plan_guide(s, s.robot.base_point, 0.0, true, opt);
  const GuideRoute ignoring = plan_guide(s, s.robot.base_point, 0.0, false, opt);
  ASSERT_TRUE(swept.found);
  ASSERT_TRUE(ignoring.found);
  EXPECT_GE(worst(swept), opt.min_clearance);
  EXPECT_LT(worst(ignoring), 0.0);
  std::printf("[ guide ] swept route %.3f m, clearance at arrival %.1f mm; ignoring the sphere %.3f m, %.1f mm\n", swept.length,
              1e3 * worst(swept), ignoring.length, 1e3 * worst(ignoring));
}

// Settling: with settle_time 0 the run ends at the first step within tolerance; with 1 s it ends exactly
// 20 steps (dt = 0.05) later, every step between them within tolerance: not one step earlier.
TEST(GeneratedScenes, ReachedMeansWithinToleranceForTheSettleTime) {
  Scene s = test::generate_witness_scene(3).scene;
  s.planner.settle_time = 0.0;
  const PlanRun first = run(s, true);
  ASSERT_TRUE(first.summary.reached);
  s.planner.settle_time = 1.0;
  const PlanRun settled = run(s, true);
  ASSERT_TRUE(settled.summary.reached);
  const int k0 = first.summary.steps - 1;
  ASSERT_EQ(settled.summary.steps - 1, k0 + 20);
  for (int k = k0; k <= k0 + 20; ++k) EXPECT_LE(settled.steps[k].tip_error, s.planner.tolerance) << k;
  EXPECT_GT(settled.steps[k0 - 1].tip_error, s.planner.tolerance);
  // one step short of the settle time is not reached
  s.planner.settle_time = 1.0;
  s.planner.max_steps = k0 + 20;  // stops after step k0 + 19
  EXPECT_FALSE(run(s).summary.reached);
}

// A target moving at 10 mm/s (the case) is tracked with its velocity: reached and settled, never
// stalled, and the tip error shrinks over every second until it is within tolerance.
TEST(GeneratedScenes, AMovingTargetIsTrackedAndReached) {
  Scene s = preset("one_obstacle");
  s.obstacles.clear();
  s.target.velocity = Vec3(0.0, 0.01, 0.0);
  const PlanRun r = run(s, true);
  EXPECT_TRUE(r.summary.reached);
  EXPECT_FALSE(r.summary.stalled);
  // closing in: over every second of the run the tip gets closer, until it is within tolerance
  const std::size_t second = static_cast<std::size_t>(std::round(1.0 / s.planner.dt));
  for (std::size_t k = 0; k + second < r.steps.size(); ++k)
    if (r.steps[k].tip_error > s.planner.tolerance) {
      EXPECT_LT(r.steps[k + second].tip_error, r.steps[k].tip_error) << "t " << r.steps[k].t;
    }
}

// The moving_obstacle preset's sphere does cross the arm's route: with the arm's run made without it, the
// sphere (where it is at each step) comes within its influence range of that arm. The guided planner
// reaches the target without touching it; the thesis's law, which does not look at the obstacle's
// motion, comes closer.
TEST(GeneratedScenes, TheMovingObstaclePresetCrossesTheArmsRouteAndIsAvoided) {
  const Scene s = preset("moving_obstacle");
  ASSERT_EQ(s.obstacles.size(), 1u);
  Scene free = s;
  free.obstacles.clear();
  const PlanRun alone = run(free, true);
  const Obstacle& o = s.obstacles[0];
  double closest = 1e300;
  for (const PlanStep& p : alone.steps) {
    const PowerPoly<Vec3> curve(p.control_points);
    for (int i = 0; i <= 64; ++i) closest = std::min(closest, (curve(i / 64.0) - o.center_at(p.t)).norm() - o.radius);
  }
  EXPECT_LT(closest, 0.0) << "the sphere would hit the arm that ignores it";
  const PlanRun guided = run(s);
  EXPECT_TRUE(guided.summary.reached);
  EXPECT_FALSE(guided.summary.collided);
  Scene thesis = s;
  thesis.planner.mode = PlannerMode::thesis;
  const PlanRun law = run(thesis);
  std::printf("[ moving obstacle ] without the sphere the arm comes %.1f mm inside it; guided clearance %.1f mm, thesis %.1f mm\n",
              -1e3 * closest, 1e3 * guided.worst_clearance, 1e3 * law.worst_clearance);
  EXPECT_GT(guided.worst_clearance, law.worst_clearance);
}

// The two modes side by side on the trap preset: the thesis's base law stops in APF's local minimum in
// front of the cup (an explained stall), the guided planner goes round it and reaches the target.
TEST(GeneratedScenes, TheThesisModeStopsInTheLocalMinimumTheGuideEscapes) {
  Scene s = preset("concave_trap");
  const PlanRun guided = run(s);
  EXPECT_TRUE(guided.summary.reached);
  EXPECT_FALSE(guided.summary.collided);
  s.planner.mode = PlannerMode::thesis;
  const PlanRun thesis = run(s);
  EXPECT_TRUE(thesis.summary.stalled);
  EXPECT_FALSE(thesis.summary.collided);
  ASSERT_TRUE(thesis.summary.stall.has_value());
  EXPECT_EQ(thesis.summary.stall->cause, "blocked");
}

}  // namespace
}  // namespace ph
