#include "core/gauss_lobatto.hpp"

#include <cmath>
#include <map>
#include <mutex>

namespace ph {
namespace {

// P_n(x) and P_n'(x) by Bonnet's recurrence; P_n' from (x^2 - 1) P_n' = n (x P_n - P_{n-1}) for |x| < 1.
void legendre(int n, double x, double& p, double& dp) {
  double p0 = 1.0, p1 = x;
  if (n == 0) {
    p = 1.0, dp = 0.0;
    return;
  }
  for (int k = 2; k <= n; ++k) {
    const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  p = p1;
  dp = n * (x * p1 - p0) / (x * x - 1.0);
}

}  // namespace

GaussLobattoRule gauss_lobatto(int m) {
  GaussLobattoRule r;
  const int n = m - 1;  // interior nodes are the roots of P_n'
  r.nodes.assign(m, 0.0);
  r.weights.assign(m, 0.0);
  r.nodes[0] = -1.0;
  r.nodes[n] = 1.0;
  const double pi = std::acos(-1.0);
  for (int k = 1; k < n; ++k) {
    // Chebyshev-Gauss-Lobatto start, then Newton on q = P_n' with q' = (2x P_n' - n(n+1) P_n) / (1 - x^2)
    double x = -std::cos(pi * k / n);
    for (int it = 0; it < 100; ++it) {
      double p, dp;
      legendre(n, x, p, dp);
      const double d2p = (2.0 * x * dp - n * (n + 1.0) * p) / (1.0 - x * x);
      const double dx = dp / d2p;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    r.nodes[k] = x;
  }
  for (int k = 0; k <= n; ++k) {
    double p, dp;
    legendre(n, r.nodes[k], p, dp);
    if (k == 0 || k == n) p = (k == 0 && n % 2 == 1) ? -1.0 : 1.0;  // P_n(+-1) = (+-1)^n exactly
    r.weights[k] = 2.0 / (m * (m - 1.0) * p * p);
  }
  return r;
}

const GaussLobattoRule& gauss_lobatto_cached(int m) {
  static std::mutex mutex;
  static std::map<int, GaussLobattoRule> cache;  // immutable entries: a pure function's memo
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(m);
  if (it == cache.end()) it = cache.emplace(m, gauss_lobatto(m)).first;
  return it->second;
}

std::vector<Vec3> gauss_lobatto_polygon(const PhCurve& curve, int m) {
  const GaussLobattoRule& gl = gauss_lobatto_cached(m);
  std::vector<Vec3> r{curve.origin};
  r.reserve(m + 1);
  for (int k = 0; k < m; ++k) r.push_back(r.back() + 0.5 * gl.weights[k] * hodograph(curve, 0.5 * (1.0 + gl.nodes[k])));
  return r;
}

double polygon_length(const std::vector<Vec3>& polygon) {
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < polygon.size(); ++k) s += (polygon[k + 1] - polygon[k]).norm();
  return s;
}

}  // namespace ph
