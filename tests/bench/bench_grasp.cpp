// The gripper of chapter 5 (docs/gripper.md): the Gripper window computes one regulation step per 20 ms
// of its clock, and opens a scene with every finger's approach; both must keep a frame short.
#include <benchmark/benchmark.h>

#include "core/grasp.hpp"
#include "ui/grasp_model.hpp"

namespace {

ph::gripper::GraspScene preset(const std::string& name) {
  return ph::ui::load_grasp_file(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grasps/" + name + ".json").value();
}

// One regulation step of the 45 mm preset in its steady state (after 2 s): the three contacts and the
// cap's equilibrium. `steps` before it: 101 is a plain step; 100 is one of the shape loop's, every 25th
// (0.5 s), which also re-optimises the whole grasp.
void grasp_step(benchmark::State& state, int steps) {
  ph::gripper::GraspSim sim = ph::gripper::start_grasp(preset("cap45_sphere")).value();
  for (int n = 0; n < steps; ++n) ph::gripper::step_grasp(sim);
  for (auto _ : state) {
    ph::gripper::step_grasp(sim);
    ph::gripper::rewind_grasp(sim, static_cast<std::size_t>(steps - 1));
    benchmark::DoNotOptimize(sim.result.samples.back());
  }
}
void BM_GraspStep(benchmark::State& state) { grasp_step(state, 101); }
BENCHMARK(BM_GraspStep)->Unit(benchmark::kMillisecond);
void BM_GraspShapeLoopStep(benchmark::State& state) { grasp_step(state, 100); }
BENCHMARK(BM_GraspShapeLoopStep)->Unit(benchmark::kMillisecond);

// Opening a scene: the three goals and approaches (APF [5.18] with the curvature bound).
void BM_GraspStart(benchmark::State& state) {
  const ph::gripper::GraspScene s = preset("cap45_sphere");
  for (auto _ : state) benchmark::DoNotOptimize(ph::gripper::start_grasp(s));
}
BENCHMARK(BM_GraspStart)->Unit(benchmark::kMillisecond);

// The whole grasp's optimal pressures (docs/gripper.md, "The optimal pressures"): every finger's pressures
// and the cap's shift, from the equivalent-curvature pressures moved to the set point.
void BM_GraspOptimum(benchmark::State& state) {
  const ph::gripper::GraspScene s = preset("cap45_sphere");
  ph::gripper::GraspScene thesis = s;
  thesis.control.mode = ph::gripper::ControlMode::thesis;  // the goals alone
  const ph::gripper::GraspSim sim = ph::gripper::start_grasp(thesis).value();
  std::vector<const ph::gripper::FingerGoal*> goals;
  for (const ph::gripper::FingerResult& f : sim.result.fingers) goals.push_back(&f.goal);
  for (auto _ : state) benchmark::DoNotOptimize(ph::gripper::optimal_grasp(s, sim.cap, goals));
}
BENCHMARK(BM_GraspOptimum)->Unit(benchmark::kMillisecond);

// A whole `phstudio grasp` of a preset (0: the 45 mm sphere, 1: the 60 mm one, the slowest): start, 8 s
// of regulation (the shape loop included), the verdict and the rated load in 8 directions, on 1 or 2
// threads (the CLI uses the machine's cores for the rated load's directions).
void BM_GraspWhole(benchmark::State& state) {
  const ph::gripper::GraspScene s = preset(state.range(0) == 0 ? "cap45_sphere" : "cap60_sphere");
  for (auto _ : state) benchmark::DoNotOptimize(ph::gripper::simulate_grasp(s, static_cast<int>(state.range(1))));
}
BENCHMARK(BM_GraspWhole)->ArgNames({"preset", "threads"})->Args({0, 1})->Args({0, 2})->Args({1, 1})->Args({1, 2})->Unit(benchmark::kMillisecond)->Iterations(3);

// One finger against the cap from the free shape (no warm start).
void BM_FingerContactCold(benchmark::State& state) {
  const ph::gripper::GraspScene s = preset("cap45_sphere");
  const ph::gripper::CapProfile cap = ph::gripper::cap_profile(s.cap).value();
  const ph::gripper::FingerSpec& f = s.gripper.fingers[0];
  const ph::gripper::FingerGoal goal = ph::gripper::finger_goal(cap, f.segments, f.thickness).value();
  ph::gripper::ContactInput in;
  in.segments = f.segments;
  in.segments[0].chambers[0].pressure = 40000, in.segments[1].chambers[0].pressure = 60000;
  in.base_u = goal.base_u;
  in.cap = &cap;  // cap_profile's, indexed
  for (auto _ : state) benchmark::DoNotOptimize(ph::gripper::solve_contact(in, f));
}
BENCHMARK(BM_FingerContactCold)->Unit(benchmark::kMicrosecond);

}  // namespace
