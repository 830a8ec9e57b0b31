// The gripper beyond its presets (issue 19): the optimal pressures against an independent scan, both
// sides of every threshold of the hold verdict, and seeded random caps with random pushes, each verdict
// checked against the numbers beside it.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "core/eb_inverse.hpp"
#include "core/validation.hpp"
#include "core/grasp.hpp"
#include "core/grasp_envelope.hpp"
#include "core/grasp_json.hpp"
#include "core/json_io.hpp"
#include "tests/grasp_presets.hpp"

using namespace ph;
using namespace ph::gripper;
using namespace ph::test;

namespace {

// Every cause a failed hold may give (docs/gripper.md).
const std::set<std::string> kCauses = {"pressure_limit", "approach_cut", "approach_stalled", "force_band", "shape_bound", "through_flesh", "left_grasp", "incomplete"};

GraspSim run(const GraspScene& s) {
  GraspSim sim = *start_grasp(s);
  for (int n = 0; n <= sim.steps(); ++n) step_grasp(sim);
  judge_grasp(sim);
  return sim;
}

ContactState contact_at(const FingerSpec& f, const FingerGoal& g, const CapProfile& cap, double k, double p0, double p1) {
  ContactInput in;
  in.segments = f.segments;
  in.segments[0].chambers[0].pressure = p0;
  in.segments[1].chambers[0].pressure = p1;
  in.base_u = g.base_u;
  in.thickness = f.thickness;
  in.cap = &cap;
  in.contact_stiffness = k;
  return solve_contact(in, f);
}

// The verdict and every number beside it agree: holds exactly when no cause is given, and each cause
// is what its numbers say.
void expect_verdict_agrees(const GraspScene& s, const GraspResult& r, const std::string& what) {
  EXPECT_EQ(r.holds, r.causes.empty()) << what;
  EXPECT_EQ(r.messages.size(), r.causes.size()) << what;
  for (const std::string& c : r.causes) EXPECT_TRUE(kCauses.count(c)) << what << ": " << c;
  const auto has = [&](const char* c) { return std::find(r.causes.begin(), r.causes.end(), c) != r.causes.end(); };
  bool force_out = false, shape_out = false, through = false;
  for (std::size_t i = 0; i < r.fingers.size(); ++i) {
    const FingerResult& f = r.fingers[i];
    EXPECT_TRUE(std::isfinite(f.achieved_error) && std::isfinite(f.max_force_deviation_after_push) && std::isfinite(f.max_penetration)) << what;
    force_out = force_out || f.max_force_deviation_after_push > s.control.force_band;
    shape_out = shape_out || f.achieved_error > s.control.shape_bound * f.length;
    through = through || f.max_penetration > 0.5 * s.gripper.fingers[i].thickness;
    if (!f.best_error) continue;  // the diagnosis: only for a finger past the bound, its message saying which side its best is on
    EXPECT_GT(f.achieved_error, s.control.shape_bound * f.length) << what << " " << f.name;
    const bool reach = *f.best_error <= s.control.shape_bound * f.length;
    int said = 0;
    for (const std::string& m : r.messages)
      if (m.rfind(f.name + ": its shape", 0) == 0)
        said += m.find(reach ? "the regulation lost that optimum" : "out of the fingers' reach") != std::string::npos;
    EXPECT_EQ(said, 1) << what << " " << f.name;
  }
  EXPECT_EQ(has("force_band"), force_out) << what;
  EXPECT_EQ(has("shape_bound"), shape_out) << what;
  EXPECT_EQ(has("through_flesh"), through) << what;
  double residual = 0.0;
  for (const GraspSample& smp : r.samples) residual = std::max(residual, smp.residual);
  EXPECT_EQ(has("left_grasp"), residual > 1e-3) << what;
}

}  // namespace

// ---- the cap's index ------------------------------------------------------------------------------

// cap_distance through the index gives the brute force's answers (distance, side, normal) at random
// points over and around every preset's cap, the flat and the curled-under ones.
TEST(GraspCapIndex, TheIndexGivesTheBruteForcesAnswers) {
  std::mt19937 rng(7);
  for (const char* name : kPresets) {
    const CapProfile indexed = *cap_profile(preset(name).cap);
    ASSERT_TRUE(indexed.index) << name;
    CapProfile brute = indexed;
    brute.index.reset();
    Eigen::Vector2d lo = indexed.meridian[0], hi = lo;
    for (const Eigen::Vector2d& p : indexed.meridian) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    std::uniform_real_distribution<double> x(0.0, hi.x() + 0.03), y(lo.y() - 0.03, hi.y() + 0.03);
    for (int n = 0; n < 20000; ++n) {
      const Eigen::Vector2d q(x(rng), y(rng));
      Eigen::Vector2d na, nb;
      const double a = cap_distance(indexed, q, &na), b = cap_distance(brute, q, &nb);
      ASSERT_EQ(a, b) << name << " at " << q.transpose();
      ASSERT_EQ(na, nb) << name << " at " << q.transpose();
    }
  }
}

