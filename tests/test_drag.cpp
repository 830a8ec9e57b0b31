// Constrained drags of Gauss-Lobatto points: invariants over thousands of seeded random drags.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include <Eigen/Geometry>

#include "core/drag.hpp"
#include "core/gauss_lobatto.hpp"
#include "tests/test_util.hpp"

namespace ph {
namespace {

struct Start {
  std::vector<Vec3> polygon;
  std::vector<Quat> preimage;
};

Start random_start(std::mt19937_64& rng) {
  const PhCurve c = test::random_curve(rng, 3);
  return {gauss_lobatto_polygon(c, 5), c.preimage};
}

void check_drag(const Start& s, int index, const Vec3& target, DragMode mode, int& boundaries, const std::string& what) {
  DragRequest req{s.polygon, s.preimage, index, target, mode};
  const Result<DragResult> r = drag_gl_point(req);
  ASSERT_TRUE(r.ok()) << what << ": " << r.error().message();
  const double L0 = polygon_length(s.polygon);
  const std::vector<Vec3>& q = r->polygon;
  ASSERT_EQ(q.size(), 6u);
  // the base point is clamped in both modes, the base direction too
  EXPECT_EQ(q[0], s.polygon[0]) << what;
  EXPECT_LT(((q[1] - q[0]).normalized() - (s.polygon[1] - s.polygon[0]).normalized()).norm(), 1e-12) << what;
  if (mode == DragMode::inextensible) {
    EXPECT_NEAR(r->length, L0, 1e-12 * L0) << what;
  }
  EXPECT_NEAR(r->length, polygon_length(q), 1e-15 * L0) << what;
  // what is shown is exact: the curve's own GL polygon is the polygon
  EXPECT_LE(r->solution.residual, 1e-9) << what;
  EXPECT_NEAR(arc_length(r->solution.curve), r->length, 1e-9 * L0) << what;
  const std::vector<Vec3> own = gauss_lobatto_polygon(r->solution.curve, 5);
  for (int k = 0; k <= 5; ++k) EXPECT_LT((own[k] - q[k]).norm(), 1e-9 * L0) << what;
  // the dragged point gets no further from the (applied part of the) target than it was
  const Vec3 applied = s.polygon[index] + r->fraction * (target - s.polygon[index]);
  EXPECT_LE((q[index] - applied).norm(), (s.polygon[index] - applied).norm() + 1e-12 * L0) << what;
  // points other than the dragged one (and, for r_1, r_2; for the tip, the chain) stay put
  if (mode == DragMode::free || (index >= 2 && index <= 4)) {
    for (int k = 1; k <= 5; ++k) {
      if (k != index) {
        EXPECT_EQ(q[k], s.polygon[k]) << what << " point " << k;
      }
    }
  }
  if (r->at_boundary) {
    ++boundaries;
    EXPECT_LT(r->fraction, 1.0) << what;
    // A stop is a fold, where this solution merges with another: the phase Jacobian is singular there.
    // The drag stops within 2^-30 of the move of it, and sigma_min grows like the square root of the
    // distance to a fold: sqrt(2^-30 * 0.3) ~ 2e-5 for the largest moves here, against 5e-4..0.3 (median
    // 3e-2) at the random starting curves. A larger value would be a false stop.
    EXPECT_LT(fold_indicator(r->solution.curve.preimage), 1e-4) << what;
  } else {
    EXPECT_EQ(r->fraction, 1.0) << what;
  }
}

TEST(Drag, InvariantsOverThousandsOfRandomDrags) {
  std::mt19937_64 rng(71);
  std::uniform_int_distribution<int> pick(1, 5);
  int boundaries = 0;
  for (int t = 0; t < 400; ++t) {
    const Start s = random_start(rng);
    const double L = polygon_length(s.polygon);
    for (int d = 0; d < 5; ++d) {
      const int index = pick(rng);
      const DragMode mode = d % 2 ? DragMode::free : DragMode::inextensible;
      const Vec3 target = s.polygon[index] + test::log_uniform(rng, 1e-4, 0.3) * L * test::random_unit(rng);
      check_drag(s, index, target, mode, boundaries, "start " + std::to_string(t) + " drag " + std::to_string(d) +
                                                         " index " + std::to_string(index));
    }
  }
  EXPECT_GT(boundaries, 0);  // some drags do leave the realizable set
}

// No branch jumps: a 1 mm-scale drag step lands on the same solution as the same move made in ten
// sub-steps (the continuation is path-independent on its branch). A jump to another branch would give a
// different curve. The drag continues for 20 steps or until it stops at the realizable boundary.
TEST(Drag, DragStepsStayOnTheirBranch) {
  std::mt19937_64 rng(72);
  int compared = 0;
  for (int t = 0; t < 60; ++t) {
    const PhCurve c = test::random_curve(rng, 3);
    std::vector<Vec3> poly = gauss_lobatto_polygon(c, 5);
    std::vector<Quat> pre = c.preimage;
    const double L = polygon_length(poly);
    const Vec3 dir = test::random_unit(rng);
    const int index = 2 + t % 3;
    for (int step = 0; step < 20; ++step) {
      const Vec3 goal = poly[index] + 1e-3 * L * dir;
      const DragResult one = drag_gl_point({poly, pre, index, goal, DragMode::inextensible}).value();
      std::vector<Vec3> p = poly;
      std::vector<Quat> q = pre;
      bool all = true;
      for (int sub = 1; sub <= 10 && all; ++sub) {
        const DragResult r = drag_gl_point({p, q, index, poly[index] + (sub / 10.0) * (goal - poly[index]),
                                            DragMode::inextensible}).value();
        all = r.fraction == 1.0;
        p = r.polygon, q = r.solution.curve.preimage;
      }
      if (one.fraction < 1.0 || !all) break;  // the boundary: both stop there
      ++compared;
      double size = 0.0;
      for (const Quat& a : q) size = std::max(size, norm(a));
      EXPECT_LT(preimage_distance(one.solution.curve.preimage, q), 1e-6 * size) << "start " << t << " step " << step;
      poly = one.polygon, pre = one.solution.curve.preimage;
    }
  }
  EXPECT_GT(compared, 500);
}

// The studio's starting pose: a straight arm. With its neighbours fixed (math-spec 4), an interior point
// can only move on the prolate spheroid with foci at them, which for a straight chain degenerates to the
// segment between them: a sideways inextensible drag leaves the arm straight, and exact, and the point
// slides along the segment to the target's projection. (Bending a straight arm is the IKM's job: the
// studio's tip drag.)
TEST(Drag, StraightArmStaysStraightUnderInextensibleInteriorDrags) {
  const GaussLobattoRule& gl = gauss_lobatto_cached(5);
  const double L = 0.33;
  std::vector<Vec3> r{Vec3::Zero()};
  for (int k = 0; k < 5; ++k) r.push_back(r.back() + 0.5 * gl.weights[k] * L * Vec3::UnitZ());
  const GlInverse straight = gl_inverse(r).value();
  ASSERT_TRUE(straight.exact && straight.degenerate);
  for (int index = 2; index <= 4; ++index)
    for (const Vec3& side : {Vec3(1, 0, 0), Vec3(0.6, -0.8, 0.1), Vec3(0, 1, -0.1), Vec3(0.5, 0, 0.5)}) {
      const Vec3 target = r[index] + 0.05 * L * side;
      const DragResult d = drag_gl_point({r, straight.solutions[0].curve.preimage, index, target, DragMode::inextensible}).value();
      EXPECT_NEAR(d.length, L, 1e-12 * L);
      EXPECT_LE(d.solution.residual, 1e-9);
      // on the segment between its neighbours, as near the target's projection as the segment allows
      const double z = std::clamp(target.z(), r[index - 1].z(), r[index + 1].z());
      EXPECT_LT((d.polygon[index] - Vec3(0, 0, z)).norm(), 1e-12 * L) << index;
      for (int i = 0; i <= 20; ++i) EXPECT_LT(point(d.solution.curve, i / 20.0).head<2>().norm(), 1e-12 * L);
    }
}

TEST(Drag, RefusesBadRequests) {
  std::mt19937_64 rng(73);
  const Start s = random_start(rng);
  DragRequest req{s.polygon, s.preimage, 0, Vec3::Zero(), DragMode::free};
  EXPECT_EQ(drag_gl_point(req).error().message(), "index: must be 1 to 5 (r_0 is the clamped base), got 0");
  req.index = 2;
  req.target = Vec3(0, std::nan(""), 0);
  EXPECT_EQ(drag_gl_point(req).error().message(), "target: must be finite, got [0, nan, 0]");
}

}  // namespace
}  // namespace ph

