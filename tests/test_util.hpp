#pragma once
// Helpers shared by the tests: seeded random inputs (deterministic) and comparisons.
#include <cmath>
#include <random>

#include "core/ph_curve.hpp"
#include "core/quaternion.hpp"

namespace ph::test {

inline Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  for (;;) {
    const Vec3 v(n01(rng), n01(rng), n01(rng));
    if (v.norm() > 1e-3) return v.normalized();
  }
}

inline Quat random_quat(std::mt19937_64& rng, double scale = 1.0) {
  std::normal_distribution<double> n01;
  return {scale * n01(rng), scale * n01(rng), scale * n01(rng), scale * n01(rng)};
}

inline double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  return std::exp(u(rng));
}

inline double quat_distance(const Quat& a, const Quat& b) { return norm(a - b); }

// A PH curve with a random origin and preimage of degree n (normal coefficients).
inline PhCurve random_curve(std::mt19937_64& rng, int n) {
  PhCurve c;
  c.origin = random_unit(rng);
  for (int j = 0; j <= n; ++j) c.preimage.push_back(random_quat(rng));
  return c;
}

}  // namespace ph::test
