// Actuation formulas and the planar Euler-Bernoulli rod (math-spec 6; issue 5, in progress).
#include <gtest/gtest.h>

#include <cmath>

#include "core/actuation.hpp"
#include "core/rod.hpp"

namespace ph {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Actuation, ClosedForms) {
  EXPECT_NEAR(moment_arm_circular(0.002, 0.003), kPi * 4e-6 * 0.005, 1e-22);  // pi r^2 (d + r) [4.1]
  EXPECT_NEAR(moment_arm_rectangular(0.01, 0.004, 0.001), 0.01 * 0.004 * 0.003, 1e-20);  // a H (H/2 + e) [5.4]
  EXPECT_NEAR(parallel_axis(2e-12, 1e-5, 3e-3), 2e-12 + 9e-11, 1e-25);  // [4.5]
  EXPECT_EQ(stiffness_under_pressure(1e6, 1e-10, 2e5), 1.2e6 * 1e-10);  // [4.6]
  EXPECT_NEAR(young_from_yeoh(0.1e6, 0.49), 2 * 0.2e6 * 1.49, 1e-6);  // mu = 2 C1, E = 2 mu (1 + nu)
}

// A pure end moment bends the rod into a circular arc of curvature M / EI (RK4 integrates a linear
// theta exactly; the positions to ~h^4 kappa^4 L ~ 1e-14 here).
TEST(Rod, PureEndMomentGivesACircularArc) {
  const double L = 0.33, EI = 1e6 * 1e-10, M = 2e-4, k = M / EI;
  RodLoads loads;
  loads.tip_moment = Vec3(0, 0, M);
  const RodSolution r = solve_planar_rod({passive_segment(L, 1e6, 1e-10)}, loads).value();
  for (std::size_t i = 0; i < r.s.size(); ++i) {
    const double s = r.s[i];
    EXPECT_NEAR(r.points[i].x(), std::sin(k * s) / k, 1e-9 * L);
    EXPECT_NEAR(r.points[i].y(), (1 - std::cos(k * s)) / k, 1e-9 * L);
    EXPECT_NEAR(r.theta[i], k * s, 1e-12);
  }
}

// A small tip load: the linear cantilever deflection P L^3 / 3 EI. The relative nonlinear correction is
// O(alpha^2) with alpha = P L^2 / EI = 1e-4, so 1e-6 relative is ample.
TEST(Rod, SmallTipLoadMatchesTheLinearCantilever) {
  const double L = 0.2, EI = 0.05, P = 1e-4 * EI / (L * L);
  RodLoads loads;
  loads.tip_force = Vec3(0, -P, 0);
  const RodSolution r = solve_planar_rod({passive_segment(L, 5e8, 1e-10)}, loads).value();
  EXPECT_NEAR(-r.points.back().y(), P * L * L * L / (3 * EI), 1e-6 * P * L * L * L / (3 * EI));
}

// Large deflections against the published elastica: K. E. Bisshopp and D. C. Drucker, "Large deflection
// of cantilever beams", Quarterly of Applied Mathematics 3 (1945) 272-275, a tip load P normal to the
// undeformed rod, alpha = P L^2 / EI: horizontal and vertical tip coordinates / L to four places
// (alpha = 1: 0.9436, 0.3017; alpha = 2: 0.8394, 0.4935; alpha = 5: 0.6124, 0.7138; alpha = 10:
// 0.4450, 0.8106), the values of their table as reproduced in the compliant-mechanism literature; the
// scan found in this session's search corpus was not legible enough to re-read them digit by digit.
// Tolerance: half a unit of the last place.
TEST(Rod, LargeTipLoadsMatchBisshoppDrucker) {
  const struct {
    double alpha, x, y;
  } table[] = {{1, 0.9436, 0.3017}, {2, 0.8394, 0.4935}, {5, 0.6124, 0.7138}, {10, 0.4450, 0.8106}};
  for (const auto& row : table) {
    RodLoads loads;
    loads.tip_force = Vec3(0, -row.alpha, 0);
    const RodSolution r = solve_planar_rod({passive_segment(1.0, 1.0, 1.0)}, loads).value();
    EXPECT_NEAR(r.points.back().x(), row.x, 5e-5) << row.alpha;
    EXPECT_NEAR(-r.points.back().y(), row.y, 5e-5) << row.alpha;
  }
}

// One pressurized chamber: its segment bends at Psi p / ((E + p) I) (constant curvature, away from the
// chamber when Psi > 0 puts the chamber on the -y side), and in the local model the other segment stays
// straight; in the thesis's cumulative model the distal moment also bends the proximal segment.
TEST(Rod, ChamberBendsItsOwnSegmentInTheLocalModel) {
  const RodSegment proximal = single_chamber_segment(0.057, 1e6, 1e-10, 2e-9, 0.0), distal = single_chamber_segment(0.063, 1e6, 1e-10, 2e-9, 5e4);
  const RodSolution local = solve_planar_rod({proximal, distal}, {}).value();
  const double k = 2e-9 * 5e4 / ((1e6 + 5e4) * 1e-10);
  const std::size_t joint = 200;  // steps_per_segment
  for (std::size_t i = 0; i <= joint; ++i) EXPECT_NEAR(local.theta[i], 0.0, 1e-15);
  EXPECT_NEAR(local.theta.back(), k * 0.063, 1e-12);
  RodOptions cumulative;
  cumulative.model = MomentModel::cumulative;
  const RodSolution cum = solve_planar_rod({proximal, distal}, {}, cumulative).value();
  EXPECT_NEAR(cum.theta[joint], 2e-9 * 5e4 / (1e6 * 1e-10) * 0.057, 1e-12);
}

