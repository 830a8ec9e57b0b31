// The studio's timeline (issue 21): what a scrub costs (one plan_step from the state before the step,
// for its backbone, then the derived figures) and what one new step costs in the studio (the step, the
// derived figures, the inverse pressures, the kept sample), on the three-obstacle preset's whole run.
#include <benchmark/benchmark.h>

#include <fstream>
#include <random>
#include <sstream>

#include "core/scene_json.hpp"
#include "ui/studio_model.hpp"

namespace {

ph::Scene preset() {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json");
  std::stringstream ss;
  ss << f.rdbuf();
  return ph::scene_from_json(ph::parse_json_text(ss.str(), "preset").value()).value();
}

void BM_TimelineScrub(benchmark::State& state) {
  ph::ui::Studio s = ph::ui::make_studio(preset());
  s.run.playing = true;
  while (s.run.playing) ph::ui::planner_step(s);
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> step(0, ph::ui::timeline_size(s) - 1);
  for (auto _ : state) ph::ui::scrub_to(s, step(rng));
}
BENCHMARK(BM_TimelineScrub)->Unit(benchmark::kMicrosecond);

void BM_StudioPlannerStep(benchmark::State& state) {
  const ph::Scene sc = preset();
  ph::ui::Studio warm = ph::ui::make_studio(sc);
  for (int k = 0; k < 100; ++k) ph::ui::planner_step(warm);
  for (auto _ : state) {  // ten new steps (100-109) an iteration, the time per step
    state.PauseTiming();
    ph::ui::Studio s = warm;
    state.ResumeTiming();
    for (int k = 0; k < 10; ++k) ph::ui::planner_step(s);
  }
  state.SetItemsProcessed(state.iterations() * 10);
}
BENCHMARK(BM_StudioPlannerStep)->Unit(benchmark::kMicrosecond);

}  // namespace
