// The inverse Euler-Bernoulli model (math-spec 6): equivalent curvature, pressures, reachability, load
// compensation, and the round trip through the forward rod.
#include <gtest/gtest.h>

#include <cmath>

#include "core/eb_inverse.hpp"
#include "core/ikm.hpp"
#include "core/ph_curve.hpp"
#include "core/rod.hpp"
#include "core/backbone.hpp"

namespace ph {
namespace {

constexpr double kPi = 3.14159265358979323846;

IkmSolution shape(const Vec3& tip, const Vec3& direction, double L) {
  IkmProblem p;
  p.base = {Vec3::Zero(), Vec3::UnitX()};
  p.tip = {tip, direction};
  p.length = L;
  return solve_ikm(p).value();
}

// A two-phalange Agilus-like finger (the preset's numbers: E = 0.4 MPa, I = 6.72e-9 m^4, Psi = 1.28e-6 m^3).
std::vector<RodSegment> finger() {
  std::vector<RodSegment> f{single_chamber_segment(0.057, 4e5, 6.72e-9, 1.28e-6, 0.0), single_chamber_segment(0.063, 4e5, 6.72e-9, 1.28e-6, 0.0)};
  for (RodSegment& s : f) s.pressure_max = 1.5e5;
  return f;
}

// A CBHA-like arm: two sections of three chambers at 90, 210, 330 degrees.
std::vector<RodSegment> trunk() {
  std::vector<RodSegment> t{passive_segment(0.185, 1.1e9, 2.5e-10), passive_segment(0.145, 1.1e9, 1.5e-10)};
  const double psi[2] = {9.05e-6, 5.03e-6};
  for (int k = 0; k < 2; ++k) {
    for (double deg : {90.0, 210.0, 330.0}) t[k].chambers.push_back(Chamber{deg * kPi / 180, psi[k], 0.0});
    t[k].pressure_max = 2.5e5;
  }
  return t;
}

// The mean signed curvature over [a, b] of arc length by an independent route: composite Simpson on
// kappa_signed(xi) sigma(xi) d xi with the PH curve's own derivatives (4000 intervals: error ~1e-13).
double mean_signed_curvature(const PhCurve& c, double a, double b) {
  const double xa = parameter_at_arc_length(c, a), xb = parameter_at_arc_length(c, b);
  const int n = 4000;
  double sum = 0;
  for (int k = 0; k <= n; ++k) {
    const double xi = xa + (xb - xa) * k / n;
    const Derivatives d = derivatives(c, xi);
    const double f = (d.d1.x() * d.d2.y() - d.d1.y() * d.d2.x()) / d.d1.squaredNorm();  // kappa_signed * sigma
    sum += (k == 0 || k == n ? 1 : k % 2 ? 4 : 2) * f;
  }
  return sum * (xb - xa) / (3.0 * n) / (b - a);
}

TEST(EbInverse, PlanarEquivalentCurvatureIsTheMeanSignedCurvature) {
  const IkmSolution s = shape(Vec3(0.05, 0.08, 0), Vec3(-0.5, 1, 0), 0.12);
  const InverseSolution inv = inverse_pressures(s.control_points, finger(), {}).value();
  ASSERT_TRUE(inv.planar);
  EXPECT_NEAR(inv.segments[0].equivalent_curvature.y(), mean_signed_curvature(s.curve, 0, 0.057), 1e-10);
  EXPECT_NEAR(inv.segments[1].equivalent_curvature.y(), mean_signed_curvature(s.curve, 0.057, 0.12), 1e-10);
  EXPECT_EQ(inv.segments[0].equivalent_curvature.x(), 0.0);
}

// The loaded / spatial path samples the shape (64 per segment, Simpson, double-reflection frame, both
// fourth order): on a planar shape it must agree with the exact turn to ~(h kappa)^4 ~ 1e-8 relative.
TEST(EbInverse, SampledPathAgreesWithTheExactPlanarTurn) {
  const IkmSolution s = shape(Vec3(0.05, 0.08, 0), Vec3(-0.5, 1, 0), 0.12);
  RodLoads tiny;
  tiny.tip_force = Vec3(0, -1e-9, 0);
  InverseOptions o;
  o.compensate_load = true;
  o.load_iterations = 0;
  const InverseSolution exact = inverse_pressures(s.control_points, finger(), {}).value();
  const InverseSolution sampled = inverse_pressures(s.control_points, finger(), tiny, o).value();
  for (int k = 0; k < 2; ++k) {
    const double kz = exact.segments[k].equivalent_curvature.y();
    EXPECT_NEAR(sampled.segments[k].equivalent_curvature.y(), kz, 1e-7 * std::abs(kz)) << k;
    EXPECT_NEAR(sampled.segments[k].equivalent_curvature.x(), 0.0, 1e-12) << k;
  }
}

// In 3D: against an independent rotation-minimising frame, d2' = -(d2 . t') t integrated by RK4 in xi
// (20000 steps), and the mean of (kappa b . d2, kappa b . d3) by the trapezoid rule (~1e-9). The
// inverse's 64 samples per segment are fourth order, (h kappa)^4 ~ 2e-8 relative here (measured
// 1.8e-8 and 1.4e-8); a Frenet frame instead would split the components wrongly at O(1).
TEST(EbInverse, SpatialEquivalentCurvatureUsesTheRotationMinimisingFrame) {
  const IkmSolution s = shape(Vec3(0.3, 0.09, 0.07), Vec3(0.6, 0.6, 0.5), 0.33);
  const InverseSolution inv = inverse_pressures(s.control_points, trunk(), {}).value();
  ASSERT_FALSE(inv.planar);
  const auto tangent = [&](double xi) { return hodograph(s.curve, xi).normalized(); };
  const auto rate = [&](double xi, const Vec3& d2) {  // d d2 / d xi
    const Derivatives d = derivatives(s.curve, xi);
    const Vec3 t = d.d1.normalized(), dt = (d.d2 - t.dot(d.d2) * t) / d.d1.norm();
    return Vec3(-d2.dot(dt) * t);
  };
  const int n = 20000;
  Vec3 d2 = Vec3::UnitY();
  Eigen::Vector2d sum[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  const double split = parameter_at_arc_length(s.curve, 0.185);
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  for (int k = 0; k <= n; ++k) {
    const double xi = static_cast<double>(k) / n, h = 1.0 / n;
    const Derivatives d = derivatives(s.curve, xi);
    const Vec3 kb = d.d1.cross(d.d2) / std::pow(d.d1.norm(), 3);
    const Eigen::Vector2d f = d.d1.norm() * Eigen::Vector2d(kb.dot(d2), kb.dot(tangent(xi).cross(d2)));
    if (k > 0) {
      // the trapezoid over [xi - h, xi], split at the joint by linear interpolation
      const double a = xi - h;
      if (xi <= split) sum[0] += 0.5 * h * (prev + f);
      else if (a >= split) sum[1] += 0.5 * h * (prev + f);
      else {
        const double w = (split - a) / h;
        const Eigen::Vector2d mid = prev + w * (f - prev);
        sum[0] += 0.5 * (split - a) * (prev + mid), sum[1] += 0.5 * (xi - split) * (mid + f);
      }
    }
    prev = f;
    if (k < n) {  // RK4 step of the frame, renormalised against the tangent
      const Vec3 k1 = rate(xi, d2), k2 = rate(xi + h / 2, d2 + h / 2 * k1), k3 = rate(xi + h / 2, d2 + h / 2 * k2), k4 = rate(xi + h, d2 + h * k3);
      d2 += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      const Vec3 t = tangent(xi + h);
      d2 = (d2 - d2.dot(t) * t).normalized();
    }
  }
  const Eigen::Vector2d expect[2] = {sum[0] / 0.185, sum[1] / 0.145};
  for (int k = 0; k < 2; ++k)
    EXPECT_LT((inv.segments[k].equivalent_curvature - expect[k]).norm(), 2e-7 * expect[k].norm()) << k << ": " << expect[k].transpose();
}

// forward(inverse(shape)) reproduces each segment's equivalent curvature, in both moment models, for the
// planar finger and the spatial trunk (no loads: the balance is solved exactly, so to round-off).
TEST(EbInverse, ForwardOfInverseReproducesTheEquivalentCurvature) {
  struct Case {
    std::vector<RodSegment> seg;
    IkmSolution s;
  };
  const Case cases[] = {{finger(), shape(Vec3(0.09, 0.07, 0), Vec3(0.8, 1, 0), 0.12)},  // bends most near the base
                        {trunk(), shape(Vec3(0.3, 0.09, 0.07), Vec3(0.6, 0.6, 0.5), 0.33)}};
  for (const Case& c : cases) {
    for (MomentModel model : {MomentModel::local, MomentModel::cumulative}) {
      InverseOptions o;
      o.model = model;
      const InverseSolution inv = inverse_pressures(c.s.control_points, c.seg, {}, o).value();
      ASSERT_TRUE(inv.achievable) << (inv.messages.empty() ? "" : inv.messages[0]);
      RodOptions ro;
      ro.model = model;
      const RodSolution rod = solve_rod(with_pressures(c.seg, inv), {}, ro).value();
      for (std::size_t k = 0; k < c.seg.size(); ++k) {
        const Eigen::Vector2d want = inv.segments[k].equivalent_curvature, got = rod.segment_curvature[k].tail<2>();
        EXPECT_LT((got - want).norm(), 1e-6 * want.norm()) << moment_model_name(model) << " segment " << k;
      }
    }
  }
}

// The cumulative model feeds the distal pressure into the proximal balance: for the same shape its
// proximal pressure is lower (the distal moment already bends it), and the local proximal pressure
// is the single-chamber closed form p = E I kappa / (Psi - I kappa) [4.24].
TEST(EbInverse, SingleChamberClosedFormAndTheCumulativeModel) {
  const IkmSolution s = shape(Vec3(0.09, 0.07, 0), Vec3(0.8, 1, 0), 0.12);  // kappa 13.6 then 1.9 1/m
  const std::vector<RodSegment> f = finger();
  const InverseSolution local = inverse_pressures(s.control_points, f, {}).value();
  InverseOptions o;
  o.model = MomentModel::cumulative;
  const InverseSolution cum = inverse_pressures(s.control_points, f, {}, o).value();
  for (int k = 0; k < 2; ++k) {
    const double kz = local.segments[k].equivalent_curvature.y();
    EXPECT_NEAR(local.segments[k].pressures[0], 4e5 * 6.72e-9 * kz / (1.28e-6 - 6.72e-9 * kz), 1e-9);
  }
  EXPECT_EQ(cum.segments[1].pressures[0], local.segments[1].pressures[0]);  // the tip segment has no distal one
  // proximal balance: (E + p0) I k0 = Psi p0 + Psi p1
  const double k0 = cum.segments[0].equivalent_curvature.y(), p0 = cum.segments[0].pressures[0], p1 = cum.segments[1].pressures[0];
  EXPECT_NEAR((4e5 + p0) * 6.72e-9 * k0, 1.28e-6 * (p0 + p1), 1e-12);
  EXPECT_LT(p0, local.segments[0].pressures[0]);
}

// Three chambers: the smallest pressure sits at the lower limit (0, then 20 kPa), the bending equations
// hold, and the round trip still reproduces the curvature.
TEST(EbInverse, ThreeChamberCommonModeSitsAtTheLowerLimit) {
  const IkmSolution s = shape(Vec3(0.3, 0.09, 0.07), Vec3(0.6, 0.6, 0.5), 0.33);
  for (double lower : {0.0, 2e4}) {
    std::vector<RodSegment> t = trunk();
    for (RodSegment& g : t) g.pressure_min = lower;
    const InverseSolution inv = inverse_pressures(s.control_points, t, {}).value();
    ASSERT_TRUE(inv.achievable);
    const RodSolution rod = solve_rod(with_pressures(t, inv), {}).value();
    for (int k = 0; k < 2; ++k) {
      const std::vector<double>& p = inv.segments[k].pressures;
      EXPECT_NEAR(*std::min_element(p.begin(), p.end()), lower, 1e-9 * 2.5e5) << k;
      EXPECT_LE(*std::max_element(p.begin(), p.end()), 2.5e5);
      const Eigen::Vector2d want = inv.segments[k].equivalent_curvature;
      EXPECT_LT((rod.segment_curvature[k].tail<2>() - want).norm(), 1e-6 * want.norm());
    }
  }
}

// Beyond the range: the pressure at the limit, reported with the curvature it achieves (checked
// against the forward rod), never silently clamped. Three ways: above the upper limit, a bend the
// other way (below 0), and beyond Psi / I where no pressure reaches.
TEST(EbInverse, UnreachableCurvaturesAreReportedWithTheAchievableOne) {
  const std::vector<RodSegment> f1{single_chamber_segment(0.087, 4e5, 6.72e-9, 1.28e-6, 0.0)};
  std::vector<RodSegment> f = f1;
  f[0].pressure_max = 1.5e5;
  const auto arc = [](double k, double L) {  // the circular arc as a PH quintic (via the IKM)
    return shape(Vec3(std::sin(k * L) / k, (1 - std::cos(k * L)) / k, 0), Vec3(std::cos(k * L), std::sin(k * L), 0), L);
  };
  {  // 60 1/m needs more than 1.5 bar (52 1/m at 1.5 bar)
    const InverseSolution inv = inverse_pressures(arc(60, 0.087).control_points, f, {}).value();
    EXPECT_FALSE(inv.achievable);
    EXPECT_FALSE(inv.segments[0].reachable);
    ASSERT_EQ(inv.segments[0].required.size(), 1u);
    EXPECT_GT(inv.segments[0].required[0], 1.5e5);
    EXPECT_EQ(inv.segments[0].pressures[0], 1.5e5);
    const RodSolution rod = solve_rod(with_pressures(f, inv), {}).value();
    EXPECT_NEAR(rod.segment_curvature[0].z(), inv.segments[0].achievable_curvature.y(), 1e-9);
    ASSERT_EQ(inv.messages.size(), 1u);
    EXPECT_NE(inv.messages[0].find("above the limit 150000 Pa (1.5 bar)"), std::string::npos) << inv.messages[0];
  }
  {  // bending toward -y needs a negative pressure: the chamber stays at 0 and the finger straight
    const InverseSolution inv = inverse_pressures(arc(-20, 0.087).control_points, f, {}).value();
    EXPECT_FALSE(inv.achievable);
    EXPECT_EQ(inv.segments[0].pressures[0], 0.0);
    EXPECT_EQ(inv.segments[0].achievable_curvature.y(), 0.0);
    EXPECT_NE(inv.messages[0].find("below the lower limit"), std::string::npos) << inv.messages[0];
  }
  {  // beyond Psi / I = 190 1/m (the default range)
    const InverseSolution inv = inverse_pressures(arc(200, 0.02).control_points, {single_chamber_segment(0.02, 4e5, 6.72e-9, 1.28e-6, 0.0)}, {}).value();
    EXPECT_FALSE(inv.achievable);
    EXPECT_TRUE(inv.segments[0].required.empty());
    EXPECT_NE(inv.messages[0].find("beyond what any pressure reaches"), std::string::npos) << inv.messages[0];
  }
}

TEST(EbInverse, OneChamberCannotBendOutOfItsPlane) {
  const IkmSolution s = shape(Vec3(0.05, 0.06, 0.03), Vec3(-0.2, 1, 0.4), 0.12);
  const InverseSolution inv = inverse_pressures(s.control_points, finger(), {}).value();
  EXPECT_FALSE(inv.achievable);
  EXPECT_NE(inv.messages[0].find("perpendicular to the chamber's bending axis"), std::string::npos) << inv.messages[0];
}

// The trunk under its own weight (3.09 kg/m) and a 200 g tip mass, gravity along -x (it stands on a table).
RodLoads trunk_weight_and_200g() {
  RodLoads loads;
  loads.line_density = 3.0909;
  loads.gravity = Vec3(-9.81, 0, 0);
  loads.tip_force = Vec3(-0.2 * 9.81, 0, 0);
  return loads;
}

// Load compensation on a trunk under its own weight and a 200 g tip mass (gravity along -x: the arm
// stands on a table): with compensation the forward rod under the loads reproduces the equivalent
// curvatures (Newton on the rod's load moment: to its 1e-10 tolerance), ignoring the load does not.
TEST(EbInverse, LoadCompensationReachesTheCurvatureUnderLoad) {
  const IkmSolution s = shape(Vec3(0.3, 0.09, 0.07), Vec3(0.6, 0.6, 0.5), 0.33);
  const RodLoads loads = trunk_weight_and_200g();
  InverseOptions o;
  o.compensate_load = true;
  const InverseSolution comp = inverse_pressures(s.control_points, trunk(), loads, o).value();
  ASSERT_TRUE(comp.load_converged) << (comp.messages.empty() ? "" : comp.messages.back());
  const InverseSolution plain = inverse_pressures(s.control_points, trunk(), loads).value();
  RodOptions ro;
  ro.steps_per_segment = o.forward_steps;
  const RodSolution a = solve_rod(with_pressures(trunk(), comp), loads, ro).value(), b = solve_rod(with_pressures(trunk(), plain), loads, ro).value();
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d want = comp.segments[k].equivalent_curvature;
    EXPECT_LT((a.segment_curvature[k].tail<2>() - want).norm(), 1e-6 * want.norm()) << k;
    EXPECT_GT((b.segment_curvature[k].tail<2>() - want).norm(), 0.1 * want.norm()) << k;
  }
}

// The compensation's verdict and `achievable` agree (docs/mechanics.md, "Reachability"). With no load
// there is nothing to compensate: the load moment is zero along every shape, the compensation's root
// exactly, so it is converged without a forward solve and the pressures are the uncompensated ones. The
// other side of that threshold: the smallest load runs the compensation on the rod (and converges).
TEST(EbInverse, AnUnloadedCompensationIsTriviallyConverged) {
  const IkmSolution s = shape(Vec3(0.05, 0.08, 0), Vec3(-0.5, 1, 0), 0.12);
  InverseOptions o;
  o.compensate_load = true;
  const InverseSolution plain = inverse_pressures(s.control_points, finger(), {}).value();
  EXPECT_EQ(plain.load_compensation, LoadCompensation::off);
  EXPECT_FALSE(plain.load_converged);
  RodLoads weightless;  // a line density without gravity, and gravity without a line density: no load
  weightless.line_density = 0.05;
  RodLoads massless;
  massless.gravity = Vec3(0, -9.81, 0);
  for (const RodLoads& none : {RodLoads{}, weightless, massless}) {
    const InverseSolution inv = inverse_pressures(s.control_points, finger(), none, o).value();
    EXPECT_EQ(inv.load_compensation, LoadCompensation::no_load);
    EXPECT_TRUE(inv.load_converged);
    EXPECT_TRUE(inv.achievable);
    EXPECT_EQ(inv.load_iterations, 0);
    EXPECT_TRUE(inv.messages.empty());
    for (int k = 0; k < 2; ++k) EXPECT_EQ(inv.segments[k].pressures, plain.segments[k].pressures) << k;
  }
  RodLoads tiny;
  tiny.tip_force = Vec3(0, -1e-9, 0);
  const InverseSolution inv = inverse_pressures(s.control_points, finger(), tiny, o).value();
  EXPECT_EQ(inv.load_compensation, LoadCompensation::converged);
  EXPECT_TRUE(inv.load_converged);
  EXPECT_TRUE(inv.achievable);
  EXPECT_GT(inv.load_iterations, 0);
  // load_iterations = 0, the thesis's one pass: not iterated, so it claims no convergence; the shape's
  // reachability is the balance's alone (as without compensation)
  InverseOptions one = o;
  one.load_iterations = 0;
  const InverseSolution pass = inverse_pressures(s.control_points, finger(), tiny, one).value();
  EXPECT_EQ(pass.load_compensation, LoadCompensation::one_pass);
  EXPECT_FALSE(pass.load_converged);
  EXPECT_TRUE(pass.achievable);
  EXPECT_EQ(pass.load_iterations, 0);
  one.load_iterations = -1;
  EXPECT_EQ(inverse_pressures(s.control_points, finger(), tiny, one).error().field, "load_iterations");
}

// Both sides of the iteration cap on the CBHA under its weight and 200 g: a cap one Newton step short
// of the root is not converged, makes the shape unachievable and says why; a cap the root is reached
// within (the last allowed step included: a review found that one reported as not converged) is
// converged, with the same pressures as the default cap.
TEST(EbInverse, TheIterationCapJudgesTheCompensationOnBothSides) {
  const IkmSolution s = shape(Vec3(0.3, 0.09, 0.07), Vec3(0.6, 0.6, 0.5), 0.33);
  const RodLoads loads = trunk_weight_and_200g();
  InverseOptions o;
  o.compensate_load = true;
  const InverseSolution full = inverse_pressures(s.control_points, trunk(), loads, o).value();
  ASSERT_TRUE(full.load_converged);
  ASSERT_TRUE(full.achievable) << (full.messages.empty() ? "" : full.messages[0]);
  int first = 0;  // the smallest cap that converges
  for (int cap = 1; cap <= o.load_iterations; ++cap) {
    InverseOptions c = o;
    c.load_iterations = cap;
    const InverseSolution inv = inverse_pressures(s.control_points, trunk(), loads, c).value();
    bool same = true;
    for (int k = 0; k < 2; ++k) same = same && inv.segments[k].pressures == full.segments[k].pressures;
    EXPECT_EQ(inv.load_converged, inv.load_compensation == LoadCompensation::converged) << cap;
    EXPECT_EQ(inv.achievable, inv.load_converged) << cap;  // every segment is reachable here
    if (same) {
      EXPECT_TRUE(inv.load_converged) << cap << ": the default's root, reported as not converged";
    }
    if (inv.load_converged) {
      if (!first) first = cap;
      EXPECT_TRUE(same) << cap;
      EXPECT_EQ(inv.load_iterations, full.load_iterations) << cap;
      EXPECT_TRUE(inv.messages.empty()) << cap;
    } else {
      EXPECT_EQ(first, 0) << cap << ": a larger cap converged, this one not";
      EXPECT_EQ(inv.load_compensation, LoadCompensation::not_converged) << cap;
      ASSERT_FALSE(inv.messages.empty()) << cap;
      EXPECT_NE(inv.messages.back().find("did not settle"), std::string::npos) << inv.messages.back();
    }
  }
  EXPECT_GT(first, 1);  // both sides seen: cap 1 is short of the root
}

// A planar shape under an out-of-plane load (the CBHA lying on its side, its weight along -z): the
// compensation solves both body components (a review found it kept only the in-plane one), and the
// forward rod under the load then reproduces both equivalent curvatures.
TEST(EbInverse, OutOfPlaneLoadOnAPlanarShapeIsCompensated) {
  const IkmSolution s = shape(Vec3(0.25, 0.15, 0), Vec3(0.2, 1, 0), 0.33);
  RodLoads loads;
  loads.line_density = 3.0909;
  loads.gravity = Vec3(0, 0, -9.81);
  InverseOptions o;
  o.compensate_load = true;
  const InverseSolution inv = inverse_pressures(s.control_points, trunk(), loads, o).value();
  ASSERT_TRUE(inv.load_converged);
  EXPECT_FALSE(inv.planar);
  RodOptions ro;
  ro.steps_per_segment = o.forward_steps;
  const RodSolution rod = solve_rod(with_pressures(trunk(), inv), loads, ro).value();
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d want = inv.segments[k].equivalent_curvature;
    EXPECT_LT((rod.segment_curvature[k].tail<2>() - want).norm(), 1e-6 * want.norm()) << k;
  }
  // a single-chamber finger cannot hold its plane under that load: reported, not hidden
  std::vector<RodSegment> f = finger();
  RodLoads fl;
  fl.tip_force = Vec3(0, 0, -0.1);
  const IkmSolution fs = shape(Vec3(0.09, 0.07, 0), Vec3(0.8, 1, 0), 0.12);
  const InverseSolution fi = inverse_pressures(fs.control_points, f, fl, o).value();
  EXPECT_FALSE(fi.achievable);
}

// Chambers at 0, 90 and 180 degrees: an antagonistic pair about d3 and one chamber about +d2; the
// common mode only moves the pair (nu has a zero component), and the smallest pressure still sits at
// the lower limit. The shape bends about +d2 only (z mirrored), which this layout can do; about -d2
// it cannot, and says so.
TEST(EbInverse, GeneralThreeChamberLayout) {
  std::vector<RodSegment> t = trunk();
  for (RodSegment& g : t)
    for (int j = 0; j < 3; ++j) g.chambers[j].angle = j * kPi / 2;
  EXPECT_FALSE(inverse_pressures(shape(Vec3(0.3, 0.09, 0.07), Vec3(0.6, 0.6, 0.5), 0.33).control_points, t, {}).value().achievable);
  const IkmSolution s = shape(Vec3(0.3, 0.09, -0.07), Vec3(0.6, 0.6, -0.5), 0.33);
  const InverseSolution inv = inverse_pressures(s.control_points, t, {}).value();
  ASSERT_TRUE(inv.achievable) << (inv.messages.empty() ? "" : inv.messages[0]);
  const RodSolution rod = solve_rod(with_pressures(t, inv), {}).value();
  for (int k = 0; k < 2; ++k) {
    const std::vector<double>& p = inv.segments[k].pressures;
    EXPECT_NEAR(*std::min_element(p.begin(), p.end()), 0.0, 1e-9 * 2.5e5);
    const Eigen::Vector2d want = inv.segments[k].equivalent_curvature;
    EXPECT_LT((rod.segment_curvature[k].tail<2>() - want).norm(), 1e-6 * want.norm());
  }
}

// Round-off is not a verdict: a straight finger perturbed by 1e-12 m needs a pressure of ~-1e-6 Pa (on
// the lower limit, to the range's 1e-9), and a 1 nm out-of-plane offset is below the off-axis tolerance.
TEST(EbInverse, RoundOffIsReachable) {
  std::vector<Vec3> straight;
  for (int k = 0; k <= 5; ++k) straight.push_back(Vec3(0.12 * k / 5, 0, 0));
  straight[3].y() -= 1e-12;
  straight[5].x() = 0.12 + 0.0;
  const InverseSolution a = inverse_pressures(straight, finger(), {}).value();
  EXPECT_TRUE(a.achievable) << (a.messages.empty() ? "" : a.messages[0]);
  for (const SegmentInverse& g : a.segments) EXPECT_LT(std::abs(g.pressures[0]), 1e-3);
  std::vector<Vec3> lifted = shape(Vec3(0.09, 0.07, 0), Vec3(0.8, 1, 0), 0.12).control_points;
  lifted[3].z() += 1e-9;
  EXPECT_TRUE(inverse_pressures(lifted, finger(), {}).value().achievable);
}

TEST(EbInverse, CuspsAreRefused) {
  std::vector<Vec3> cusp{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, -1, 0)};  // p'(1/2) = 0
  double len = 0;
  for (int k = 0; k < 20000; ++k) {
    const auto at = [&](double t) { return Vec3((1 - t) * (1 - t) * (1 - t) * cusp[0] + 3 * (1 - t) * (1 - t) * t * cusp[1] + 3 * (1 - t) * t * t * cusp[2] + t * t * t * cusp[3]); };
    len += (at((k + 1) / 20000.0) - at(k / 20000.0)).norm();
  }
  for (Vec3& p : cusp) p *= 0.33 / len;
  const Error e = inverse_pressures(cusp, trunk(), {}).error();
  EXPECT_EQ(e.field, "control_points");
  EXPECT_NE(e.reason.find("regular curve"), std::string::npos) << e.message();
  // a cusp off the sample grid (t = 0.5 is a sample): the cubic with p'(0.37) = 0
  const double t0 = 0.37;  // p'/3 = (1-t)^2 d0 + 2 (1-t) t d1 + t^2 d2, zero at t0 for this d1
  const Vec3 d0(1, 0, 0), d2(0, 1, 0), d1 = -((1 - t0) * (1 - t0) * d0 + t0 * t0 * d2) / (2 * (1 - t0) * t0);
  std::vector<Vec3> off{Vec3::Zero(), d0, d0 + d1, d0 + d1 + d2};
  double lo = 0;
  for (int k = 0; k < 20000; ++k) {
    const auto at = [&](double t) { return Vec3((1 - t) * (1 - t) * (1 - t) * off[0] + 3 * (1 - t) * (1 - t) * t * off[1] + 3 * (1 - t) * t * t * off[2] + t * t * t * off[3]); };
    lo += (at((k + 1) / 20000.0) - at(k / 20000.0)).norm();
  }
  for (Vec3& p : off) p *= 0.33 / lo;
  const Error e2 = inverse_pressures(off, trunk(), {}).error();
  EXPECT_NE(e2.reason.find("regular curve"), std::string::npos) << e2.message();
}

