// Speed goals of the inverse kinematics (issue: cold <= 300 us, warm <= 20 us, median on the 2-core
// development machine). Figures and the machine they were measured on: docs/performance.md.
#include <benchmark/benchmark.h>

#include "core/ikm.hpp"

namespace {

// The CBHA preset of assets/presets/cbha_ikm.json (L = 330 mm, thesis Table 3.2).
ph::IkmProblem cbha_problem() {
  ph::IkmProblem p;
  p.base = {{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}};
  p.tip = {{0.14, 0.0, 0.26}, {1.0, 0.0, 0.2}};
  p.length = 0.33;
  return p;
}

// Full global search over the torus of free angles.
void BM_IkmCold(benchmark::State& state) {
  const ph::IkmProblem p = cbha_problem();
  for (auto _ : state) {
    auto r = ph::solve_ikm(p);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_IkmCold)->Unit(benchmark::kMicrosecond);

// Warm start from the previous solution with the tip moved by 1 mm (alternately +x and -x, so every
// iteration is the same amount of work).
void BM_IkmWarm(benchmark::State& state) {
  ph::IkmProblem p = cbha_problem();
  ph::IkmSolution prev = ph::solve_ikm(p).value();
  double sign = 1.0;
  for (auto _ : state) {
    p.tip.point.x() += sign * 1e-3;
    sign = -sign;
    auto r = ph::solve_ikm_warm(p, prev);
    benchmark::DoNotOptimize(r);
    prev = std::move(r).value();
  }
}
BENCHMARK(BM_IkmWarm)->Unit(benchmark::kMicrosecond);

// One energy evaluation of the search (16 Gauss-Legendre nodes), the unit of the solver's cost.
void BM_IkmEnergy16(benchmark::State& state) {
  const ph::IkmProblem p = cbha_problem();
  double psi = 0.0;
  for (auto _ : state) {
    psi += 1e-6;
    benchmark::DoNotOptimize(ph::ikm_energy(p, psi, -psi, ph::RootSheet::smaller, 16));
  }
}
BENCHMARK(BM_IkmEnergy16)->Unit(benchmark::kNanosecond);

}  // namespace

// ---- forward kinematics: the septic inverse of a Gauss-Lobatto polygon (goals: cold <= 50 us,
// warm <= 5 us). The polygon is that of a generic spatial septic PH curve of length 0.87 m (the
// example of docs/cli.md).
#include "core/gauss_lobatto.hpp"
#include "core/septic.hpp"

namespace {

std::vector<ph::Vec3> septic_polygon() {
  ph::PhCurve c;
  c.preimage = {{1, 0, 0, 0.2}, {0.9, 0.1, 0, 0}, {1, 0, 0.1, 0}, {0.8, 0, 0, -0.1}};
  return ph::gauss_lobatto_polygon(c, 5);
}

void BM_GlInverseCold(benchmark::State& state) {
  const std::vector<ph::Vec3> r = septic_polygon();
  for (auto _ : state) {
    auto g = ph::gl_inverse(r);
    benchmark::DoNotOptimize(g);
  }
}
BENCHMARK(BM_GlInverseCold)->Unit(benchmark::kMicrosecond);

// Continuation from the previous frame while the middle GL point is dragged by 1 mm (alternately
// back and forth, so every iteration does the same work).
void BM_GlInverseWarm(benchmark::State& state) {
  std::vector<ph::Vec3> r = septic_polygon();
  std::vector<ph::Quat> prev = ph::gl_inverse(r)->solutions.front().curve.preimage;
  double sign = 1.0;
  for (auto _ : state) {
    r[3].x() += sign * 1e-3;
    sign = -sign;
    auto g = ph::gl_inverse_continue(r, prev);
    benchmark::DoNotOptimize(g);
    if (g.ok() && g->solution) prev = g->solution->curve.preimage;
  }
}
BENCHMARK(BM_GlInverseWarm)->Unit(benchmark::kMicrosecond);

}  // namespace