// ---- drag_shape (issue 20): the shape follows the handle ----
namespace ph {
namespace {

PhCurve straight_septic(double L, const Vec3& d) {  // A_j = sqrt(L) S, S i S* = d: speed L, straight along d
  const Quat S = star_sqrt(d.normalized());
  PhCurve c;
  for (int j = 0; j < 4; ++j) c.preimage.push_back(std::sqrt(L) * S);
  return c;
}

double max_cp_distance(const PhCurve& a, const PhCurve& b) {
  const std::vector<Vec3> p = control_points(a), q = control_points(b);
  double m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) m = std::max(m, (p[i] - q[i]).norm());
  return m;
}

// Every interior point of a straight arm moves sideways: the handle reaches the cursor exactly, the
// length stays L and the base clamped, and the arm is bent (its interior points leave the axis).
TEST(DragShape, AStraightArmBendsUnderEveryGlPoint) {
  const double L = 0.33;
  const PhCurve c = straight_septic(L, Vec3::UnitX());
  for (int k = 2; k <= 5; ++k) {
    for (const Vec3& side : {Vec3(0, 1, 0), Vec3(0, 0, -1), Vec3(0, 0.6, 0.8)}) {
      ShapeDragRequest r;
      r.curve = c, r.index = k, r.length = L;
      // 3.3 mm sideways and 0.66 mm back (the tip of a straight arm is as far as it reaches)
      r.target = gauss_lobatto_polygon(c, 5)[k] + 0.01 * L * side - 0.002 * L * Vec3::UnitX();
      const ShapeDragResult d = drag_shape(r).value();
      EXPECT_TRUE(d.reached) << k << ": " << d.reason;
      EXPECT_LT((d.polygon[k] - r.target).norm(), 1e-9 * L) << k;
      EXPECT_NEAR(arc_length(d.curve), L, 1e-12 * L) << k;
      EXPECT_EQ(d.polygon[0], c.origin);
      EXPECT_LT((hodograph(d.curve, 0.0).normalized() - Vec3::UnitX()).norm(), 1e-12) << k;
      // bent: the dragged point is 3.3 mm off the axis (not on the segment between its neighbours)
      EXPECT_GT(std::hypot(d.polygon[k].y(), d.polygon[k].z()), 0.009 * L) << k;
    }
  }
}

// GL point 1 lies on the clamped base ray (r_1 = r_0 + (w_0/2) p'(0)): it slides along it to the
// target's projection, and says so when the target was off the ray.
TEST(DragShape, PointOneSlidesAlongTheBaseRay) {
  const double L = 0.33;
  const PhCurve c = straight_septic(L, Vec3::UnitX());
  ShapeDragRequest r;
  r.curve = c, r.index = 1, r.length = L;
  const Vec3 r1 = gauss_lobatto_polygon(c, 5)[1];
  r.target = r1 + Vec3(0.004, 0.0, 0.0);  // along the ray: reached
  ShapeDragResult d = drag_shape(r).value();
  EXPECT_TRUE(d.reached) << d.reason;
  EXPECT_LT((d.polygon[1] - r.target).norm(), 1e-9 * L);
  r.target = r1 + Vec3(0.004, 0.003, 0.0);  // 3 mm off it: on the ray at the projection, with the reason
  d = drag_shape(r).value();
  EXPECT_FALSE(d.reached);
  EXPECT_FALSE(d.stopped);
  EXPECT_LT((d.polygon[1] - (r1 + Vec3(0.004, 0, 0))).norm(), 1e-9 * L);
  EXPECT_NE(d.reason.find("base ray"), std::string::npos) << d.reason;
  EXPECT_NEAR(d.miss, 0.003, 1e-9 * L);
}

// Continuity: a move made in one call and in 20 calls ends on shapes whose GL point k is the same
// target; a jump to another shape would differ by a finite amount, the same branch by little. And the
// step-by-step shape changes in proportion to the move (no step carries a jump): over 300 seeded drags
// of random spatial septics, the largest control-point change of one 1/20 step is below 4 times the mean
// step (a Lipschitz path: the mean is what a uniform path would take; a jump of a finite fraction of L
// would be one step carrying it all).
TEST(DragShape, ShapesVaryContinuouslyAlongADrag) {
  std::mt19937_64 rng(2001);
  int reached = 0, jumps = 0;
  for (int t = 0; t < 300; ++t) {
    PhCurve c = test::random_curve(rng, 3);
    const double L = arc_length(c);
    const Vec3 d = hodograph(c, 0.0).normalized();
    const int k = 2 + t % 4;  // point 1 slides on the base ray (above)
    const Vec3 from = gauss_lobatto_polygon(c, 5)[k], to = from + 0.03 * L * test::random_unit(rng);
    std::vector<double> step;
    PhCurve cur = c;
    bool all = true;
    for (int i = 1; i <= 20; ++i) {
      ShapeDragRequest r;
      r.curve = cur, r.base_direction = d, r.index = k, r.length = L, r.target = from + (i / 20.0) * (to - from);
      const ShapeDragResult x = drag_shape(r).value();
      all = all && x.reached;
      step.push_back(max_cp_distance(x.curve, cur));
      cur = x.curve;
    }
    if (!all) continue;
    ++reached;
    double mean = 0.0, mx = 0.0;
    for (double v : step) mean += v / step.size(), mx = std::max(mx, v);
    if (mx > 4.0 * mean) ++jumps;
  }
  EXPECT_EQ(jumps, 0);
  EXPECT_GE(reached, 290);  // 3 % L moves are reachable almost always
  std::cout << "[ continuity ] " << reached << " of 300 drags reached their target in 20 steps, " << jumps << " jumps\n";
}

// A planar fit is planar: zero out-of-plane coordinates and torsion (round-off), and it reproduces the
// GL polygon of a planar septic it was made from.
TEST(DragShape, PlanarFitIsThePlanarBranch) {
  std::mt19937_64 rng(2002);
  for (int t = 0; t < 50; ++t) {
    PhCurve c;  // a random planar septic in the xy-plane: preimage in span(1, k)
    std::uniform_real_distribution<double> u(-1, 1);
    for (int j = 0; j < 4; ++j) c.preimage.push_back(Quat{1.0 + 0.3 * u(rng), 0, 0, 0.3 * u(rng)});
    const double L = arc_length(c);
    const Vec3 d = hodograph(c, 0.0).normalized();
    const std::vector<Vec3> poly = gauss_lobatto_polygon(c, 5);
    const PhCurve f = planar_septic_fit(poly, d, Vec3::UnitZ(), L).value();
    const std::vector<Vec3> q = gauss_lobatto_polygon(f, 5);
    for (int k = 0; k <= 5; ++k) EXPECT_LT((q[k] - poly[k]).norm(), 1e-9 * L) << t << " " << k;
    for (const Vec3& p : control_points(f)) EXPECT_LT(std::abs(p.z()), 1e-14 * L) << t;
    for (int i = 0; i <= 64; ++i) EXPECT_LT(std::abs(torsion(f, i / 64.0)), 1e-6 / L) << t;
    // the planar drag stays planar and follows an in-plane target
    ShapeDragRequest r;
    r.curve = f, r.base_direction = d, r.index = 3, r.length = L, r.plane_normal = Vec3::UnitZ();
    r.target = q[3] + Vec3(0.0, 0.02 * L, 0.05 * L);  // its out-of-plane part is dropped
    const ShapeDragResult x = drag_shape(r).value();
    EXPECT_TRUE(x.reached) << x.reason;
    EXPECT_LT((x.polygon[3] - (q[3] + Vec3(0.0, 0.02 * L, 0.0))).norm(), 1e-9 * L);
    for (const Vec3& p : control_points(x.curve)) EXPECT_LT(std::abs(p.z()), 1e-14 * L) << t;
  }
}

// Out of reach: the tip 1.2 L from the base stops with a reason naming the distance; turning the tip's
// direction keeps the tip point.
TEST(DragShape, StopsWithAReasonAndTurnsTheTip) {
  const double L = 0.1;
  const PhCurve c = straight_septic(L, Vec3::UnitX());
  ShapeDragRequest r;
  r.curve = c, r.index = 5, r.length = L, r.target = Vec3(1.2 * L, 0.0, 0.0);
  const ShapeDragResult far = drag_shape(r).value();
  EXPECT_FALSE(far.reached);
  EXPECT_TRUE(far.stopped);
  EXPECT_NE(far.reason.find("out of reach"), std::string::npos) << far.reason;
  // bent first, then the tip turned by 0.3 rad about z with the tip held
  r.target = Vec3(0.9 * L, 0.3 * L, 0.0);
  const ShapeDragResult bent = drag_shape(r).value();
  ASSERT_TRUE(bent.reached) << bent.reason;
  const Vec3 t0 = hodograph(bent.curve, 1.0).normalized();
  const Vec3 D = Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * t0;
  ShapeDragRequest turn;
  turn.curve = bent.curve, turn.index = 5, turn.length = L, turn.target = bent.polygon[5], turn.tip_direction = D;
  const ShapeDragResult x = drag_shape(turn).value();
  EXPECT_TRUE(x.reached) << x.reason;
  EXPECT_LT((hodograph(x.curve, 1.0).normalized() - D).norm(), 1e-8);
  EXPECT_LT((x.polygon[5] - bent.polygon[5]).norm(), 1e-9 * L);
  // refusals name the field
  ShapeDragRequest bad = r;
  bad.index = 0;
  EXPECT_EQ(drag_shape(bad).error().message().substr(0, 5), "index");
  bad = r, bad.target = Vec3(std::nan(""), 0, 0);
  EXPECT_EQ(drag_shape(bad).error().message().substr(0, 6), "target");
}

// Refusals name the field, the value (%g: 1e-20 is not "0.000000") and the reason; a plane normal that
// is not finite, zero, or along the base direction is refused by the drag and by the planar fit.
TEST(DragShape, RefusesBadLengthDirectionsAndPlaneNormals) {
  const double L = 0.1;
  ShapeDragRequest r;
  r.curve = straight_septic(L, Vec3::UnitX()), r.index = 3, r.length = L, r.target = Vec3(0.5 * L, 0.1 * L, 0.0);
  ASSERT_TRUE(drag_shape(r).ok());
  const auto refused = [&](ShapeDragRequest b) { return drag_shape(b).error().message(); };
  ShapeDragRequest b = r;
  b.length = -1e-20;
  EXPECT_EQ(refused(b), "length: must be positive, got -1e-20");  // %g, not std::to_string's "-0.000000"
  b.length = -0.1;
  EXPECT_EQ(refused(b), "length: must be positive, got -0.1");
  b.length = 0.0;
  EXPECT_EQ(refused(b), "length: must be positive, got 0");
  b = r, b.base_direction = Vec3::Zero();
  EXPECT_EQ(refused(b), "base_direction: must be a nonzero vector, got [0, 0, 0]");
  b = r, b.index = 5, b.tip_direction = Vec3::Zero();
  EXPECT_EQ(refused(b), "tip_direction: must be a nonzero vector, got [0, 0, 0]");
  b = r, b.index = 3, b.tip_direction = Vec3::UnitY();
  EXPECT_EQ(refused(b).substr(0, 6), "index:");
  b = r, b.plane_normal = Vec3::Zero();
  EXPECT_EQ(refused(b), "plane_normal: must be nonzero (a zero vector is no plane), got [0, 0, 0]");
  b = r, b.plane_normal = Vec3(0.0, std::nan(""), 1.0);
  EXPECT_EQ(refused(b), "plane_normal: must be finite, got [0, nan, 1]");
  b = r, b.plane_normal = Vec3(2.0, 0.0, 0.0);  // along the base direction x
  EXPECT_EQ(refused(b), "plane_normal: must not be along the base direction [1, 0, 0] (the plane must contain it), got [2, 0, 0]");
  b = r, b.plane_normal = Vec3(1.0, 1e-6, 0.0);  // nearly along it, but a plane: accepted
  EXPECT_TRUE(drag_shape(b).ok());
  b = r, b.plane_normal = Vec3::UnitZ();
  EXPECT_TRUE(drag_shape(b).ok());
  // the planar fit: the same refusals (a zero normal passed its old test, 0 < 1e-9 * 0 being false)
  const std::vector<Vec3> poly = gauss_lobatto_polygon(r.curve, 5);
  EXPECT_EQ(planar_septic_fit(poly, Vec3::UnitX(), Vec3::Zero(), L).error().message(),
            "plane_normal: must be nonzero (a zero vector is no plane), got [0, 0, 0]");
  EXPECT_EQ(planar_septic_fit(poly, Vec3::UnitX(), Vec3(std::nan(""), 0, 0), L).error().message().substr(0, 26), "plane_normal: must be fini");
  EXPECT_EQ(planar_septic_fit(poly, Vec3::UnitX(), Vec3(-3.0, 0, 0), L).error().message().substr(0, 41), "plane_normal: must not be along the base ");
  EXPECT_EQ(planar_septic_fit(poly, Vec3::UnitX(), Vec3::UnitZ(), -1e-20).error().message(), "length: must be positive, got -1e-20");
  double miss = -1.0;
  ASSERT_TRUE(planar_septic_fit(poly, Vec3::UnitX(), Vec3::UnitZ(), L, &miss).ok());
  EXPECT_GE(miss, 0.0);
  EXPECT_LT(miss, 1e-9 * L);  // a straight arm is planar: fitted exactly
}

// The tip's reach, both sides: 0.999 L from the base is reached (a bent arm of length L gets there);
// beyond L is out of reach. `reached` is miss <= 1e-6 L: a straight arm (the nearest shape to a target
// past its tip on its axis) misses by exactly the overshoot, reached at 0.5e-6 L past, not at 2e-6 L.
TEST(DragShape, ReachAndReachedThresholdsBothSides) {
  const double L = 0.1;
  ShapeDragRequest r;
  r.curve = straight_septic(L, Vec3::UnitX()), r.index = 5, r.length = L, r.max_iterations = 2000;
  r.target = Vec3(0.9 * L, 0.3 * L, 0.0);
  const ShapeDragResult bent = drag_shape(r).value();
  ASSERT_TRUE(bent.reached) << bent.reason;
  r.curve = bent.curve;
  r.target = 0.999 * L * Vec3(std::cos(0.2), std::sin(0.2), 0.0);
  const ShapeDragResult near = drag_shape(r).value();
  EXPECT_TRUE(near.reached) << near.reason;
  EXPECT_LE(near.miss, 1e-6 * L);
  r.target = 1.001 * L * Vec3(std::cos(0.2), std::sin(0.2), 0.0);
  const ShapeDragResult beyond = drag_shape(r).value();
  EXPECT_FALSE(beyond.reached);
  EXPECT_TRUE(beyond.stopped);
  EXPECT_EQ(beyond.reason.rfind("out of reach", 0), 0u) << beyond.reason;
  // reached tolerance, both sides, on the straight arm's axis
  r.curve = straight_septic(L, Vec3::UnitX());
  r.target = Vec3((1.0 + 0.5e-6) * L, 0.0, 0.0);
  const ShapeDragResult in = drag_shape(r).value();
  EXPECT_NEAR(in.miss, 0.5e-6 * L, 1e-9 * L);
  EXPECT_TRUE(in.reached) << in.reason;
  r.target = Vec3((1.0 + 2e-6) * L, 0.0, 0.0);
  const ShapeDragResult out = drag_shape(r).value();
  EXPECT_NEAR(out.miss, 2e-6 * L, 1e-9 * L);
  EXPECT_FALSE(out.reached);
  EXPECT_EQ(out.reason.rfind("out of reach", 0), 0u) << out.reason;
}

}  // namespace
}  // namespace ph
