// The gripper's approach, contact and force regulation (core/grasp, thesis chapter 5, math-spec 7).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/grasp.hpp"
#include "core/grasp_json.hpp"
#include "core/json_io.hpp"
#include "core/rod_json.hpp"
#include "tests/grasp_presets.hpp"

using namespace ph;
using namespace ph::gripper;
using namespace ph::test;

namespace {

std::vector<RodSegment> finger_segments(const std::string& name) {
  return *segments_from_json((*parse_json_text(slurp(kAssets + "actuators/" + name + ".json"), name))["segments"]);
}

FingerSpec spec_of(const std::vector<RodSegment>& segs) {
  FingerSpec f;
  f.name = "test";
  f.segments = segs;
  f.fsr_at = 0.04;
  return f;
}

std::vector<RodSegment> with_pressures(std::vector<RodSegment> s, double p0, double p1) {
  s[0].chambers[0].pressure = p0;
  s[1].chambers[0].pressure = p1;
  return s;
}

// The chain's tip against the planar rod's (both in the rod frame: (x, y) = (-w, base_u - u)).
double tip_error(const ContactState& c, const RodSolution& rod, double base_u) {
  const Eigen::Vector2d tip(-c.nodes.back().y(), base_u - c.nodes.back().x());
  return (tip - rod.points.back().head<2>()).norm();
}

}  // namespace

// ---- the chain is the planar Euler-Bernoulli rod ---------------------------------------------------

// Without the cap the chain is core/rod's planar rod: the same tip under pressures alone and under a
// tip force, converging at second order in the element (the element angles are the tangent's at their
// midpoints); its bend sensors read the rod's mean curvature per phalange.
TEST(GraspContact, TheFreeChainIsThePlanarRod) {
  const std::vector<RodSegment> segs = with_pressures(finger_segments("dragonskin_thumb"), 40000, 70000);
  const FingerSpec f = spec_of(segs);
  for (const Vec3& F : {Vec3(0, 0, 0), Vec3(0.05, -0.3, 0)}) {
    RodLoads loads;
    loads.tip_force = F;
    RodOptions opt;
    opt.steps_per_segment = 2000;
    const Result<RodSolution> rod = solve_planar_rod(segs, loads, opt);
    ASSERT_TRUE(rod) << rod.error().message();
    double err[2];
    for (int r = 0; r < 2; ++r) {
      ContactInput in;
      in.segments = segs;
      in.base_u = 0.03;
      in.tip_force = F;
      in.element = r ? 0.001 : 0.002;
      const ContactState c = solve_contact(in, f);
      ASSERT_TRUE(c.converged);
      err[r] = tip_error(c, *rod, 0.03);
      for (std::size_t k = 0; k < segs.size(); ++k)  // the bend sensor against the rod's (1/l) int kappa ds
        EXPECT_NEAR(c.bend[k], rod->segment_curvature[k].z(), F.norm() > 0 ? 0.02 * std::abs(rod->segment_curvature[k].z()) : 1e-9) << k;
    }
    EXPECT_LT(err[0], 2e-4) << "tip force " << F.transpose();
    EXPECT_GT(err[0] / err[1], 3.0) << "second order: " << err[0] << " then " << err[1];
    EXPECT_LT(err[0] / err[1], 5.0);
  }
}

