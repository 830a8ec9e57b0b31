// Quaternion tools (math-spec 1, thesis appendix A).
#include <gtest/gtest.h>

#include "core/quaternion.hpp"
#include "tests/test_util.hpp"

namespace ph {
namespace {

constexpr double kEps = 2.220446049250313e-16;
const Quat I{0, 1, 0, 0}, J{0, 0, 1, 0}, K{0, 0, 0, 1}, One{1, 0, 0, 0};

TEST(Quaternion, BasisFollowsHamiltonsRules) {
  const auto expect_eq = [](const Quat& a, const Quat& b) { EXPECT_EQ(test::quat_distance(a, b), 0.0); };
  expect_eq(I * J, K);
  expect_eq(J * K, I);
  expect_eq(K * I, J);
  expect_eq(J * I, -K);
  expect_eq(I * I, -One);
  expect_eq(I * J * K, -One);
}

TEST(Quaternion, NormIsMultiplicativeAndConjugateReverses) {
  std::mt19937_64 rng(1);
  for (int t = 0; t < 200; ++t) {
    const Quat a = test::random_quat(rng), b = test::random_quat(rng);
    EXPECT_NEAR(norm(a * b), norm(a) * norm(b), 8 * kEps * norm(a) * norm(b));
    EXPECT_LT(test::quat_distance(conj(a * b), conj(b) * conj(a)), 8 * kEps * norm(a) * norm(b));
  }
}

TEST(Quaternion, ISandwichIsPureWithNormSquared) {  // [A.3, A.5]
  std::mt19937_64 rng(2);
  for (int t = 0; t < 200; ++t) {
    const Quat a = test::random_quat(rng), b = test::random_quat(rng);
    const Quat full = a * I * conj(a);
    EXPECT_NEAR(full.w, 0.0, 8 * kEps * norm2(a));
    EXPECT_NEAR(i_sandwich(a, a).norm(), norm2(a), 8 * kEps * norm2(a));
    // i_sandwich is the vector part of the full product A i B*.
    const Quat ab = a * I * conj(b);
    EXPECT_LT((i_sandwich(a, b) - vec(ab)).norm(), 8 * kEps * norm(a) * norm(b));
  }
}

TEST(Quaternion, SymmetricProductMatchesDefinition) {  // [A.6]
  std::mt19937_64 rng(3);
  for (int t = 0; t < 200; ++t) {
    const Quat a = test::random_quat(rng), b = test::random_quat(rng);
    const Quat def = 0.5 * (a * I * conj(b) + b * I * conj(a));
    EXPECT_NEAR(def.w, 0.0, 8 * kEps * norm(a) * norm(b));
    EXPECT_LT((star(a, b) - vec(def)).norm(), 8 * kEps * norm(a) * norm(b));
    EXPECT_LT((star(a, b) - star(b, a)).norm(), 8 * kEps * norm(a) * norm(b));
  }
}

// Every solution of A i A* = c is star_sqrt(c) Q(phi) [A.8-A.10].
void expect_star_root(const Vec3& c) {
  for (double phi : {0.0, 0.7, -2.9}) {
    const Quat a = star_sqrt(c) * phase(phi);
    const Quat back = a * I * conj(a);
    EXPECT_LT((vec(back) - c).norm(), 16 * kEps * c.norm()) << "c = " << c.transpose() << " phi " << phi;
    EXPECT_NEAR(back.w, 0.0, 16 * kEps * c.norm());
  }
}

TEST(Quaternion, StarSqrtSolvesTheHodographEquation) {
  std::mt19937_64 rng(4);
  for (int t = 0; t < 500; ++t) expect_star_root(test::log_uniform(rng, 1e-6, 1e6) * test::random_unit(rng));
  expect_star_root(Vec3(2, 0, 0));   // positive multiple of i
  expect_star_root(Vec3(-3, 0, 0));  // negative multiple of i: sqrt|c| k
  EXPECT_EQ(test::quat_distance(star_sqrt(Vec3(-4, 0, 0)), Quat{0, 0, 0, 2}), 0.0);
}

TEST(Quaternion, StarSqrtIsAccurateNextToTheNegativeIAxis) {
  // (c^ + i) cancels here; a naive |c^ + i| loses every digit of its direction.
  for (double e : {1e-4, 1e-8, 1e-12, 1e-15}) {
    expect_star_root(Vec3(-1, e, 0));
    expect_star_root(Vec3(-1, e, -e));
    expect_star_root(Vec3(-5, 0, 3 * e));
  }
}

TEST(Quaternion, StarSqrtOfZeroIsZero) {
  const Quat a = star_sqrt(Vec3::Zero());
  EXPECT_EQ(norm(a), 0.0);
}

TEST(Quaternion, PhaseIsTheGaugeOfTheHodograph) {
  std::mt19937_64 rng(5);
  for (int t = 0; t < 100; ++t) {
    const Quat a = test::random_quat(rng);
    const double phi = 6.0 * (t / 100.0) - 3.0;
    EXPECT_NEAR(norm(phase(phi)), 1.0, 4 * kEps);
    EXPECT_LT((i_sandwich(a * phase(phi), a * phase(phi)) - i_sandwich(a, a)).norm(), 16 * kEps * norm2(a));
  }
}

}  // namespace
}  // namespace ph