// shape_error (the largest distance of the nodes to the goal's polyline at L / 200, its search pruned
// and started at each node's share of the length) equals every segment's minimum, for nodes near their
// share, in reverse order (the start far from the answer) and scattered around the goal.
TEST(GraspShapeError, ThePrunedSearchGivesEverySegmentsAnswer) {
  std::mt19937 rng(23);
  for (const char* name : kPresets) {
    const GraspSim sim = *start_grasp(preset(name));
    for (const FingerResult& f : sim.result.fingers) {
      std::vector<double> s;
      for (int i = 0; i <= 200; ++i) s.push_back(f.goal.length * i / 200.0);
      std::vector<Eigen::Vector2d> line;
      for (const Vec3& p : bezier_points_at_arc_lengths(f.goal.control_points, s)) line.push_back(p.head<2>());
      const auto brute = [&](const std::vector<Eigen::Vector2d>& nodes) {
        double worst = 0.0;
        for (const Eigen::Vector2d& q : nodes) {
          double best = (q - line[0]).norm();
          for (std::size_t i = 1; i < line.size(); ++i) {
            const Eigen::Vector2d a = line[i - 1], ab = line[i] - a;
            const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
            best = std::min(best, (q - (a + t * ab)).norm());
          }
          worst = std::max(worst, best);
        }
        return worst;
      };
      std::normal_distribution<double> jitter(0.0, 0.004);
      std::uniform_real_distribution<double> u(-0.02, 0.12);
      for (int n = 0; n < 50; ++n) {
        std::vector<Eigen::Vector2d> nodes;
        for (int i = 0; i <= 20; ++i) nodes.push_back(line[static_cast<std::size_t>(10 * i)] + Eigen::Vector2d(jitter(rng), jitter(rng)));
        if (n % 3 == 1) std::reverse(nodes.begin(), nodes.end());
        if (n % 3 == 2)
          for (Eigen::Vector2d& q : nodes) q = Eigen::Vector2d(f.goal.base_u + u(rng), u(rng) - 0.05);
        EXPECT_NEAR(shape_error(f.goal, nodes), brute(nodes), 1e-15) << name << " " << f.name << " case " << n;
      }
    }
  }
}

// ---- the optimal pressures ------------------------------------------------------------------------

// A finger of two phalanges alone on the centred cap: the set point is one equation in two pressures, so
// the feasible pressures are a curve, in branches (the FSR is not monotone). An independent scan along
// the optimum's branch (the distal pressure on a grid of 41, the proximal one the crossing of the set
// point nearest the last, bisected) finds the branch's least shape error; the optimiser's is no worse,
// within what the grid's spacing can hide (the change between the scan's best and its neighbours). And it is never worse than the equivalent-curvature pressures [5.15]-[5.16], as they are
// or moved to the set point.
TEST(GraspOptimal, TheOptimumBeatsAScanAlongTheForceConstraint) {
  for (const char* name : {"cap45_sphere", "cap45_flat"}) {
    GraspScene s = preset(name);
    s.control.mode = ControlMode::thesis;  // the goals alone; finger_optimum is the optimal mode's per-finger search
    const GraspSim sim = *start_grasp(s);
    for (std::size_t i = 0; i < s.gripper.fingers.size(); ++i) {
      const FingerSpec& f = s.gripper.fingers[i];
      const FingerGoal& g = sim.result.fingers[i].goal;
      const ShapeOptimum o = finger_optimum(s, sim.cap, g, f);
      ASSERT_TRUE(o.force_met) << name << " " << f.name;
      EXPECT_NEAR(o.fsr, s.control.force_setpoint, 1e-3 * s.control.force_setpoint);
      EXPECT_LE(o.error, o.start_error) << name << " " << f.name;
      EXPECT_LE(o.error, o.equivalent_error) << name << " " << f.name;
      // the scan follows the optimum's branch: from its distal pressure outward in both directions, each
      // grid value's proximal pressure the crossing of the set point nearest the last one's
      std::vector<double> scan(41, INFINITY);
      const double lo1 = f.segments[0].pressure_min, hi1 = f.segments[0].pressure_max;
      const double lo2 = f.segments[1].pressure_min, hi2 = f.segments[1].pressure_max;
      const auto gap = [&](double p1, double p2) { return contact_at(f, g, sim.cap, s.cap.contact_stiffness, p1, p2).fsr - s.control.force_setpoint; };
      const auto crossing = [&](double p2, double near) {  // the root of gap(., p2) nearest `near`, or NaN
        double best = NAN;
        double a = lo1, fa = gap(a, p2);
        for (int j = 1; j <= 40; ++j) {
          const double b = lo1 + (hi1 - lo1) * j / 40.0, fb = gap(b, p2);
          if ((fa > 0) != (fb > 0)) {
            double x = a, y = b, fx = fa;
            for (int it = 0; it < 40; ++it) {
              const double m = 0.5 * (x + y), fm = gap(m, p2);
              if ((fm > 0) == (fx > 0)) x = m, fx = fm;
              else y = m;
            }
            const double root = 0.5 * (x + y);
            if (std::isnan(best) || std::abs(root - near) < std::abs(best - near)) best = root;
          }
          a = b, fa = fb;
        }
        return best;
      };
      const int k0 = static_cast<int>(std::lround((o.pressures[1] - lo2) / (hi2 - lo2) * 40.0));
      for (int dir : {-1, 1}) {
        double p1 = o.pressures[0];
        for (int k = dir < 0 ? k0 : k0 + 1; k >= 0 && k <= 40; k += dir) {
          const double p2 = lo2 + (hi2 - lo2) * k / 40.0, root = crossing(p2, p1);
          if (std::isnan(root) || std::abs(root - p1) > 0.1 * (hi1 - lo1)) break;  // the branch ends (or jumps to another)
          p1 = root;
          scan[static_cast<std::size_t>(k)] = shape_error(g, contact_at(f, g, sim.cap, s.cap.contact_stiffness, p1, p2).nodes);
        }
      }
      const std::size_t best = static_cast<std::size_t>(std::min_element(scan.begin(), scan.end()) - scan.begin());
      ASSERT_TRUE(std::isfinite(scan[best])) << name << " " << f.name;
      double slack = 0.0;
      for (std::size_t n : {best - 1, best + 1})
        if (n < scan.size() && std::isfinite(scan[n])) slack = std::max(slack, std::abs(scan[n] - scan[best]));
      EXPECT_LE(o.error, scan[best] + slack) << name << " " << f.name << ": the scan's best " << scan[best] << " at p2 = " << lo2 + (hi2 - lo2) * best / 40.0;
    }
  }
}