// In contact every node's force is the Winkler law k w delta of its penetration into the cap's offset
// surface (its share w of the length is the element's, away from the ends), the pad sums the nodes it
// covers, and the cap receives the opposite of the finger's load.
TEST(GraspContact, ContactForcesAreTheFleshsLawOfThePenetration) {
  const CapProfile cap = spherical_cap(0.0225, -0.032, 130 * kRodPi / 180);
  std::vector<RodSegment> segs = finger_segments("dragonskin_thumb");
  const Result<FingerGoal> goal = finger_goal(cap, segs, 0.010);
  ASSERT_TRUE(goal);
  ContactInput in;
  in.segments = with_pressures(segs, 40000, 60000);
  in.base_u = goal->base_u;
  in.cap = &cap;
  in.contact_stiffness = 2e5;
  const FingerSpec f = spec_of(segs);
  const ContactState c = solve_contact(in, f);
  ASSERT_TRUE(c.converged);
  int touching = 0;
  double pad = 0.0;
  for (std::size_t i = 1; i + 1 < c.nodes.size(); ++i) {
    const double d = cap_distance(cap, Eigen::Vector2d(std::abs(c.nodes[i].x()), c.nodes[i].y()));
    const double delta = 0.005 - d;
    if (delta <= 0) {
      EXPECT_EQ(c.force[i], 0.0) << i;
      continue;
    }
    ++touching;
    const double h = c.s[i + 1] - c.s[i], h_prev = c.s[i] - c.s[i - 1];
    EXPECT_NEAR(c.force[i], 2e5 * 0.5 * (h + h_prev) * delta, 1e-9 * c.force[i] + 1e-15) << i;
    EXPECT_LT(delta, 1e-3) << "a penalty contact this stiff lets a node in by well under a millimetre";
    if (std::abs(c.s[i] - f.fsr_at) <= 0.5 * f.fsr_diameter) pad += c.force[i];
  }
  EXPECT_GT(touching, 2);
  EXPECT_NEAR(c.fsr, pad, 1e-12);
  EXPECT_LT(c.on_cap.x(), 0.0) << "the finger pushes the cap toward the axis";
}

// More pressure in the proximal phalange presses the finger harder on the cap: the FSR's reading rises
// with it over the whole range (warm-started, as the regulation solves), on every cap size. This is the
// plant the force regulation acts on.
TEST(GraspContact, TheProximalPressureRaisesTheFsrOverItsRange) {
  for (double D : {0.030, 0.045, 0.060}) {
    const CapProfile cap = spherical_cap(0.5 * D, -0.032, 130 * kRodPi / 180);
    for (const char* name : {"dragonskin_thumb", "dragonskin_index", "dragonskin_middle"}) {
      const std::vector<RodSegment> segs = finger_segments(name);
      const Result<FingerGoal> goal = finger_goal(cap, segs, 0.010);
      ASSERT_TRUE(goal);
      const FingerSpec f = spec_of(segs);
      double last = 0.0;
      std::vector<double> warm;
      for (double p0 = 10000; p0 <= segs[0].pressure_max; p0 += 10000) {
        ContactInput in;
        in.segments = with_pressures(segs, p0, goal->pressures.segments[1].pressures[0]);
        in.base_u = goal->base_u;
        in.cap = &cap;
        const ContactState c = solve_contact(in, f, warm);
        warm = c.theta;
        ASSERT_TRUE(c.converged) << name << " " << D << " at " << p0;
        EXPECT_GT(c.fsr, last) << name << " " << D << " at " << p0;
        EXPECT_LT(c.max_penetration, 0.005) << "on the cap, not through it";
        last = c.fsr;
      }
    }
  }
}

// From its free shape a high pressure would put the finger through the cap (a second minimum of the
// energy); a cold start begins from the straight finger instead and finds the one on the cap, as a warm
// one does.
TEST(GraspContact, AColdStartFindsTheFingerOnTheCapNotThroughIt) {
  const CapProfile cap = spherical_cap(0.0225, -0.032, 130 * kRodPi / 180);
  const std::vector<RodSegment> segs = finger_segments("dragonskin_thumb");
  const FingerGoal goal = *finger_goal(cap, segs, 0.010);
  const FingerSpec f = spec_of(segs);
  ContactInput in;
  in.segments = with_pressures(segs, 140000, goal.pressures.segments[1].pressures[0]);
  in.base_u = goal.base_u;
  in.cap = &cap;
  std::vector<double> warm;
  for (double p0 = 20000; p0 < 140000; p0 += 20000) {
    ContactInput ramp = in;
    ramp.segments[0].chambers[0].pressure = p0;
    warm = solve_contact(ramp, f, warm).theta;
  }
  const ContactState cold = solve_contact(in, f), ramped = solve_contact(in, f, warm);
  ASSERT_TRUE(cold.converged && ramped.converged);
  EXPECT_NEAR(cold.fsr, ramped.fsr, 1e-6);
  EXPECT_LT(cold.max_penetration, 0.002);
}

