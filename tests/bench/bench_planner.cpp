// One full planner step of the three-obstacle preset (base, backbone of 256 arc steps, ROM), taken
// from the state 100 steps into the run, where the arm is among the obstacles.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include "core/planner.hpp"
#include "core/rod.hpp"
#include "core/scene_json.hpp"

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

}  // namespace

namespace {

// The planar rod of a two-phalange finger (57 + 63 mm, EI = 1e-4 N m^2), both chambers pressurized, a
// tip load of state.range(0) grams: one full shooting solve (200 RK4 steps per segment). 10 g gives
// P L^2 / EI ~ 1.4, a strongly bent finger; 50 g ~ 7, far beyond what such a finger carries.
void BM_RodForwardPlanar(benchmark::State& state) {
  const std::vector<ph::RodSegment> finger{ph::single_chamber_segment(0.057, 1e6, 1e-10, 2e-9, 3e4),
                                          ph::single_chamber_segment(0.063, 1e6, 1e-10, 2e-9, 5e4)};
  ph::RodLoads loads;
  loads.tip_force = ph::Vec3(0, -1e-3 * state.range(0) * 9.81, 0);
  for (auto _ : state) benchmark::DoNotOptimize(ph::solve_planar_rod(finger, loads));
}
BENCHMARK(BM_RodForwardPlanar)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);

}  // namespace