// End to end, on every preset: the whole grasp's optimum (the cap centred where it balances, the flesh
// fresh) puts each finger no farther from its goal than the equivalent-curvature pressures [5.15]-[5.16]
// do, as they are or moved to the set point; and after the run, push and creep included, the worst
// finger (the verdict's measure) is closer to its goal than under the thesis's regulation (the goal's
// pressures, the proximal one scaled), and so is the fingers' mean.
TEST(GraspOptimal, EveryPresetsShapeBeatsTheEquivalentCurvaturePressures) {
  for (const char* name : kPresets) {
    GraspScene s = preset(name);
    s.load_directions = 0;
    const GraspResult optimal = *simulate_grasp(s);
    s.control.mode = ControlMode::thesis;
    const GraspResult thesis = *simulate_grasp(s);
    double worst_optimal = 0.0, worst_thesis = 0.0, mean_optimal = 0.0, mean_thesis = 0.0;
    for (std::size_t i = 0; i < optimal.fingers.size(); ++i) {
      const FingerResult& f = optimal.fingers[i];
      ASSERT_TRUE(f.optimum) << name;
      EXPECT_LE(f.optimum->error, f.optimum->equivalent_error) << name << " " << f.name;
      EXPECT_LE(f.optimum->error, f.optimum->start_error) << name << " " << f.name;
      worst_optimal = std::max(worst_optimal, f.achieved_error / f.length);
      worst_thesis = std::max(worst_thesis, thesis.fingers[i].achieved_error / f.length);
      mean_optimal += f.achieved_error / f.length / 3;
      mean_thesis += thesis.fingers[i].achieved_error / f.length / 3;
    }
    EXPECT_LT(worst_optimal, worst_thesis) << name;
    EXPECT_LT(mean_optimal, mean_thesis) << name;
    std::printf("%s: worst %.2f %% of L (thesis %.2f %%), mean %.2f %% (thesis %.2f %%)\n", name, 100 * worst_optimal, 100 * worst_thesis, 100 * mean_optimal, 100 * mean_thesis);
    EXPECT_TRUE(optimal.holds) << name << ": " << (optimal.messages.empty() ? "" : optimal.messages[0]);
  }
}

// ---- both sides of every threshold of the verdict ----------------------------------------------------

// The shape bound and the force band, each just above and just below what a run reached: the verdict
// turns on exactly that finger's number (the run judged again, its samples the same).
TEST(GraspVerdict, TheShapeBoundAndTheForceBandOnBothSides) {
  const GraspScene s = preset("cap45_sphere");
  GraspSim sim = run(s);
  ASSERT_TRUE(sim.result.holds);
  double shape = 0.0, force = 0.0;
  for (const FingerResult& f : sim.result.fingers) shape = std::max(shape, f.achieved_error / f.length), force = std::max(force, f.max_force_deviation_after_push);
  ASSERT_GT(shape, 0.0);
  ASSERT_GT(force, 0.0);
  const auto judged = [&](double bound, double band) {
    sim.scene.control.shape_bound = bound;
    sim.scene.control.force_band = band;
    judge_grasp(sim);
    return sim.result;
  };
  EXPECT_TRUE(judged(shape * (1 + 1e-9), force * (1 + 1e-9)).holds);
  GraspResult r = judged(shape * (1 - 1e-9), force * (1 + 1e-9));
  EXPECT_FALSE(r.holds);
  EXPECT_EQ(r.causes, std::vector<std::string>{"shape_bound"});
  r = judged(shape * (1 + 1e-9), force * (1 - 1e-9));
  EXPECT_FALSE(r.holds);
  EXPECT_EQ(r.causes, std::vector<std::string>{"force_band"});
  expect_verdict_agrees(sim.scene, r, "cap45_sphere rejudged");
}

