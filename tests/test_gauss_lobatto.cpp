// Gauss-Lobatto rules against published tables and the GL polygon's properties (math-spec 4, [3.30-3.35]).
#include <gtest/gtest.h>

#include <cmath>

#include "core/gauss_lobatto.hpp"
#include "tests/test_util.hpp"

namespace ph {
namespace {

// Abramowitz & Stegun 25.4.32 and the closed forms in Quarteroni et al. (nodes on [-1, 1]).
void expect_rule(int m, const std::vector<double>& x, const std::vector<double>& w) {
  const GaussLobattoRule r = gauss_lobatto(m);
  ASSERT_EQ(r.nodes.size(), static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    EXPECT_NEAR(r.nodes[k], x[k], 1e-15) << "m " << m << " node " << k;
    EXPECT_NEAR(r.weights[k], w[k], 1e-15) << "m " << m << " weight " << k;
  }
}

TEST(GaussLobatto, MatchesPublishedTablesForTwoToSevenNodes) {
  expect_rule(2, {-1, 1}, {1, 1});
  expect_rule(3, {-1, 0, 1}, {1.0 / 3, 4.0 / 3, 1.0 / 3});
  const double a4 = std::sqrt(0.2);
  expect_rule(4, {-1, -a4, a4, 1}, {1.0 / 6, 5.0 / 6, 5.0 / 6, 1.0 / 6});
  const double a5 = std::sqrt(3.0 / 7);  // math-spec 4 (Table 3.1's stray sqrt(1/5) removed)
  expect_rule(5, {-1, -a5, 0, a5, 1}, {0.1, 49.0 / 90, 32.0 / 45, 49.0 / 90, 0.1});
  const double s7 = std::sqrt(7.0);
  const double i6 = std::sqrt(1.0 / 3 - 2 * s7 / 21), o6 = std::sqrt(1.0 / 3 + 2 * s7 / 21);
  expect_rule(6, {-1, -o6, -i6, i6, o6, 1},
              {1.0 / 15, (14 - s7) / 30, (14 + s7) / 30, (14 + s7) / 30, (14 - s7) / 30, 1.0 / 15});
  const double q = std::sqrt(5.0 / 3), s15 = std::sqrt(15.0);
  const double i7 = std::sqrt(5.0 / 11 - 2.0 / 11 * q), o7 = std::sqrt(5.0 / 11 + 2.0 / 11 * q);
  expect_rule(7, {-1, -o7, -i7, 0, i7, o7, 1},
              {1.0 / 21, (124 - 7 * s15) / 350, (124 + 7 * s15) / 350, 256.0 / 525, (124 + 7 * s15) / 350,
               (124 - 7 * s15) / 350, 1.0 / 21});
}

TEST(GaussLobatto, IsExactToDegreeTwoMMinusThree) {
  for (int m = 2; m <= 12; ++m) {
    const GaussLobattoRule r = gauss_lobatto(m);
    for (int deg = 0; deg <= 2 * m - 3; ++deg) {
      double s = 0.0;
      for (int k = 0; k < m; ++k) s += r.weights[k] * std::pow(r.nodes[k], deg);
      EXPECT_NEAR(s, deg % 2 ? 0.0 : 2.0 / (deg + 1), 1e-14) << "m " << m << " degree " << deg;
    }
  }
}

// [Prop. 3.3.1-3.3.3]: for degree 2n + 1 and m >= n + 2 the polygon interpolates both ends, its end
// edges follow the end tangents and its length is the arc length.
TEST(GaussLobatto, PolygonOfAPhCurveIsRectifying) {
  std::mt19937_64 rng(51);
  for (int n = 1; n <= 4; ++n)
    for (int m = n + 2; m <= n + 4; ++m)
      for (int t = 0; t < 20; ++t) {
        const PhCurve c = test::random_curve(rng, n);
        const std::vector<Vec3> r = gauss_lobatto_polygon(c, m);
        ASSERT_EQ(r.size(), static_cast<std::size_t>(m + 1));
        const double L = arc_length(c);
        EXPECT_LT((r[0] - point(c, 0.0)).norm(), 1e-15);
        EXPECT_LT((r[m] - point(c, 1.0)).norm(), 1e-13 * (1 + L)) << "n " << n << " m " << m;
        EXPECT_NEAR(polygon_length(r), L, 1e-13 * L) << "n " << n << " m " << m;
        EXPECT_LT(((r[1] - r[0]).normalized() - hodograph(c, 0.0).normalized()).norm(), 1e-12);
        EXPECT_LT(((r[m] - r[m - 1]).normalized() - hodograph(c, 1.0).normalized()).norm(), 1e-12);
      }
}

// With too few nodes (m = n + 1 < n + 2) the rule is not exact for the speed and the polygon is not
// rectifying: the properties above are real constraints, not identities.
TEST(GaussLobatto, TooFewNodesAreNotRectifying) {
  std::mt19937_64 rng(52);
  const PhCurve c = test::random_curve(rng, 3);
  const std::vector<Vec3> r = gauss_lobatto_polygon(c, 4);
  EXPECT_GT(std::abs(polygon_length(r) - arc_length(c)), 1e-6);
}

}  // namespace
}  // namespace ph