// ---- the septic and the APF -------------------------------------------------------------------------

// The septic's exact length and curvature against the Bezier curve of its control points, numerically.
TEST(GraspApproach, TheSepticsLengthAndCurvatureAreItsBezierCurves) {
  const Preimage w = {std::complex<double>(0.2, -0.2), {0.1, -0.3}, {-0.05, -0.25}, {-0.2, -0.1}};
  const std::vector<Vec3> P = septic_control_points(Vec3(0.03, 0, 0), w);
  ASSERT_EQ(P.size(), 8u);
  const auto d1 = [&](double t) {  // the Bezier curve's derivative, from its control points
    Vec3 v = Vec3::Zero();
    for (int k = 0; k < 7; ++k) v += 7 * (P[k + 1] - P[k]) * std::tgamma(7) / (std::tgamma(k + 1) * std::tgamma(7 - k)) * std::pow(t, k) * std::pow(1 - t, 6 - k);
    return v;
  };
  const auto d2 = [&](double t) {
    Vec3 v = Vec3::Zero();
    for (int k = 0; k < 6; ++k)
      v += 42 * (P[k + 2] - 2 * P[k + 1] + P[k]) * std::tgamma(6) / (std::tgamma(k + 1) * std::tgamma(6 - k)) * std::pow(t, k) * std::pow(1 - t, 5 - k);
    return v;
  };
  double L = 0;
  const int n = 20000;  // Simpson
  for (int i = 0; i <= n; ++i) L += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * d1(static_cast<double>(i) / n).norm();
  L /= 3.0 * n;
  EXPECT_NEAR(septic_length(w), L, 1e-12);
  for (double t : {0.0, 0.3, 0.7, 1.0}) {
    const Vec3 a = d1(t), b = d2(t);
    EXPECT_NEAR(septic_curvature(w, t), (a.x() * b.y() - a.y() * b.x()) / std::pow(a.norm(), 3), 1e-9) << t;
  }
}

// Phi of [5.18]: zero at the point's own target, positive elsewhere, unbounded at another's; its
// gradient is the derivative of the potential.
TEST(GraspApproach, TheApfPotentialAndItsGradient) {
  const std::vector<Vec3> targets = {{0, 0, 0}, {0.01, -0.01, 0}, {0.02, -0.015, 0}, {0.03, -0.03, 0}};
  EXPECT_EQ(apf_potential(targets, 2, targets[2]), 0.0);
  EXPECT_GT(apf_potential(targets, 2, targets[2] + Vec3(1e-4, 0, 0)), 0.0);
  EXPECT_GT(apf_potential(targets, 2, targets[1] + Vec3(1e-9, 0, 0)), 1e6);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.02, 0.04);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 p(u(rng), u(rng), 0);
    const std::size_t k = trial % targets.size();
    const Vec3 g = apf_gradient(targets, k, p);
    for (int c = 0; c < 2; ++c) {
      Vec3 e = Vec3::Zero();
      e(c) = 1e-7;
      const double fd = (apf_potential(targets, k, p + e) - apf_potential(targets, k, p - e)) / 2e-7;
      EXPECT_NEAR(g(c), fd, 1e-5 * std::max(1.0, std::abs(fd))) << trial << " " << c;
    }
  }
}