// A finger that settles between 10 % and 20 % off its set point fails the default band (10 %) and passes
// a 20 % one: the goal's pressures held open-loop (thesis mode, no PI), whose FSRs do not depend on the
// set point, with each finger's set point placed so that it settles 15 % off it.
TEST(GraspVerdict, AFingerSettlingFifteenPercentOffFailsTheDefaultBand) {
  GraspScene s = preset("cap45_sphere");
  s.push.reset();
  s.control.mode = ControlMode::thesis;
  s.control.kp = s.control.ki = 0.0;
  s.load_directions = 0;
  GraspSim sim = run(s);
  // each finger's set point placed so that its own worst deviation is 15 %: above the centre of its
  // range of readings, worst_f(F) = 1 - min_f / F rises with F
  for (std::size_t i = 0; i < sim.result.fingers.size(); ++i) {
    double lo = INFINITY, hi = 0.0;
    for (const GraspSample& smp : sim.result.samples)
      if (smp.t >= sim.result.settle_from) lo = std::min(lo, smp.fingers[i].fsr), hi = std::max(hi, smp.fingers[i].fsr);
    const auto worst = [&](double F) { return std::max(hi - F, F - lo) / F; };
    double a = 0.5 * (lo + hi), b = 10 * hi;
    ASSERT_LT(worst(a), 0.15) << i;
    for (int it = 0; it < 100; ++it) {
      const double m = 0.5 * (a + b);
      (worst(m) < 0.15 ? a : b) = m;
    }
    for (GraspSample& smp : sim.result.samples) smp.fingers[i].setpoint = a;  // the verdict judges each reading against its step's set point
    ASSERT_NEAR(worst(a), 0.15, 1e-9);
  }
  judge_grasp(sim);
  EXPECT_TRUE(std::count(sim.result.causes.begin(), sim.result.causes.end(), "force_band") > 0);
  sim.scene.control.force_band = 0.20;
  judge_grasp(sim);
  EXPECT_EQ(std::count(sim.result.causes.begin(), sim.result.causes.end(), "force_band"), 0);
}

// ---- the set points ----------------------------------------------------------------------------------

// The hold's set points (optimal mode) are chosen with the pressures: on every preset they differ, their
// mean is control.force_setpoint (the sum row's tolerance puts it within 0.1 % / N of it), each lies
// within [0.5, 2] x force_setpoint, each finger's FSR at the optimum meets its own set point (to 0.1 % of
// their mean), and the worst finger's shape error at the optimum (the verdict's measure, a fraction of L)
// is no worse than with every set point equal (control.equal_setpoints, each finger at force_setpoint):
// the same search with more freedom, from the same start.
TEST(GraspSetpoints, TheHoldsSetPointsKeepTheirMeanAndRangeAndShapeNoWorseThanEqualOnes) {
  for (const char* name : kPresets) {
    GraspScene s = preset(name);
    const GraspSim chosen = *start_grasp(s);
    s.control.equal_setpoints = true;
    const GraspSim equal = *start_grasp(s);
    const double F = s.control.force_setpoint;
    const std::size_t n = chosen.result.fingers.size();
    double mean = 0.0, worst_chosen = 0.0, worst_equal = 0.0, lo = INFINITY, hi = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const FingerResult& f = chosen.result.fingers[i];
      ASSERT_TRUE(f.optimum && f.optimum->force_met) << name << " " << f.name;
      mean += f.setpoint / static_cast<double>(n);
      lo = std::min(lo, f.setpoint), hi = std::max(hi, f.setpoint);
      EXPECT_GE(f.setpoint, 0.5 * F) << name << " " << f.name;
      EXPECT_LE(f.setpoint, 2.0 * F) << name << " " << f.name;
      EXPECT_NEAR(f.optimum->fsr, f.setpoint, 1e-3 * F) << name << " " << f.name;
      EXPECT_EQ(chosen.state[i].setpoint, f.setpoint) << "the regulation starts at the hold's set point";
      EXPECT_EQ(equal.result.fingers[i].setpoint, F) << name;
      EXPECT_NEAR(equal.result.fingers[i].optimum->fsr, F, 1e-3 * F) << name;
      worst_chosen = std::max(worst_chosen, f.optimum->error / f.length);
      worst_equal = std::max(worst_equal, equal.result.fingers[i].optimum->error / f.length);
    }
    EXPECT_GT(hi - lo, 0.05 * F) << name << ": the joint optimum chose them (a failed one leaves them all at F)";
    EXPECT_NEAR(mean, F, 1e-3 * F / static_cast<double>(n)) << name;
    EXPECT_LE(worst_chosen, worst_equal) << name;
    std::printf("%s: set points %.3f %.3f %.3f N; the optimum's worst finger %.2f %% of L (equal set points %.2f %%)\n", name, chosen.result.fingers[0].setpoint,
                chosen.result.fingers[1].setpoint, chosen.result.fingers[2].setpoint, 100 * worst_chosen, 100 * worst_equal);
  }
}

