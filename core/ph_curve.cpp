#include "core/ph_curve.hpp"

#include <cmath>
#include <limits>

#include "core/bernstein.hpp"
#include "core/quadrature.hpp"

namespace ph {

std::vector<Vec3> hodograph_coefficients(const std::vector<Quat>& a) {
  const int n = static_cast<int>(a.size()) - 1;
  std::vector<Vec3> d(2 * n + 1, Vec3::Zero());
  for (int k = 0; k <= 2 * n; ++k) {
    const double ck = binomial(2 * n, k);
    for (int j = std::max(0, k - n); j <= std::min(n, k); ++j)
      d[k] += (binomial(n, j) * binomial(n, k - j) / ck) * i_sandwich(a[j], a[k - j]);
  }
  return d;
}

std::vector<double> speed_coefficients(const std::vector<Quat>& a) {
  const int n = static_cast<int>(a.size()) - 1;
  std::vector<double> s(2 * n + 1, 0.0);
  for (int k = 0; k <= 2 * n; ++k) {
    const double ck = binomial(2 * n, k);
    for (int j = std::max(0, k - n); j <= std::min(n, k); ++j)
      s[k] += (binomial(n, j) * binomial(n, k - j) / ck) * dot(a[j], a[k - j]);
  }
  return s;
}

std::vector<Vec3> control_points(const PhCurve& c) {
  const std::vector<Vec3> d = hodograph_coefficients(c.preimage);
  const double inv = 1.0 / static_cast<double>(d.size());
  std::vector<Vec3> p{c.origin};
  p.reserve(d.size() + 1);
  for (const Vec3& dk : d) p.push_back(p.back() + inv * dk);
  return p;
}

double arc_length(const PhCurve& c) {
  const std::vector<double> s = speed_coefficients(c.preimage);
  double sum = 0.0;
  for (double sk : s) sum += sk;
  return sum / static_cast<double>(s.size());
}

Quat preimage_at(const PhCurve& c, double xi) { return de_casteljau(c.preimage, xi); }

Vec3 point(const PhCurve& c, double xi) { return de_casteljau(control_points(c), xi); }

Vec3 hodograph(const PhCurve& c, double xi) {
  const Quat a = preimage_at(c, xi);
  return i_sandwich(a, a);
}

double parametric_speed(const PhCurve& c, double xi) { return norm2(preimage_at(c, xi)); }

Derivatives derivatives(const PhCurve& c, double xi) {
  const std::vector<Quat> a1 = bernstein_derivative(c.preimage);
  const std::vector<Quat> a2 = bernstein_derivative(a1);
  const Quat a = preimage_at(c, xi);
  const Quat da = a1.empty() ? Quat{} : de_casteljau(a1, xi);
  const Quat dda = a2.empty() ? Quat{} : de_casteljau(a2, xi);
  // [3.27]
  return {i_sandwich(a, a), 2.0 * star(da, a), 2.0 * star(dda, a) + 2.0 * i_sandwich(da, da)};
}

double curvature(const Derivatives& d) {
  const double s = d.d1.norm();
  const double cr = d.d1.cross(d.d2).norm();
  if (s == 0.0) return std::numeric_limits<double>::infinity();  // a singular point (A = 0)
  return cr / (s * s * s);
}

double torsion(const Derivatives& d) {
  const Vec3 b = d.d1.cross(d.d2);
  const double b2 = b.squaredNorm();
  if (!(std::sqrt(b2) > 1e-12 * d.d1.norm() * d.d2.norm())) return 0.0;
  return b.dot(d.d3) / b2;
}

double curvature(const PhCurve& c, double xi) { return curvature(derivatives(c, xi)); }
double torsion(const PhCurve& c, double xi) { return torsion(derivatives(c, xi)); }

double energy(const PhCurve& c, EnergyKind kind, int nodes) {
  const QuadratureRule& q = gauss_legendre_cached(nodes);
  double e = 0.0;
  for (int i = 0; i < nodes; ++i) {
    const Derivatives d = derivatives(c, q.nodes[i]);
    const double k = curvature(d);
    double w = k * k;
    if (kind == EnergyKind::darboux) {
      const double t = torsion(d);
      w += t * t;
    }
    e += q.weights[i] * w * d.d1.norm();
  }
  if (!std::isfinite(e)) return std::numeric_limits<double>::infinity();
  return 0.5 * e;
}

const char* energy_name(EnergyKind kind) { return kind == EnergyKind::darboux ? "darboux" : "bending"; }

}  // namespace ph
