// One full planner step of the three-obstacle preset (base, backbone of 256 arc steps, ROM), taken
// from the state 100 steps into the run, where the arm is among the obstacles.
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
  for (auto _ : state) {
    ph::PlannerState st = warm;  // the same step every time
    benchmark::DoNotOptimize(ph::plan_step(s, st));
  }
}
BENCHMARK(BM_PlannerStep)->Unit(benchmark::kMicrosecond);

// A whole run of the three-obstacle preset, start to verdict: every step's cost, the steps where the ROM's
// curvature bound is active included (BM_PlannerStep measures one step only). s_per_step: the mean step (printed with an SI prefix, u for us).
void BM_PlanThreeObstaclesRun(benchmark::State& state) {
  const ph::Scene s = three_obstacles();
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
BENCHMARK(BM_PlanThreeObstaclesRun)->Unit(benchmark::kMillisecond);

// A whole generated witness scene (tests/scene_generator.hpp, seed 8: five obstacles, two of them moving),
// start to verdict, with the default (guided) planner: the guide's searches and the approach included.
void BM_PlanScene(benchmark::State& state) {
  const ph::Scene s = ph::test::generate_witness_scene(8).scene;
  int steps = 0;
  for (auto _ : state) {
    ph::PlannerState st = ph::initial_state(s);
    do benchmark::DoNotOptimize(ph::plan_step(s, st));
    while (!ph::plan_done(s, st, s.planner.max_steps));
    steps = st.step;
  }
  state.counters["steps"] = steps;
}
BENCHMARK(BM_PlanScene)->Unit(benchmark::kMillisecond);

}  // namespace