// The approach of every finger on every preset cap: from the straight finger to its goal, a PH septic
// of exactly the finger's length from the base pose in every frame, never above kappa_max [5.17],
// never into the cap.
TEST(GraspApproach, EveryFingerReachesItsGoalWithoutPenetratingTheCap) {
  for (const char* name : kPresets) {
    const GraspScene s = preset(name);
    const Result<CapProfile> cap = cap_profile(s.cap);
    ASSERT_TRUE(cap);
    for (const FingerSpec& f : s.gripper.fingers) {
      const Result<FingerGoal> goal = finger_goal(*cap, f.segments, f.thickness);
      ASSERT_TRUE(goal) << name << " " << f.name;
      const Approach a = approach_finger(*goal, *cap, f.thickness, s.approach);
      ASSERT_TRUE(a.converged) << name << " " << f.name;
      EXPECT_GT(a.frames.size(), 20u);
      EXPECT_GT(a.frames.front().max_error, 0.01) << "it starts far from the goal";
      for (const ApproachFrame& fr : a.frames) {
        EXPECT_NEAR(septic_length(fr.preimage), goal->length, 1e-12 * goal->length);
        EXPECT_EQ(fr.control_points.front(), goal->control_points.front());
        const Vec3 t = (fr.control_points[1] - fr.control_points[0]).normalized();
        EXPECT_NEAR(t.y(), -1.0, 1e-9) << "the base tangent is the palm's -z";
        EXPECT_LE(fr.max_curvature, a.kappa_max * (1 + 1e-9));
        EXPECT_GE(fr.clearance, 0.0) << name << " " << f.name << " at t = " << fr.t;
        if ((&fr - &a.frames.front()) % 4 == 0) {  // and by arc-length samples, independently (every 4th frame: the cost)
          EXPECT_GE(curve_clearance(*cap, fr.control_points, goal->length, f.thickness), 0.0) << name << " " << f.name << " at t = " << fr.t;
        }
      }
      for (std::size_t k = 0; k < 8; ++k) EXPECT_LT((a.frames.back().control_points[k] - goal->control_points[k]).norm(), s.approach.tolerance);
      // the potential falls overall (the sliding mode may trade it against a constraint for a while)
      EXPECT_LT(a.frames.back().potential, 0.05 * a.frames.front().potential);
    }
  }
}

// The unconstrained flow of [5.18] bends the finger past the hat's curvature on the way: the bound
// [5.17] is what keeps it under kappa_max.
TEST(GraspApproach, TheCurvatureBoundActs) {
  const GraspScene s = preset("cap45_sphere");
  const CapProfile cap = *cap_profile(s.cap);
  const FingerSpec& f = s.gripper.fingers[0];
  const FingerGoal goal = *finger_goal(cap, f.segments, f.thickness);
  ApproachSpec loose = s.approach;
  loose.kappa_headroom = 100.0;  // kappa_max far above anything
  const Approach free = approach_finger(goal, cap, f.thickness, loose), bounded = approach_finger(goal, cap, f.thickness, s.approach);
  double peak = 0;
  for (const ApproachFrame& fr : free.frames) peak = std::max(peak, fr.max_curvature);
  EXPECT_GT(peak, 1.05 * bounded.kappa_max);
  EXPECT_GT(bounded.constrained_steps, 0);
  EXPECT_TRUE(bounded.converged);
}

// ---- the grasp ----------------------------------------------------------------------------------------

// Every preset: each finger's goal conforms within 3 % of its length, its pressures stay in range, the
// approach never cuts into the cap, the regulation holds each FSR within +-10 % of its set point (each
// finger's, at each step) from 2 s after the push to the end, and the final shape is within the 5 % bound
// of the goal.
TEST(Grasp, EveryPresetHoldsItsForceSetPointAfterThePush) {
  for (const char* name : kPresets) {
    const GraspScene s = preset(name);
    ASSERT_TRUE(s.push) << name;
    const Result<GraspResult> r = simulate_grasp(s);
    ASSERT_TRUE(r) << name << ": " << r.error().message();
    EXPECT_TRUE(r->holds) << name << ": " << (r->messages.empty() ? "" : r->messages[0]);
    EXPECT_TRUE(r->approach_clear) << name;
    EXPECT_DOUBLE_EQ(r->settle_from, s.push->start + s.push->duration + 2.0);
    ASSERT_EQ(r->fingers.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      const FingerResult& f = r->fingers[i];
      EXPECT_LT(f.goal.conformity_max + f.goal.margin, 0.03 * f.length) << name << " " << f.name;
      EXPECT_TRUE(f.in_range) << name << " " << f.name;
      EXPECT_LE(f.achieved_error, s.control.shape_bound * f.length) << name << " " << f.name;
      EXPECT_LE(f.achieved_error, shape_error(f.goal, f.contact.nodes)) << "achieved_error is the final equilibrium's";
      EXPECT_GE(f.achieved_error, shape_error(f.goal, f.contact.nodes));
      for (std::size_t k = 0; k < f.pressures.size(); ++k) {
        EXPECT_GE(f.pressures[k], s.gripper.fingers[i].segments[k].pressure_min);
        EXPECT_LE(f.pressures[k], s.gripper.fingers[i].segments[k].pressure_max);
      }
      for (const GraspSample& smp : r->samples) {
        if (smp.t < r->settle_from) continue;
        EXPECT_NEAR(smp.fingers[i].fsr, smp.fingers[i].setpoint, 0.1 * smp.fingers[i].setpoint) << name << " " << f.name << " t=" << smp.t;
      }
      EXPECT_NEAR(f.contact_force, f.setpoint, 0.1 * f.setpoint);
      EXPECT_EQ(f.setpoint, r->samples.back().fingers[i].setpoint);
    }
  }
}