// The spatial rod under a pure end moment M (no force): m(s) = M is constant, and for equal bending
// stiffness about d2 and d3 the tangent precesses about M at the rate |M| / EI whatever G J is
// (t' = (M x t) / EI), so the backbone is the helix
//   r(s) = sin(W s)/W e + (1 - cos(W s))/W (M^ x e) + (s - sin(W s)/W)(M^ . e) M^,  W = |M| / EI,
// with the twist u_1 = (M . t) / G J = (M . e) / G J (constant). RK4 at 200 steps: ~1e-12 L.
TEST(Rod, SpatialPureEndMomentGivesTheHelix) {
  const double L = 0.3, E = 2e6, I = 1e-9, nu = 0.45, EI = E * I;
  const Vec3 M(1.5e-3, -2e-3, 2.5e-3), e = Vec3::UnitX(), n = M.normalized();
  const double W = M.norm() / EI;
  RodLoads loads;
  loads.tip_moment = M;
  RodSegment seg = passive_segment(L, E, I);
  seg.poisson = nu;
  const RodSolution r = solve_spatial_rod({seg}, loads).value();
  ASSERT_EQ(r.points.size(), 201u);
  for (std::size_t i = 0; i < r.s.size(); ++i) {
    const double s = r.s[i];
    const Vec3 expect = std::sin(W * s) / W * e + (1 - std::cos(W * s)) / W * n.cross(e) + (s - std::sin(W * s) / W) * n.dot(e) * n;
    EXPECT_LT((r.points[i] - expect).norm(), 1e-10 * L) << s;
  }
  EXPECT_NEAR(r.segment_curvature[0].x(), M.dot(e) * (1 + nu) / EI, 1e-9 * W);
}

// The planar and spatial solvers on the same planar problem (two chambers, tip force, self-weight, both
// moment models): the same backbone. Both integrate with RK4 at h = l / 200, so they differ by their
// discretisation errors, O((h kappa)^4) L ~ 1e-10 L here.
TEST(Rod, PlanarAndSpatialAgreeOnPlanarLoads) {
  const std::vector<RodSegment> finger{single_chamber_segment(0.057, 4e5, 6.7e-9, 1.28e-6, 3e4),
                                       single_chamber_segment(0.063, 4e5, 6.7e-9, 1.28e-6, 6e4)};
  RodLoads loads;
  loads.tip_force = Vec3(0.05, -0.2, 0);
  loads.line_density = 0.14;
  loads.gravity = Vec3(0, -9.81, 0);
  for (MomentModel model : {MomentModel::local, MomentModel::cumulative}) {
    RodOptions o;
    o.model = model;
    const RodSolution a = solve_planar_rod(finger, loads, o).value(), b = solve_spatial_rod(finger, loads, o).value();
    ASSERT_EQ(a.points.size(), b.points.size());
    double worst = 0;
    for (std::size_t i = 0; i < a.points.size(); ++i) worst = std::max(worst, (a.points[i] - b.points[i]).norm());
    EXPECT_LT(worst, 1e-9 * 0.12) << moment_model_name(model);
    EXPECT_GT(std::abs(a.points.back().y()), 0.02);  // a strongly bent finger, not a trivial case
    for (std::size_t k = 0; k < 2; ++k) EXPECT_NEAR(a.segment_curvature[k].z(), b.segment_curvature[k].z(), 1e-8);
  }
}

// Bisshopp-Drucker again, with the load along -z: the spatial solver bends in the xz-plane.
TEST(Rod, SpatialLargeTipLoadsMatchBisshoppDrucker) {
  const struct {
    double alpha, x, y;
  } table[] = {{1, 0.9436, 0.3017}, {2, 0.8394, 0.4935}, {5, 0.6124, 0.7138}, {10, 0.4450, 0.8106}};
  for (const auto& row : table) {
    RodLoads loads;
    loads.tip_force = Vec3(0, 0, -row.alpha);
    const RodSolution r = solve_spatial_rod({passive_segment(1.0, 1.0, 1.0)}, loads).value();
    EXPECT_NEAR(r.points.back().x(), row.x, 5e-5) << row.alpha;
    EXPECT_NEAR(-r.points.back().z(), row.y, 5e-5) << row.alpha;
    EXPECT_NEAR(r.points.back().y(), 0.0, 1e-12) << row.alpha;
  }
}