// The set points move together toward their targets, the farthest by kSetpointSpeed x force_setpoint per
// second, so their mean stays force_setpoint at every step (to the targets' 0.1 % / N). The shape loop
// gives new targets only while the cap's observed load (besides the fingers and the stem) is at most
// kQuiet x force_setpoint: under a steady horizontal load just under that every finger's target moves
// over the run, just over it each stays the hold's; under the preset's 1 N push (3-4 s) the targets stay
// what they were when it began, and they move again after it. With control.equal_setpoints every set
// point stays force_setpoint.
TEST(GraspSetpoints, TheSetPointsRampTogetherAndKeepTheirTargetsUnderALoad) {
  const GraspScene preset45 = preset("cap45_sphere");
  const double F = preset45.control.force_setpoint, ramp = kSetpointSpeed * F * preset45.control.dt;
  const auto run_with = [&](std::optional<PushSpec> push, bool equal) {
    GraspScene t = preset45;
    t.load_directions = 0;
    t.control.equal_setpoints = equal;
    t.push = push;
    GraspSim sim = *start_grasp(t);
    for (int n = 0; n <= sim.steps(); ++n) step_grasp(sim);
    const std::size_t nf = sim.state.size();
    for (std::size_t n = 0; n < sim.history.size(); ++n) {
      double mean = 0.0;
      for (std::size_t i = 0; i < nf; ++i) {
        const FingerState& f = sim.history[n][i];
        const double before = n == 0 ? sim.result.fingers[i].setpoint : sim.history[n - 1][i].setpoint;
        EXPECT_LE(std::abs(f.setpoint - before), ramp * (1 + 1e-9)) << "step " << n << " finger " << i;
        EXPECT_EQ(sim.result.samples[n].fingers[i].setpoint, f.setpoint);
        if (equal) {
          EXPECT_EQ(f.setpoint, F);
        }
        mean += f.setpoint / static_cast<double>(nf);
      }
      EXPECT_NEAR(mean, F, 1e-3 * F / static_cast<double>(nf)) << "step " << n;
    }
    return sim;
  };
  // how many targets each finger had over the run
  const auto targets = [](const GraspSim& sim, std::size_t i) {
    std::set<double> seen;
    for (const std::vector<FingerState>& st : sim.history) seen.insert(st[i].setpoint_target);
    return seen.size();
  };
  const double forever = 2 * preset45.control.duration;
  const GraspSim under = run_with(PushSpec{0.0, forever, Vec3(0.0, 0.9 * kQuiet * F, 0.0)}, false);
  const GraspSim over = run_with(PushSpec{0.0, forever, Vec3(0.0, 1.1 * kQuiet * F, 0.0)}, false);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GT(targets(under, i), 1u) << i;
    EXPECT_EQ(targets(over, i), 1u) << i;
  }
  const GraspSim pushed = run_with(preset45.push, false);
  const PushSpec& p = *preset45.push;
  const auto step_at = [&](double t) { return static_cast<std::size_t>(std::lround(t / preset45.control.dt)); };
  // the shape loop at t = start sees the last equilibrium before the push (it may give new targets); the
  // ones after, up to the first after the push's end, see the push
  const std::size_t first = step_at(p.start), period = step_at(pushed.scene.control.shape_period), until = step_at(p.start + p.duration) + period;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t n = first; n < until; ++n) EXPECT_EQ(pushed.history[n][i].setpoint_target, pushed.history[first][i].setpoint_target) << "step " << n;
    std::set<double> after;
    for (std::size_t n = until; n < pushed.history.size(); ++n) after.insert(pushed.history[n][i].setpoint_target);
    EXPECT_GT(after.size(), 1u) << i << ": the targets move again after the push";
  }
  run_with(std::nullopt, true);
}

// ---- seeded random caps, random pushes -----------------------------------------------------------------

// The supervisor's rule, on both sides of each of its thresholds: a PI at the end of its reach (+1) with
// its force below the band (1 - force_band of the set point) has passed the FSR's peak; just inside the
// band, just short of the reach, wound the other way, or in the thesis's mode, it has not.
TEST(GraspRegulation, APiWoundToItsReachBelowTheBandHasPassedThePeak) {
  const GraspScene s = preset("cap45_sphere");
  const GraspSim sim = *start_grasp(s);
  FingerState f = sim.state[0];
  const double edge = (1.0 - s.control.force_band) * f.setpoint;
  f.alpha_i = 1.0;
  f.fsr = edge * (1 - 1e-9);
  EXPECT_TRUE(past_peak(f, s.control));
  f.fsr = edge * (1 + 1e-9);
  EXPECT_FALSE(past_peak(f, s.control));
  f.fsr = 0.0;
  EXPECT_TRUE(past_peak(f, s.control));
  f.alpha_i = 1.0 - 1e-9;
  EXPECT_FALSE(past_peak(f, s.control));
  f.alpha_i = -1.0;
  EXPECT_FALSE(past_peak(f, s.control));
  f.alpha_i = 1.0;
  ControlSpec thesis = s.control;
  thesis.mode = ControlMode::thesis;
  EXPECT_FALSE(past_peak(f, thesis));
}

// The supervisor: a finger past the peak starts recovering with its integral reset, and stays so while its
// force is below the band (just outside it: still recovering; just inside: back to the PI). A finger not
// past the peak never starts; in the thesis's mode none does.
TEST(GraspRegulation, AFingerPastThePeakHoldsItsCentreUntilItsForceIsBackInTheBand) {
  const GraspScene s = preset("cap45_sphere");
  const GraspSim sim = *start_grasp(s);
  FingerState f = sim.state[0];
  const double edge = (1.0 - s.control.force_band) * f.setpoint;
  f.alpha_i = 0.7;
  f.fsr = 0.0;
  EXPECT_FALSE(recovering(f, s.control));  // below the band but not at the reach: the PI's own work
  EXPECT_EQ(f.alpha_i, 0.7);
  f.alpha_i = 1.0;
  EXPECT_TRUE(recovering(f, s.control));
  EXPECT_EQ(f.alpha_i, 0.0);
  f.fsr = edge * (1 - 1e-9);
  EXPECT_TRUE(recovering(f, s.control));
  f.fsr = edge * (1 + 1e-9);
  EXPECT_FALSE(recovering(f, s.control));
  EXPECT_FALSE(f.recovering);
  EXPECT_FALSE(recovering(f, s.control));  // and it does not start again without passing the peak again
  FingerState g = sim.state[0];
  g.alpha_i = 1.0;
  g.fsr = 0.0;
  ControlSpec thesis = s.control;
  thesis.mode = ControlMode::thesis;
  EXPECT_FALSE(recovering(g, thesis));
  EXPECT_EQ(g.alpha_i, 1.0);
}

