// Property tests of the inverse kinematics over 1,000 seeded random problems: chords from 1 mm to
// 2 m, length/chord ratios from 1.001 to 10 (log-uniform), arbitrary tangents (math-spec 3).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/ikm.hpp"
#include "tests/ikm_checks.hpp"
#include "tests/test_util.hpp"

namespace ph {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<IkmProblem> random_problems(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> box(-1.0, 1.0);
  std::vector<IkmProblem> out;
  for (int t = 0; t < count; ++t) {
    const double chord = test::log_uniform(rng, 1e-3, 2.0);
    const double ratio = test::log_uniform(rng, 1.001, 10.0);
    const Vec3 base(box(rng), box(rng), box(rng));
    const Vec3 tip = base + chord * test::random_unit(rng);
    // directions of arbitrary (non-unit) length: the solver normalises them
    out.push_back(test::make_problem(base, test::random_unit(rng) * test::log_uniform(rng, 0.1, 10), tip,
                                     test::random_unit(rng) * test::log_uniform(rng, 0.1, 10), ratio * chord));
  }
  return out;
}

const std::vector<IkmProblem>& problems() {
  static const std::vector<IkmProblem> p = random_problems(1000, 20261213);
  return p;
}

std::string describe(int t) { return "problem " + std::to_string(t); }

// math-spec 2: enough nodes that doubling them changes E by < 1e-8 relative (here on each panel of
// the solver's composite rule), and E agrees with an adaptive quadrature of other settings (24 nodes a
// panel, tolerance 1e-13) to 1e-8.
void expect_energy_converged(const IkmSolution& s, EnergyKind kind, const std::string& what) {
  const std::vector<Vec3> d = hodograph_coefficients(s.curve.preimage);
  CompositeRule doubled = s.branch.rule;
  doubled.nodes *= 2;
  const double e2 = hodograph_energy(d.data(), energy_table(4, doubled), kind);
  EXPECT_NEAR(s.branch.energy, e2, 1e-8 * e2) << what;
  const double ref = adaptive_energy(d.data(), 4, kind, 1e-13, 24, 4096).energy;
  EXPECT_NEAR(s.branch.energy, ref, 1e-8 * ref) << what;
}

TEST(IkmProperties, EveryProblemIsInterpolatedExactly) {
  for (int t = 0; t < static_cast<int>(problems().size()); ++t) {
    const IkmProblem& p = problems()[t];
    const Result<IkmSolution> r = solve_ikm(p);
    ASSERT_TRUE(r.ok()) << describe(t) << ": " << r.error().message();
    test::expect_interpolates(p, *r, describe(t));
    expect_energy_converged(*r, p.energy, describe(t));
  }
}

// Reference optimum, sharing nothing with the solver's search: a 64 x 64 grid over the torus at
// 128 Gauss-Legendre nodes, then a compass (pattern) search from its three best points down to
// steps of 1e-10 rad.
double dense_grid_optimum(const IkmProblem& p) {
  const int g = 64, nodes = 128;
  const auto e = [&](double a, double b) { return ikm_energy(p, a, b, RootSheet::smaller, nodes); };
  struct Pt {
    double e, a, b;
  };
  std::vector<Pt> pts;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) {
      const double a = -kPi + 2 * kPi * i / g, b = -kPi + 2 * kPi * j / g;
      pts.push_back({e(a, b), a, b});
    }
  std::partial_sort(pts.begin(), pts.begin() + 3, pts.end(), [](const Pt& x, const Pt& y) { return x.e < y.e; });
  double best = pts[0].e;
  for (int s = 0; s < 3; ++s) {
    Pt c = pts[s];
    for (double h = 2 * kPi / g; h > 1e-10;) {
      bool moved = false;
      for (const auto& [da, db] : {std::pair{h, 0.0}, {-h, 0.0}, {0.0, h}, {0.0, -h}}) {
        const double v = e(c.a + da, c.b + db);
        if (v < c.e) c = {v, c.a + da, c.b + db}, moved = true;
      }
      if (!moved) h *= 0.5;
    }
    best = std::min(best, c.e);
  }
  return best;
}

