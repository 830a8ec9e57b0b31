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
// cap's equilibrium.
void BM_GraspStep(benchmark::State& state) {
  ph::gripper::GraspSim sim = ph::gripper::start_grasp(preset("cap45_sphere")).value();
  for (int n = 0; n < 100; ++n) ph::gripper::step_grasp(sim);
  for (auto _ : state) {
    ph::gripper::step_grasp(sim);
    ph::gripper::rewind_grasp(sim, 99);
    benchmark::DoNotOptimize(sim.result.samples.back());
  }
}
BENCHMARK(BM_GraspStep)->Unit(benchmark::kMillisecond);

// Opening a scene: the three goals and approaches (APF [5.18] with the curvature bound).
void BM_GraspStart(benchmark::State& state) {
  const ph::gripper::GraspScene s = preset("cap45_sphere");
  for (auto _ : state) benchmark::DoNotOptimize(ph::gripper::start_grasp(s));
}
BENCHMARK(BM_GraspStart)->Unit(benchmark::kMillisecond);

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
  in.cap = &cap;
  for (auto _ : state) benchmark::DoNotOptimize(ph::gripper::solve_contact(in, f));
}
BENCHMARK(BM_FingerContactCold)->Unit(benchmark::kMicrosecond);

}  // namespace