// The shape's diagnosis on both sides of the bound: with the bound just under a finger's achieved error the
// finger fails it, and the whole grasp's best pressures at the flesh's final give are computed; the message
// says the regulation lost the optimum when that best is within the bound and that the bound is out of the
// fingers' reach when it is not, and quotes the number. A finger that meets the bound gets no diagnosis.
TEST(GraspVerdict, AShapeFailureSaysWhetherTheBestPressuresMeetTheBound) {
  GraspScene s = preset("cap45_sphere");
  s.load_directions = 0;
  GraspSim sim = run(s);
  ASSERT_TRUE(sim.result.holds);
  std::size_t worst = 0;
  for (std::size_t i = 0; i < sim.result.fingers.size(); ++i)
    if (sim.result.fingers[i].achieved_error / sim.result.fingers[i].length > sim.result.fingers[worst].achieved_error / sim.result.fingers[worst].length) worst = i;
  const FingerResult& w = sim.result.fingers[worst];
  const auto diagnosed = [&](double bound) {
    sim.scene.control.shape_bound = bound;
    for (FingerResult& f : sim.result.fingers) f.best_error.reset();
    judge_grasp(sim);
    diagnose_shape(sim);
    return sim.result;
  };
  GraspResult r = diagnosed(w.achieved_error / w.length * (1 - 1e-9));
  ASSERT_EQ(r.causes, std::vector<std::string>{"shape_bound"});
  for (std::size_t i = 0; i < r.fingers.size(); ++i) EXPECT_EQ(r.fingers[i].best_error.has_value(), i == worst) << i;
  ASSERT_TRUE(r.fingers[worst].best_error);
  const double best = *r.fingers[worst].best_error / w.length;
  std::printf("%s: achieved %.3f %% of L, best at the flesh's give %.3f %%\n", w.name.c_str(), 100 * w.achieved_error / w.length, 100 * best);
  // the best is under the achieved error (the run's creep and its regulation's ripple), so a bound
  // between them is the regulation's loss, and one under both is out of reach
  ASSERT_LT(best, w.achieved_error / w.length);
  r = diagnosed(best * (1 + 1e-6));
  ASSERT_EQ(r.causes, std::vector<std::string>{"shape_bound"});
  EXPECT_NE(r.messages[0].find("the regulation lost that optimum"), std::string::npos) << r.messages[0];
  r = diagnosed(best * (1 - 1e-6));
  ASSERT_EQ(r.causes, std::vector<std::string>{"shape_bound"});
  EXPECT_NE(r.messages[0].find("out of the fingers' reach"), std::string::npos) << r.messages[0];
  EXPECT_NE(r.messages[0].find(format_rounded(100 * best, 3) + " % off"), std::string::npos) << r.messages[0];
  expect_verdict_agrees(sim.scene, r, "cap45_sphere rejudged");
  r = diagnosed(0.05);
  EXPECT_TRUE(r.holds);
  for (const FingerResult& f : r.fingers) EXPECT_FALSE(f.best_error);
}

// 60 caps inside the envelope: diameter 30-60 mm, depth 28-36 mm, rim 120-140 deg, spheres and
// ellipsoids (vertical semi-axis 0.6-1 of the radius) in turn, a 1 N push for 1 s from a random
// horizontal direction. Each is inside the gripper's reach (the slides take every opening, every finger
// passes the rim: none is refused, asserted), so each should hold: at least 95 % do (the goal), a
// failure being a push the force-regulated grasp gives way to. Every verdict agrees with its numbers and
// every failure names a physical cause; the optimal pressures hold at least as many caps as the thesis's
// regulation. The hold rate is reported (test property hold_rate; docs/gripper.md quotes it).
TEST(GraspGenerated, SixtySeededCapsWithRandomPushes) {
  const GraspScene base = preset("cap45_sphere");
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<GraspScene> scenes;
  for (int n = 0; n < 60; ++n) {
    GraspScene s = base;
    s.load_directions = 0;
    s.cap.diameter = 0.030 + 0.030 * u(rng);
    s.cap.depth = 0.028 + 0.008 * u(rng);
    s.cap.rim_angle = (120.0 + 20.0 * u(rng)) * kRodPi / 180.0;
    const double ratio = 0.6 + 0.4 * u(rng), angle = 2 * kRodPi * u(rng);
    s.cap.shape = n % 2 ? CapShape::ellipsoid : CapShape::sphere;
    s.cap.height = n % 2 ? ratio * 0.5 * s.cap.diameter : 0.0;
    s.push->force = Vec3(std::cos(angle), std::sin(angle), 0.0);
    s.name = "cap " + std::to_string(n);
    scenes.push_back(s);
  }
  std::vector<Result<GraspResult>> optimal(scenes.size(), Error{"", "", "not run"}), thesis(scenes.size(), Error{"", "", "not run"});
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t k; (k = next++) < scenes.size();) {
      optimal[k] = simulate_grasp(scenes[k]);
      GraspScene t = scenes[k];
      t.control.mode = ControlMode::thesis;
      thesis[k] = simulate_grasp(t);
    }
  };
  std::thread other(work);
  work();
  other.join();
  int holds = 0, thesis_holds = 0, out_of_reach = 0;
  std::map<std::string, int> causes;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    ASSERT_TRUE(optimal[k]) << scenes[k].name << ": " << optimal[k].error().message();  // inside the slides, never refused
    expect_verdict_agrees(scenes[k], *optimal[k], scenes[k].name);
    holds += optimal[k]->holds;
    for (const std::string& c : optimal[k]->causes) ++causes[c];
    if (thesis[k]) thesis_holds += thesis[k]->holds;
    // a failure on the shape alone, where even the best pressures at the flesh's final give miss the bound
    bool beyond = !optimal[k]->holds && std::all_of(optimal[k]->causes.begin(), optimal[k]->causes.end(), [](const std::string& c) { return c == "shape_bound"; });
    for (const FingerResult& f : optimal[k]->fingers)
      if (f.achieved_error > scenes[k].control.shape_bound * f.length) beyond = beyond && f.best_error && *f.best_error > scenes[k].control.shape_bound * f.length;
    out_of_reach += beyond;
  }
  std::ostringstream why;
  for (const auto& [c, n] : causes) why << c << " " << n << "  ";
  std::printf("optimal: %d / 60 hold; thesis: %d / 60; causes: %s; failures on the shape alone with the best pressures "
              "at the flesh's give beyond the bound too: %d\n", holds, thesis_holds, why.str().c_str(), out_of_reach);
  ::testing::Test::RecordProperty("hold_rate", std::to_string(holds / 60.0));
  ::testing::Test::RecordProperty("shape_out_of_reach", std::to_string(out_of_reach));
  EXPECT_EQ(causes["left_grasp"], 0);  // a lost equilibrium is the solver's, never a physical verdict
  EXPECT_GE(holds, thesis_holds);
  EXPECT_GE(holds, 57);  // 95 % of 60
}

