// Gauss-Legendre rules against published tables (Abramowitz & Stegun, Table 25.4) and exactness.
#include <gtest/gtest.h>

#include <cmath>

#include "core/quadrature.hpp"

namespace ph {
namespace {

// Nodes on [-1, 1] and weights there, from the table; the rule under test lives on [0, 1].
void expect_table(int n, const std::vector<double>& x, const std::vector<double>& w) {
  const QuadratureRule q = gauss_legendre(n);
  ASSERT_EQ(q.nodes.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(2 * q.nodes[i] - 1, x[i], 1e-15) << "n " << n << " node " << i;
    EXPECT_NEAR(2 * q.weights[i], w[i], 1e-15) << "n " << n << " weight " << i;
  }
}

TEST(GaussLegendre, MatchesPublishedTables) {
  expect_table(1, {0.0}, {2.0});
  expect_table(2, {-1 / std::sqrt(3.0), 1 / std::sqrt(3.0)}, {1.0, 1.0});
  expect_table(3, {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, {5.0 / 9, 8.0 / 9, 5.0 / 9});
  expect_table(5,
               {-0.906179845938663992797627, -0.538469310105683091036314, 0.0, 0.538469310105683091036314,
                0.906179845938663992797627},
               {0.236926885056189087514264, 0.478628670499366468041292, 0.568888888888888888888889,
                0.478628670499366468041292, 0.236926885056189087514264});
}

TEST(GaussLegendre, IsExactToDegreeTwoNMinusOne) {
  for (int n : {1, 2, 4, 7, 16, 33, 96}) {
    const QuadratureRule q = gauss_legendre(n);
    for (int deg = 0; deg <= 2 * n - 1 && deg <= 60; ++deg) {
      double s = 0.0;
      for (int i = 0; i < n; ++i) s += q.weights[i] * std::pow(q.nodes[i], deg);
      EXPECT_NEAR(s, 1.0 / (deg + 1), 1e-14) << "n " << n << " degree " << deg;
    }
    // and not exact beyond: t^(2n) is integrated with a non-zero error
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += q.weights[i] * std::pow(q.nodes[i], 2 * n);
    if (n <= 7) {
      EXPECT_GT(std::abs(s - 1.0 / (2 * n + 1)), 1e-12) << "n " << n;
    }
  }
}

TEST(GaussLegendre, CachedRuleIsTheSameRule) {
  const QuadratureRule& a = gauss_legendre_cached(24);
  const QuadratureRule b = gauss_legendre(24);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.weights, b.weights);
}

}  // namespace
}  // namespace ph