// The push is a real disturbance: it moves the cap by millimetres, the thumb's FSR leaves the band and
// its proximal pressure rises to win it back (a 2 N push then takes it past the FSR's peak, where the
// supervisor holds it at its centre); without the regulation the force does not come to the set
// point at all, and the flesh's creep makes it decay (slip) while the pressure is held.
TEST(Grasp, ThePushDisturbsAndTheRegulationIsWhatHolds) {
  GraspScene s = preset("cap45_sphere");
  s.push->force = Vec3(-2.0, 0, 0);  // away from the thumb (azimuth 0)
  const GraspResult r = *simulate_grasp(s);
  const auto at = [&](double t) { return r.samples[static_cast<std::size_t>(std::lround(t / s.control.dt))]; };
  const GraspSample before = at(s.push->start - 0.02), during = at(s.push->start + s.push->duration - 0.02);
  EXPECT_GT((during.cap_shift - before.cap_shift).norm(), 2e-3);
  double low = INFINITY, harder = 0.0;  // the thumb's reading against its set point at its lowest, its proximal pressure at its highest
  for (const GraspSample& smp : r.samples)
    if (smp.t >= s.push->start && smp.t < s.push->start + s.push->duration)
      low = std::min(low, smp.fingers[0].fsr / smp.fingers[0].setpoint), harder = std::max(harder, smp.fingers[0].pressures[0]);
  EXPECT_LT(low, 1.0 - s.control.force_band) << "the push takes the thumb out of the band";
  // and the regulation presses harder (until the thumb passes the FSR's peak, where the supervisor holds its centre)
  EXPECT_GT(harder, before.fingers[0].pressures[0] + s.control.regulator_step - 1);
  EXPECT_TRUE(r.holds) << (r.messages.empty() ? "" : r.messages[0]);

  GraspScene open = preset("cap45_sphere");
  open.control.mode = ControlMode::thesis;
  open.control.kp = open.control.ki = 0.0;  // the goal's pressures, held
  open.push.reset();
  const GraspResult o = *simulate_grasp(open);
  EXPECT_FALSE(o.holds);
  const GraspSample& first = o.samples[static_cast<std::size_t>(std::lround(0.5 / open.control.dt))];
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GT(std::abs(o.samples.back().fingers[i].fsr - open.control.force_setpoint), 0.1 * open.control.force_setpoint) << i;
    EXPECT_LT(o.samples.back().fingers[i].fsr, first.fingers[i].fsr) << "the creep relaxes the held grasp: " << i;
  }
}

TEST(Grasp, TheSameSceneGivesTheSameGrasp) {
  const GraspScene s = preset("cap50_contour");
  const GraspResult a = *simulate_grasp(s), b = *simulate_grasp(s);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t n = 0; n < a.samples.size(); ++n)
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(a.samples[n].fingers[i].fsr, b.samples[n].fingers[i].fsr);
      EXPECT_EQ(a.samples[n].fingers[i].pressures, b.samples[n].fingers[i].pressures);
    }
}

// ---- the scene format ----------------------------------------------------------------------------