// The cap's equilibrium is found at every step on the default envelope's corners (30 and 60 mm, 28 and
// 36 mm deep, rims 120 and 140 deg, spheres, the envelope's 1 N push from 180 deg), where the grasp is
// hardest: every sample's residual under the verdict's 1 mN. A chord Jacobian kept while its steps
// contracted the residual by 0.5 % each stopped at 20 mN on the 60 mm, 36 mm deep, 140 deg cap.
TEST(GraspEquilibrium, FoundAtEveryStepOnTheEnvelopesCorners) {
  const GraspScene base = preset("cap45_sphere");
  std::vector<GraspScene> scenes;
  for (double diameter : {0.030, 0.060})
    for (double depth : {0.028, 0.036})
      for (double rim : {120.0, 140.0}) {
        GraspScene s = base;
        s.load_directions = 0;
        s.cap.shape = CapShape::sphere;
        s.cap.diameter = diameter, s.cap.depth = depth, s.cap.rim_angle = rim * kRodPi / 180.0;
        s.push->force = Vec3(-1.0, 0.0, 0.0);
        scenes.push_back(s);
      }
  std::vector<double> worst(scenes.size(), -1.0);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t k; (k = next++) < scenes.size();) {
      Result<GraspSim> sim = start_grasp(scenes[k]);
      if (!sim) continue;  // refused (above the palm, outside the slides): no equilibrium to find
      worst[k] = 0.0;
      for (int n = 0; n <= sim->steps(); ++n) {
        step_grasp(sim.value());
        worst[k] = std::max(worst[k], sim->result.samples.back().residual);
      }
    }
  };
  std::thread other(work);
  work();
  other.join();
  int solved = 0;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    if (worst[k] < 0) continue;
    ++solved;
    EXPECT_LT(worst[k], 1e-3) << "d " << scenes[k].cap.diameter << " depth " << scenes[k].cap.depth << " rim " << scenes[k].cap.rim_angle;
    std::printf("d %.0f mm depth %.0f mm rim %.0f deg: worst residual %.2e N\n", 1e3 * scenes[k].cap.diameter, 1e3 * scenes[k].cap.depth,
                scenes[k].cap.rim_angle * 180 / kRodPi, worst[k]);
  }
  EXPECT_GE(solved, 4);
}

// ---- the envelope -----------------------------------------------------------------------------------------