TEST(EbInverse, InvalidShapesAndLayoutsAreRefused) {
  const IkmSolution s = shape(Vec3(0.05, 0.08, 0), Vec3(-0.5, 1, 0), 0.12);
  std::vector<Vec3> moved = s.control_points;
  for (Vec3& p : moved) p += Vec3(0.001, 0, 0);
  EXPECT_EQ(inverse_pressures(moved, finger(), {}).error().field, "control_points[0]");
  std::vector<Vec3> turned = s.control_points;
  for (Vec3& p : turned) p = Vec3(p.x(), -p.z(), p.y());  // tangent still +x, a rotation about x: fine
  EXPECT_TRUE(inverse_pressures(turned, finger(), {}).ok());
  std::vector<Vec3> tilted = s.control_points;
  for (Vec3& p : tilted) p = Vec3(p.y(), -p.x(), p.z());  // tangent now -y
  EXPECT_EQ(inverse_pressures(tilted, finger(), {}).error().field, "control_points[1]");
  std::vector<RodSegment> short_finger = finger();
  short_finger[1].length = 0.05;
  EXPECT_EQ(inverse_pressures(s.control_points, short_finger, {}).error().message(),
            "control_points: must equal the segments' total length 0.107 m (to 1e-6 relative), got arc length 0.12 m");
  std::vector<RodSegment> two = finger();
  two[0].chambers.push_back(two[0].chambers[0]);
  EXPECT_EQ(inverse_pressures(s.control_points, two, {}).error().message(),
            "segments[0].chambers: the inverse model takes 0, 1 or 3 chambers per segment, got 2 chambers");
}

}  // namespace
}  // namespace ph
