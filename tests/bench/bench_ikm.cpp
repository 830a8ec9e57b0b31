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