TEST(IkmProperties, NoLowerEnergyOnADenseGridWithRefinement) {
  for (int t = 0; t < static_cast<int>(problems().size()); ++t) {
    const IkmProblem& p = problems()[t];
    const Result<IkmSolution> r = solve_ikm(p);
    ASSERT_TRUE(r.ok());
    const double ref = dense_grid_optimum(p);
    EXPECT_LE(r->branch.energy, ref * (1 + 1e-9)) << describe(t);
  }
}

// Rigid motions and scaling: E is invariant under rotation and translation and scales as 1 / k.
TEST(IkmProperties, OptimalEnergyIsInvariantUnderRigidMotionAndScalesInversely) {
  std::mt19937_64 rng(31);
  for (int t = 0; t < 300; ++t) {
    const IkmProblem& p = problems()[t];
    const Quat r = test::random_quat(rng);
    const Eigen::Matrix3d R = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
    const double k = test::log_uniform(rng, 0.1, 10.0);
    const Vec3 shift = test::random_unit(rng);
    IkmProblem q = p;
    q.base = {k * (R * p.base.point) + shift, R * p.base.direction};
    q.tip = {k * (R * p.tip.point) + shift, R * p.tip.direction};
    q.length = k * p.length;
    const Result<IkmSolution> a = solve_ikm(p), b = solve_ikm(q);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NEAR(b->branch.energy * k, a->branch.energy, 1e-8 * a->branch.energy) << describe(t);
  }
}

// The darboux functional spikes near inflections of spatial curves (math-spec 2): its reported optima
// must still be converged integrals, and no worse than the bending optimum measured in darboux.
TEST(IkmProperties, DarbouxOptimaAreConvergedAndBeatTheBendingOptimum) {
  for (int t = 0; t < 200; ++t) {
    IkmProblem p = problems()[t];
    p.energy = EnergyKind::darboux;
    const Result<IkmSolution> d = solve_ikm(p);
    ASSERT_TRUE(d.ok());
    test::expect_interpolates(p, *d, describe(t));
    expect_energy_converged(*d, EnergyKind::darboux, describe(t));
    p.energy = EnergyKind::bending;
    const Result<IkmSolution> b = solve_ikm(p);
    ASSERT_TRUE(b.ok());
    const double bending_in_darboux = energy(b->curve, EnergyKind::darboux);
    EXPECT_LE(d->branch.energy, bending_in_darboux * (1 + 1e-9)) << describe(t);
  }
}

// Arms barely longer than their chord (L / s - 1 from 1e-9 to 1e-3): the speed nearly vanishes near
// the ends and the curvature peaks there; interpolation and converged energies all the same.
TEST(IkmProperties, NearlyStraightArms) {
  std::mt19937_64 rng(77);
  for (int t = 0; t < 200; ++t) {
    IkmProblem p = problems()[t];
    const double s = (p.tip.point - p.base.point).norm();
    p.length = s * (1 + test::log_uniform(rng, 1e-9, 1e-3));
    const Result<IkmSolution> r = solve_ikm(p);
    ASSERT_TRUE(r.ok()) << describe(t) << ": " << r.error().message();
    test::expect_interpolates(p, *r, describe(t));
    expect_energy_converged(*r, p.energy, describe(t));
  }
}

TEST(IkmProperties, ReversedArmHasTheSameOptimalEnergy) {
  for (int t = 0; t < 300; ++t) {
    const IkmProblem& p = problems()[t];
    const IkmProblem q = test::make_problem(p.tip.point, -p.tip.direction, p.base.point, -p.base.direction, p.length);
    const Result<IkmSolution> a = solve_ikm(p), b = solve_ikm(q);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NEAR(b->branch.energy, a->branch.energy, 1e-8 * a->branch.energy) << describe(t);
  }
}

}  // namespace
}  // namespace ph