// A three-chamber section (chambers at 90, 210 and 330 degrees), one chamber pressurized: a circular arc
// of curvature Psi p / ((E + p / 3) I) bending away from the chamber, here the +z side, so toward -z.
TEST(Rod, OneOfThreeChambersBendsAwayFromIt) {
  const double l = 0.185, E = 1.1e9, I = 2.5e-10, Psi = 9e-6, p = 2e5;
  RodSegment sec = passive_segment(l, E, I);
  for (double deg : {90.0, 210.0, 330.0}) sec.chambers.push_back(Chamber{deg * kPi / 180, Psi, deg == 90.0 ? p : 0.0});
  const RodSolution r = solve_spatial_rod({sec}, {}).value();
  const double k = Psi * p / ((E + p / 3) * I);
  EXPECT_NEAR(r.segment_curvature[0].y(), k, 1e-12 * k);  // about +d2: turns +x toward -z
  EXPECT_NEAR(r.segment_curvature[0].z(), 0.0, 1e-12 * k);
  EXPECT_NEAR(r.points.back().x(), std::sin(k * l) / k, 1e-10 * l);
  EXPECT_NEAR(r.points.back().z(), -(1 - std::cos(k * l)) / k, 1e-10 * l);
  EXPECT_NEAR(r.points.back().y(), 0.0, 1e-12 * l);
}

// Beyond Bisshopp and Drucker's table: PL^2/EI = 20 and 50, where plain Newton from the straight rod
// lands on looped, unstable equilibria. Reference: the stable branch computed in this project's review
// by an independent program (its own Kirchhoff integrator, a root scan in the base moment and load
// continuation): tip (0.316, -0.869) and (0.200, -0.917), to the three places quoted. The stable
// branch also has the base moment -P x_tip.
TEST(Rod, VeryLargeTipLoadsStayOnTheStableBranch) {
  const struct {
    double alpha, x, y;
  } table[] = {{20, 0.316, 0.869}, {50, 0.200, 0.917}};
  for (const auto& row : table)
    for (bool spatial : {false, true}) {
      RodLoads loads;
      loads.tip_force = Vec3(0, -row.alpha, 0);
      const RodSolution r = (spatial ? solve_spatial_rod : solve_planar_rod)({passive_segment(1.0, 1.0, 1.0)}, loads, {}).value();
      EXPECT_NEAR(r.points.back().x(), row.x, 5e-4) << row.alpha << " spatial " << spatial;
      EXPECT_NEAR(-r.points.back().y(), row.y, 5e-4) << row.alpha << " spatial " << spatial;
      EXPECT_NEAR(r.base_moment.z(), -row.alpha * r.points.back().x(), 1e-9 * row.alpha);
    }
  RodLoads too_much;
  too_much.tip_force = Vec3(0, -60, 0);
  EXPECT_EQ(solve_planar_rod({passive_segment(1.0, 1.0, 1.0)}, too_much).error().message(),
            "loads: bend the rod beyond the solver's validated range (at most 50): beyond it the shooting can no longer tell the stable "
            "equilibrium from looped ones, got (L |F| + L^2 |w| / 2) L / EI = 60");
}

// A curvature the default grid cannot resolve: the grid is refined until no RK4 step turns the tangent
// by more than 0.05 rad, so the backbone keeps its length and the arc its curvature; beyond 20000 steps
// per segment the solver refuses.
TEST(Rod, StrongCurvatureRefinesTheGrid) {
  const double L = 0.087, k = 1.28e-6 * 4e4 / (4.4e5 * 1e-10);  // ~1160 1/m: 100 rad over the rod
  const RodSolution r = solve_planar_rod({single_chamber_segment(L, 4e5, 1e-10, 1.28e-6, 4e4)}, {}).value();
  EXPECT_GE(r.s.size(), static_cast<std::size_t>(k * L / 0.05));
  double length = 0;
  for (std::size_t i = 0; i + 1 < r.points.size(); ++i) length += (r.points[i + 1] - r.points[i]).norm();
  EXPECT_NEAR(length, L, 1e-3 * L);  // a chord polygon of a circle, 0.05 rad per chord: 1 - sinc(0.025) ~ 1e-4
  EXPECT_NEAR(r.segment_curvature[0].z(), k, 1e-9 * k);
  const Error e = solve_spatial_rod({single_chamber_segment(L, 4e5, 1e-12, 1.28e-6, 4e4)}, {}).error();  // 10000 rad
  EXPECT_EQ(e.field, "segments");
  EXPECT_NE(e.reason.find("bend more than the solver resolves"), std::string::npos) << e.reason;
}

TEST(Rod, InvalidSegmentsAreRefused) {
  EXPECT_EQ(solve_planar_rod({}, {}).error().message(), "segments: must hold at least one segment, got []");
  EXPECT_EQ(solve_planar_rod({passive_segment(-0.1, 1e6, 1e-10)}, {}).error().message(), "segments[0].length: must be a finite length of at least 1e-6 m, got -0.1");
  EXPECT_EQ(solve_planar_rod({passive_segment(0.1, 0, 1e-10)}, {}).error().message(), "segments[0].E: must be a finite Young's modulus > 0 (Pa), got 0");
}

}  // namespace
}  // namespace ph