// The grid's caps are the sweep's, shape slowest and rim fastest; a row is the grasp's verdict on its cap.
TEST(GraspEnvelope, TheGridAndItsRows) {
  EnvelopeSpec spec;
  spec.diameters = {0.03, 0.06, 3};
  spec.depths = {0.032, 0.032, 1};
  spec.rims = {125, 135, 2};
  spec.shapes = {CapShape::sphere, CapShape::ellipsoid};
  const GraspScene base = preset("cap45_sphere");
  const std::vector<EnvelopeCap> caps = envelope_caps(spec, base.cap);
  ASSERT_EQ(caps.size(), 12u);
  EXPECT_EQ(caps[1].rim, 1);
  EXPECT_NEAR(caps[1].cap.rim_angle, 135 * kRodPi / 180, 1e-15);
  EXPECT_NEAR(caps[2].cap.diameter, 0.045, 1e-15);
  EXPECT_EQ(caps[6].cap.shape, CapShape::ellipsoid);
  EXPECT_NEAR(caps[6].cap.height, 0.6 * 0.015, 1e-15);
  EXPECT_EQ(caps[0].cap.contact_stiffness, base.cap.contact_stiffness);
  // a row is the grasp of that cap with the envelope's push
  GraspScene short_run = base;
  short_run.control.duration = 6.5;
  const EnvelopeRow row = envelope_row(short_run, spec, caps[2]);
  GraspScene same = short_run;
  same.cap = caps[2].cap;
  const double a = spec.push_direction * kRodPi / 180.0;
  same.push->force = Vec3(std::cos(a), std::sin(a), 0.0);
  const GraspResult r = *simulate_grasp(same);
  EXPECT_EQ(row.holds, r.holds);
  EXPECT_EQ(row.causes, r.causes);
  ASSERT_EQ(row.rated_load.size(), r.rated_load.size());
  for (std::size_t k = 0; k < r.rated_load.size(); ++k) EXPECT_EQ(row.rated_load[k].load, r.rated_load[k].load);
  // a cap the slides cannot open to is refused with its physical cause
  EnvelopeCap wide = caps[0];
  wide.cap.shape = CapShape::ellipsoid;  // flat, so its top stays below the palm: only its opening is too wide
  wide.cap.diameter = 0.09;
  wide.cap.height = 0.01;
  const EnvelopeRow refused = envelope_row(short_run, spec, wide);
  EXPECT_TRUE(refused.refused);
  EXPECT_EQ(refused.causes, std::vector<std::string>{"slide_stop"});
}

TEST(GraspEnvelope, SweepsAreParsedAndRefusedByName) {
  const Result<Sweep> w = parse_sweep("0.03:0.06:7", "--diameters", 0.005, 0.2);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->values().size(), 7u);
  EXPECT_NEAR(w->values()[3], 0.045, 1e-15);
  EXPECT_EQ(parse_sweep("0.04", "--diameters", 0.005, 0.2)->values(), std::vector<double>{0.04});
  for (const char* bad : {"", "a:b:c", "0.03:0.06", "0.03:0.06:0", "0.03:0.06:2.5", "0.06:0.03:3", "0.03:0.9:3", "nan", "0.03:0.06:51"}) {
    const Result<Sweep> r = parse_sweep(bad, "--diameters", 0.005, 0.2);
    EXPECT_FALSE(r) << bad;
    if (!r) {
      EXPECT_NE(r.error().message().find("--diameters"), std::string::npos) << r.error().message();
    }
  }
}

// The rated load: each direction's push is what the held grasp takes, bounded by a named limit.
TEST(GraspRatedLoad, EveryDirectionHasALoadAndItsLimit) {
  GraspScene s = preset("cap45_sphere");
  s.load_directions = 8;
  const GraspResult r = *simulate_grasp(s);
  ASSERT_EQ(r.rated_load.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) {
    EXPECT_NEAR(r.rated_load[k].angle, 2 * kRodPi * k / 8, 1e-12);
    EXPECT_GT(r.rated_load[k].load, 0.0);
    EXPECT_LE(r.rated_load[k].load, 20.0);
    const std::string& l = r.rated_load[k].limit;
    EXPECT_TRUE(l.find("lost the cap") != std::string::npos || l.find("through the flesh") != std::string::npos || l == "equilibrium" ||
                l == "the push limit")
        << l;
  }
  // the preset's own 1 N push (away from the thumb, 180 deg) is below the rated load there
  EXPECT_GT(r.rated_load[4].load, 1.0);
}

// The rated load on both sides of its bound: walked up from the held grasp in ten equal steps, 99 % of
// it is taken; from there, 103 % is not (the bisection leaves the first load refused within 1 % above the
// rated one, hi - lo <= 0.01 hi), and the refusal names the same kind of limit. On threads it is the same.
TEST(GraspRatedLoad, HeldBelowItsBoundAndLostAbove) {
  GraspScene s = preset("cap45_sphere");
  s.load_directions = 0;
  GraspSim held = *start_grasp(s);
  for (int n = 0; n <= held.steps(); ++n) step_grasp(held);
  judge_grasp(held);
  ASSERT_TRUE(held.result.holds);
  const std::vector<RatedLoad> rated = rated_load(held, 4);
  const std::vector<RatedLoad> threaded = rated_load(held, 4, 3);  // each direction on its own: the same answers
  ASSERT_EQ(threaded.size(), rated.size());
  for (std::size_t k = 0; k < rated.size(); ++k) {
    EXPECT_EQ(threaded[k].angle, rated[k].angle);
    EXPECT_EQ(threaded[k].load, rated[k].load);
    EXPECT_EQ(threaded[k].limit, rated[k].limit);
  }
  int bounded = 0;
  for (const RatedLoad& r : rated) {
    if (r.limit == "the push limit") continue;
    ++bounded;
    const Eigen::Vector2d dir(std::cos(r.angle), std::sin(r.angle));
    GraspSim sim = held;
    std::string limit;
    for (int k = 1; k <= 10; ++k) ASSERT_TRUE(takes_push(sim, 0.099 * k * r.load * dir, limit)) << r.angle << " at " << k << "/10: " << limit;
    EXPECT_FALSE(takes_push(sim, 1.03 * r.load * dir, limit)) << r.angle << " rated " << r.load << " N";
    EXPECT_EQ(limit.substr(limit.find(' ') + 1), r.limit.substr(r.limit.find(' ') + 1)) << r.angle;
  }
  EXPECT_GT(bounded, 0) << "every direction at the 20 N limit: the bound is never crossed";
}