TEST(GraspScene, RefusalsNameTheField) {
  const Json good = *parse_json_text(slurp(kAssets + "grasps/cap45_sphere.json"), "cap45");
  const auto loader = [&](const std::string& p) { return load_relative(kAssets + "grasps/", p); };
  ASSERT_TRUE(grasp_scene_from_json(good, loader));
  const auto refused = [&](const std::function<void(Json&)>& edit) {
    Json j = good;
    edit(j);
    Result<GraspScene> r = grasp_scene_from_json(j, loader);
    return r ? std::string("accepted") : r.error().message();
  };
  EXPECT_EQ(refused([](Json& j) { j["cap"]["diameter"] = -0.01; }), "cap.diameter: must be from 0.001 to 0.5 m, got -0.01");
  EXPECT_EQ(refused([](Json& j) { j["cap"]["shape"] = "cube"; }), "cap.shape: must be \"sphere\", \"ellipsoid\" or \"contour\", got \"cube\"");
  EXPECT_EQ(refused([](Json& j) { j["kind"] = "scene"; }), "kind: must be \"grasp\" (an arm's scene opens as a scene, not here), got \"scene\"");
  EXPECT_EQ(refused([](Json& j) { j["control"]["regulator_step"] = 5e-324; }), "control.regulator_step: must be 0 (no steps) or at least 1 Pa, got 5e-324");
  EXPECT_EQ(refused([](Json& j) { j["cap"] = {{"shape", "contour"}, {"depth", 0.03}, {"contour", {{0, 0.01}, {0.01, 0}, {0.01, 0}}}}; }), "cap.contour[2]: repeats the point before it");
  EXPECT_EQ(refused([](Json& j) { j["control"]["dt"] = 1e-4; j["control"]["duration"] = 2; }), "control.duration: is more than 5000 steps of control.dt, got 2");
  EXPECT_EQ(refused([](Json& j) { j["control"]["force_setpoint"] = 0; }), "control.force_setpoint: must be from 0.001 to 20 N, got 0");
  EXPECT_EQ(refused([](Json& j) { j["push"]["force"] = {0, 0, 1}; }), "push.force: must be horizontal (z = 0): the stem carries vertical loads, got [0, 0, 1]");
  EXPECT_EQ(refused([](Json& j) { j["push"]["start"] = 5.5; }), "push: must end at least 2 s before control.duration (8 s): the hold is judged from 2 s after it");
  EXPECT_NE(refused([](Json& j) { j["gripper"] = "nowhere.json"; }).find("gripper: "), std::string::npos);
  EXPECT_EQ(refused([](Json& j) { j["extra"] = 1; }).rfind("extra", 0), 0u);
  // a cap the fingers cannot span: its opening beyond the slides
  Json wide = good;
  wide["cap"]["diameter"] = 0.09;
  wide["cap"]["depth"] = 0.05;  // its top still below the palm
  const Result<GraspResult> r = simulate_grasp(*grasp_scene_from_json(wide, loader));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("outside the finger's slide"), std::string::npos) << r.error().message();
  // a cap through the palm
  Json high = good;
  high["cap"]["depth"] = 0.001;
  const Result<GraspResult> h = simulate_grasp(*grasp_scene_from_json(high, loader));
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().field, "cap.depth");
  // without a loader, paths cannot be followed
  EXPECT_NE(grasp_scene_from_json(good).error().message().find("cannot be read here"), std::string::npos);
}

