#pragma once
// Helpers shared by the tests: seeded random inputs (deterministic) and comparisons.
#include <cmath>
#include <random>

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

}  // namespace ph::test
