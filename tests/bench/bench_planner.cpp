// Planner steps of the three-obstacle preset (default planner: guide, base, backbone of 256 arc steps,
// ROM), taken from the state 100 steps into the run, where the arm is among the obstacles.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include "core/planner.hpp"
#include "core/scene_json.hpp"
#include "tests/scene_generator.hpp"

namespace {

ph::Scene three_obstacles() {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json");
  std::stringstream ss;
  ss << f.rdbuf();
  return ph::scene_from_json(ph::parse_json_text(ss.str(), "preset").value()).value();
}

void BM_PlannerStep(benchmark::State& state) {
  const ph::Scene s = three_obstacles();
  ph::PlannerState warm = ph::initial_state(s);
  for (int i = 0; i < 100; ++i) ph::plan_step(s, warm);
  // Ten consecutive steps (100-109) each iteration, the time per step. A still scene keeps the route it
  // found at step 0, so none of these searches (BM_PlanScene has a moving scene's searches).
  for (auto _ : state) {
    ph::PlannerState st = warm;
    for (int k = 0; k < 10; ++k) benchmark::DoNotOptimize(ph::plan_step(s, st));
  }
  state.SetItemsProcessed(10 * state.iterations());
  state.counters["s_per_step"] = benchmark::Counter(10, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PlannerStep)->Unit(benchmark::kMicrosecond);

// Runs the scene from start to verdict every iteration; counts its steps (and the mean step's time).
void run_to_verdict(benchmark::State& state, const ph::Scene& s) {
  int steps = 0;
  for (auto _ : state) {
    ph::PlannerState st = ph::initial_state(s);
    do benchmark::DoNotOptimize(ph::plan_step(s, st));
    while (!ph::plan_done(s, st, s.planner.max_steps));
    steps = st.step;
  }
  state.counters["steps"] = steps;
  state.counters["s_per_step"] = benchmark::Counter(steps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// A whole run of the three-obstacle preset, start to verdict: every step's cost, the steps where the ROM's
// curvature bound is active included. s_per_step: the mean step (printed with an SI prefix, u for us).
void BM_PlanThreeObstaclesRun(benchmark::State& state) { run_to_verdict(state, three_obstacles()); }
BENCHMARK(BM_PlanThreeObstaclesRun)->Unit(benchmark::kMillisecond);

// A whole generated witness scene (tests/scene_generator.hpp, seed 8: five obstacles, two of them moving),
// start to verdict, with the default (guided) planner: the guide's searches and the approach included.
void BM_PlanScene(benchmark::State& state) { run_to_verdict(state, ph::test::generate_witness_scene(8).scene); }
BENCHMARK(BM_PlanScene)->Unit(benchmark::kMillisecond);

}  // namespace