// The studio runs the regulation a step at a time and rewinds it for a live push: stepping gives the
// same samples as simulate_grasp, and a rewind followed by the same steps gives the same samples again.
TEST(Grasp, SteppingAndRewindingReproduceTheRun) {
  const GraspScene s = preset("cap30_sphere");
  const GraspResult whole = *simulate_grasp(s);
  GraspSim sim = *start_grasp(s);
  for (int n = 0; n <= sim.steps(); ++n) step_grasp(sim);
  judge_grasp(sim);
  ASSERT_EQ(sim.result.samples.size(), whole.samples.size());
  EXPECT_EQ(sim.result.holds, whole.holds);
  const std::vector<GraspSample> first(sim.result.samples.begin(), sim.result.samples.end());
  rewind_grasp(sim, 120);
  ASSERT_EQ(sim.result.samples.size(), 121u);
  while (static_cast<int>(sim.result.samples.size()) <= sim.steps()) step_grasp(sim);
  for (std::size_t n = 0; n < first.size(); ++n)
    for (std::size_t i = 0; i < 3; ++i) {
      ASSERT_EQ(sim.result.samples[n].fingers[i].fsr, whole.samples[n].fingers[i].fsr) << n;
      ASSERT_EQ(sim.result.samples[n].fingers[i].pressures, first[n].fingers[i].pressures) << n;
    }
  // a push added after the rewind changes what follows it, and only that
  rewind_grasp(sim, 300);
  sim.pushes.push_back({6.02, 0.5, Vec3(0, 1.5, 0)});
  while (static_cast<int>(sim.result.samples.size()) <= sim.steps()) step_grasp(sim);
  EXPECT_EQ(sim.result.samples[301].push, Vec3(0, 1.5, 0));
  EXPECT_EQ(sim.result.samples[300].fingers[1].fsr, first[300].fingers[1].fsr);
  EXPECT_GT((sim.result.samples[320].cap_shift - first[320].cap_shift).norm(), 1e-3);
  judge_grasp(sim);
  EXPECT_DOUBLE_EQ(sim.result.settle_from, 6.02 + 0.5 + 2.0);
}

// What the grasp cannot do is said, not hidden: a 10 N push takes the cap out of the grasp (its
// equilibrium is lost: holds is false, and why); a coarse step against a fast creep stays finite and
// bounded (the creep is integrated exactly over a step).
TEST(Grasp, AnExtremePushIsReportedAndACoarseStepStaysBounded) {
  GraspScene s = preset("cap45_sphere");
  s.push->force = Vec3(-10.0, 0, 0);
  const GraspResult r = *simulate_grasp(s);
  EXPECT_FALSE(r.holds);
  ASSERT_FALSE(r.messages.empty());
  EXPECT_NE(r.messages[0].find("it left the grasp"), std::string::npos) << r.messages[0];

  GraspScene c = preset("cap45_sphere");
  c.control.dt = 0.1;
  c.cap.creep_time = 0.01;
  const GraspResult q = *simulate_grasp(c);
  for (const GraspSample& smp : q.samples)
    for (const FingerSample& f : smp.fingers) {
      EXPECT_TRUE(std::isfinite(f.fsr));
      EXPECT_LT(f.fsr, 5.0);
      EXPECT_GE(f.fsr, 0.0);
    }
  for (const FingerResult& f : q.fingers) EXPECT_LT(f.max_penetration, 0.005);
}

// A contour finer than 256 points (an image's) is resampled to 256 by arc length, its widest point kept
// exactly: the same cap, at a bounded cost per distance.
TEST(GraspScene, AFineContourIsResampledKeepingItsShape) {
  CapSpec fine;
  fine.shape = CapShape::contour;
  fine.depth = 0.032;
  for (const Eigen::Vector2d& p : spherical_cap(0.0225, 0.0, 130 * kRodPi / 180, 4000).meridian) fine.contour.push_back(p);
  const CapProfile c = *cap_profile(fine);
  ASSERT_EQ(c.meridian.size(), 256u);
  CapProfile input;
  input.meridian = fine.contour;
  const Eigen::Vector2d w = input.meridian[widest(input)] + Eigen::Vector2d(0, -0.032);  // the input's own widest sample
  EXPECT_EQ(c.meridian[widest(c)], w);
  for (const Eigen::Vector2d& p : c.meridian) EXPECT_NEAR((p - Eigen::Vector2d(0, -0.032)).norm(), 0.0225, 1e-5);  // on the sphere, to chord sag
  const std::vector<RodSegment> segs = finger_segments("dragonskin_index");
  const FingerGoal a = *finger_goal(c, segs, 0.010), b = *finger_goal(spherical_cap(0.0225, -0.032, 130 * kRodPi / 180, 256), segs, 0.010);
  EXPECT_NEAR(a.base_u, b.base_u, 1e-5);
  EXPECT_NEAR(a.conformity_max + a.margin, b.conformity_max + b.margin, 1e-4);
}
