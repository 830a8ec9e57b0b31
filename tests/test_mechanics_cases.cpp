// The thesis's shape-reconstruction cases (section 4.5) on the actuator presets of assets/actuators:
// the 90 mm ball and the mango with one and two phalanges (4.5.1), the CBHA free and with a 200 g tip
// mass (4.5.3, Table 4.4). The pipeline of Fig. 4.8: contour -> PH curve of the finger's length
// (IKM from the base pose to the contour point at that arc length) -> inverse EB pressures -> forward
// rod -> errors. The numbers are printed ("[case]" lines) and recorded in docs/mechanics.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/eb_inverse.hpp"
#include "core/ikm.hpp"
#include "core/rod_json.hpp"
#include "core/shape_error.hpp"

namespace ph {
namespace {

std::vector<RodSegment> preset(const std::string& name, double* line_density = nullptr) {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/actuators/" + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  const Json j = parse_json_text(ss.str(), name).value();
  if (line_density) *line_density = j.at("line_density").get<double>();
  return segments_from_json(j.at("segments")).value();
}

double total_length(const std::vector<RodSegment>& s) {
  double L = 0;
  for (const RodSegment& g : s) L += g.length;
  return L;
}

// The lowest-energy interpolant that lies in the xy-plane (a planar finger cannot follow a spatial
// branch; the IKM's lowest branch for planar data may be spatial).
std::vector<Vec3> planar_ikm(const Vec3& tip, const Vec3& dir, double L) {
  IkmProblem p;
  p.base = {Vec3::Zero(), Vec3::UnitX()};
  p.tip = {tip, dir};
  p.length = L;
  const IkmSolution s = solve_ikm(p).value();
  for (const IkmBranch& b : s.branches) {
    const std::optional<PhCurve> c = hermite_interpolant(p, b.psi0, 0.0, b.psi2, b.root);
    if (!c) continue;
    std::vector<Vec3> P = control_points(*c);
    double z = 0;
    for (const Vec3& q : P) z = std::max(z, std::abs(q.z()));
    if (z <= 1e-12 * L) {
      for (Vec3& q : P) q.z() = 0.0;
      return P;
    }
  }
  ADD_FAILURE() << "no planar branch";
  return s.control_points;
}

// The contour x(phi) = (A sin phi, B (1 - cos phi)): an ellipse of half-axes A (x) and B (y) touching
// the finger's base at the origin with tangent +x (A = B: the ball). Returns the point and tangent at
// arc length L from the base (fine Simpson + bisection).
struct ContourPoint {
  Vec3 point, tangent;
};
ContourPoint along_ellipse(double A, double B, double L) {
  const auto speed = [&](double phi) { return std::hypot(A * std::cos(phi), B * std::sin(phi)); };
  const auto arc = [&](double phi) {
    const int n = 2000;
    double s = 0;
    for (int k = 0; k <= n; ++k) s += (k == 0 || k == n ? 1 : k % 2 ? 4 : 2) * speed(phi * k / n);
    return s * phi / (3.0 * n);
  };
  double lo = 0, hi = 6.28;
  for (int it = 0; it < 60; ++it) (arc(0.5 * (lo + hi)) < L ? lo : hi) = 0.5 * (lo + hi);
  const double phi = 0.5 * (lo + hi);
  return {Vec3(A * std::sin(phi), B * (1 - std::cos(phi)), 0), Vec3(A * std::cos(phi), B * std::sin(phi), 0).normalized()};
}

// Distance from a point to the ellipse (A, B) centred at (0, B): by a fine scan and golden refinement.
double distance_to_ellipse(const Vec3& p, double A, double B) {
  double best = INFINITY;
  for (int k = 0; k < 4000; ++k) {
    const double phi = 6.283185307179586 * k / 4000;
    best = std::min(best, (p - Vec3(A * std::sin(phi), B * (1 - std::cos(phi)), 0)).norm());
  }
  return best;
}

struct CaseResult {
  ShapeError model;       // forward rod against the desired PH curve
  double conformity = 0;  // desired PH curve against the contour (max)
  double rod_to_contour = 0;
  bool achievable = false;
};

CaseResult reconstruct(const std::string& actuator, double A, double B) {
  const std::vector<RodSegment> seg = preset(actuator);
  const double L = total_length(seg);
  const ContourPoint c = along_ellipse(A, B, L);
  const std::vector<Vec3> P = planar_ikm(c.point, c.tangent, L);
  const InverseSolution inv = inverse_pressures(P, seg, {}).value();
  const RodSolution rod = solve_rod(with_pressures(seg, inv), {}).value();
  CaseResult r;
  r.achievable = inv.achievable;
  const std::vector<Vec3> desired = bezier_points_at_arc_lengths(P, rod.s);
  r.model = shape_error(desired, rod.points);
  for (std::size_t i = 0; i < desired.size(); ++i) {
    r.conformity = std::max(r.conformity, distance_to_ellipse(desired[i], A, B));
    r.rod_to_contour = std::max(r.rod_to_contour, distance_to_ellipse(rod.points[i], A, B));
  }
  std::printf("[case] %-16s contour %2.0fx%2.0f mm  L %5.1f mm  desired-vs-contour max %.2f mm  rod-vs-desired mean %.2f mm (%.2f %%) max %.2f tip %.2f mm  rod-vs-contour max %.2f mm  %s\n",
              actuator.c_str(), 2e3 * A, 2e3 * B, 1e3 * L, 1e3 * r.conformity, 1e3 * r.model.mean, 100 * r.model.mean / L, 1e3 * r.model.max,
              1e3 * r.model.tip, 1e3 * r.rod_to_contour, r.achievable ? "reachable" : "UNREACHABLE");
  return r;
}

// 4.5.1, the ball (90 mm diameter, constant curvature): a single chamber bends at constant curvature,
// so one phalange reproduces the arc-like PH curve closely; two phalanges too.
TEST(ThesisCases, BallWithOneAndTwoPhalanges) {
  for (const char* a : {"agilus_finger_1", "agilus_finger_2"}) {
    const CaseResult r = reconstruct(a, 0.045, 0.045);
    const double L = total_length(preset(a));
    EXPECT_TRUE(r.achievable) << a;
    EXPECT_LT(r.model.mean, 0.01 * L) << a;
    EXPECT_LT(r.rod_to_contour, 0.02 * L) << a;
  }
}

// 4.5.1, the mango (variable curvature: here an ellipse 70 x 100 mm, curvature 40.8 1/m at the base
// falling to 14 1/m at the side): one constant curvature cannot follow it, two phalanges do better
// (the thesis's Fig. 4.10 finding), relative to the finger's length.
TEST(ThesisCases, MangoNeedsTwoPhalanges) {
  const CaseResult one = reconstruct("agilus_finger_1", 0.035, 0.05), two = reconstruct("agilus_finger_2", 0.035, 0.05);
  EXPECT_TRUE(one.achievable);
  EXPECT_TRUE(two.achievable);
  EXPECT_LT(two.model.mean / 0.120, one.model.mean / 0.087);
  // the thesis reports 4.2 % of L at most with two phalanges (Fig. 4.12b); the mean here is 4.8 %
  EXPECT_LT(two.model.mean, 0.06 * 0.120);
}

// 4.5.3 and Table 4.4: the CBHA standing on a table (gravity along -x of its base frame), its own
// weight (1020 g over 330 mm) and a 200 g tip mass. Desired shape: the IKM curve of length 330 mm to
// the tip pose below. Compensating the load (Newton on the rod's load moment) against ignoring it, in
// the thesis's metrics: shape mean error (SME) and tip error (MTE) against the desired shape.
TEST(ThesisCases, CbhaLoadCompensationBeatsIgnoringTheLoad) {
  double rho = 0;
  const std::vector<RodSegment> seg = preset("cbha", &rho);
  IkmProblem p;
  p.base = {Vec3::Zero(), Vec3::UnitX()};
  p.tip = {Vec3(0.30, 0.09, 0.07), Vec3(0.6, 0.6, 0.5)};
  p.length = 0.33;
  const std::vector<Vec3> P = solve_ikm(p).value().control_points;
  const InverseSolution free_inv = inverse_pressures(P, seg, {}).value();
  const ShapeError unloaded = [&] {
    const RodSolution rod = solve_rod(with_pressures(seg, free_inv), {}).value();
    return shape_error(bezier_points_at_arc_lengths(P, rod.s), rod.points);
  }();
  std::printf("[case] cbha no load         SME %.2f mm (%.2f %%)  MTE %.2f mm (%.2f %%)  (piecewise-constant curvature alone)\n", 1e3 * unloaded.mean,
              100 * unloaded.mean / 0.33, 1e3 * unloaded.tip, 100 * unloaded.tip / 0.33);
  for (double tip_mass : {0.0, 0.2}) {
    RodLoads loads;
    loads.line_density = rho;
    loads.gravity = Vec3(-9.81, 0, 0);
    loads.tip_force = tip_mass * loads.gravity;
    ShapeError e[2];
    for (int comp = 0; comp < 2; ++comp) {
      InverseOptions o;
      o.compensate_load = comp == 1;
      const InverseSolution inv = inverse_pressures(P, seg, loads, o).value();
      EXPECT_TRUE(inv.achievable) << (inv.messages.empty() ? "" : inv.messages[0]);
      if (comp) {
        EXPECT_TRUE(inv.load_converged);
      }
      const RodSolution rod = solve_rod(with_pressures(seg, inv), loads).value();
      e[comp] = shape_error(bezier_points_at_arc_lengths(P, rod.s), rod.points);
      std::printf("[case] cbha %s %-13s SME %.2f mm (%.2f %%)  MTE %.2f mm (%.2f %%)\n", tip_mass > 0 ? "200 g" : "free ", comp ? "compensated" : "load ignored",
                  1e3 * e[comp].mean, 100 * e[comp].mean / 0.33, 1e3 * e[comp].tip, 100 * e[comp].tip / 0.33);
    }
    EXPECT_LT(e[1].mean, 0.5 * e[0].mean) << tip_mass;
    EXPECT_LT(e[1].tip, 0.5 * e[0].tip) << tip_mass;
    // compensated, the load costs little beyond the piecewise-constant approximation itself
    EXPECT_LT(e[1].mean, 3.0 * unloaded.mean) << tip_mass;
  }
}

// The PH reduced model of a forward rod: the IKM quintic with the rod's tip pose and length, and its
// error against the rod (math-spec 6, issue 5): the ends and the length are exact, the error small.
TEST(ThesisCases, PhModelOfTheRodKeepsItsEndsAndLength) {
  for (const char* a : {"agilus_finger_1", "agilus_finger_2", "cbha", "dragonskin_index"}) {
    const std::vector<RodSegment> seg = preset(a);  // the presets' example pressures
    const RodSolution rod = solve_rod(seg, {}).value();
    const RodPhModel m = ph_model_of_rod(rod).value();
    const double L = total_length(seg);
    EXPECT_NEAR(arc_length(m.curve), L, 1e-12 * L) << a;
    EXPECT_LT((m.control_points.front()).norm(), 1e-15) << a;
    EXPECT_LT((m.control_points.back() - rod.points.back()).norm(), 1e-12 * L) << a;
    EXPECT_LT(m.error.max, 0.02 * L) << a;
    EXPECT_TRUE(std::isfinite(m.error.max) && std::isfinite(m.error.mean)) << a;
    EXPECT_LT(m.error.tip, 1e-9 * L) << a;  // equal arc length at the tip: the same point
  }
}

TEST(ShapeError, MeanMaxTip) {
  const std::vector<Vec3> a{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}, b{Vec3(0, 0, 0), Vec3(1, 3, 0), Vec3(2, 0, 1)};
  const ShapeError e = shape_error(a, b);
  EXPECT_DOUBLE_EQ(e.mean, 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(e.max, 3.0);
  EXPECT_DOUBLE_EQ(e.tip, 1.0);
}

}  // namespace
}  // namespace ph
