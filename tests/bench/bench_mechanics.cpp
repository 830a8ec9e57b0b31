// The mechanics of math-spec 6: forward rods and inverse pressures (issue 5's speed goals:
// BM_RodForwardPlanar <= 100 us, BM_RodForwardSpatial <= 1 ms, BM_InversePressures <= 10 us).
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/eb_inverse.hpp"
#include "core/ikm.hpp"
#include "core/rod.hpp"
#include "core/rod_json.hpp"

namespace {

std::vector<ph::RodSegment> preset(const std::string& name) {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/actuators/" + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  return ph::segments_from_json(ph::parse_json_text(ss.str(), name).value().at("segments")).value();
}

// The planar rod of a two-phalange finger (57 + 63 mm, EI = 1e-4 N m^2), both chambers pressurized, a
// tip load of state.range(0) grams: one full shooting solve (200 RK4 steps per segment). 2 g gives
// (P L^2 / EI ~ 2.8: one Newton solve from the unloaded shape); 10 g ~ 14 and 25 g ~ 35 take the load
// continuation that keeps the stable branch (docs/mechanics.md).
void BM_RodForwardPlanar(benchmark::State& state) {
  const std::vector<ph::RodSegment> finger{ph::single_chamber_segment(0.057, 1e6, 1e-10, 2e-9, 3e4),
                                          ph::single_chamber_segment(0.063, 1e6, 1e-10, 2e-9, 5e4)};
  ph::RodLoads loads;
  loads.tip_force = ph::Vec3(0, -1e-3 * state.range(0) * 9.81, 0);
  for (auto _ : state) benchmark::DoNotOptimize(ph::solve_planar_rod(finger, loads));
}
BENCHMARK(BM_RodForwardPlanar)->Arg(2)->Arg(10)->Arg(25)->Unit(benchmark::kMicrosecond);


// The CBHA preset (two sections of three chambers, its example pressures), its own weight and a 200 g
// tip mass, standing on a table (gravity along -x): one spatial shooting solve, 200 RK4 steps per
// section with the 3 x 3 variational equations.
void BM_RodForwardSpatial(benchmark::State& state) {
  const std::vector<ph::RodSegment> cbha = preset("cbha");
  ph::RodLoads loads;
  loads.line_density = 3.0909;
  loads.gravity = ph::Vec3(-9.81, 0, 0);
  loads.tip_force = 0.2 * loads.gravity;
  for (auto _ : state) benchmark::DoNotOptimize(ph::solve_spatial_rod(cbha, loads));
}
BENCHMARK(BM_RodForwardSpatial)->Unit(benchmark::kMicrosecond);

ph::IkmSolution shape(const ph::Vec3& tip, const ph::Vec3& dir, double L) {
  ph::IkmProblem p;
  p.base = {ph::Vec3::Zero(), ph::Vec3::UnitX()};
  p.tip = {tip, dir};
  p.length = L;
  return ph::solve_ikm(p).value();
}

// Pressures of the two-phalange Agilus finger (preset) from a planar PH quintic: equivalent curvatures
// (the tangent's turn per phalange), the closed-form pressures and the reachability checks.
void BM_InversePressures(benchmark::State& state) {
  const std::vector<ph::RodSegment> finger = preset("agilus_finger_2");
  const std::vector<ph::Vec3> P = shape(ph::Vec3(0.09, 0.07, 0), ph::Vec3(0.8, 1, 0), 0.12).control_points;
  for (auto _ : state) benchmark::DoNotOptimize(ph::inverse_pressures(P, finger, {}));
}
BENCHMARK(BM_InversePressures)->Unit(benchmark::kMicrosecond);

// The CBHA's six pressures for a spatial PH shape: sampled equivalent curvature (rotation-minimising
// frame), without loads (state.range(0) = 0), and compensating its weight and a 200 g tip mass by
// Newton on the forward rod's load moment (1).
void BM_InversePressuresCbha(benchmark::State& state) {
  const std::vector<ph::RodSegment> cbha = preset("cbha");
  const std::vector<ph::Vec3> P = shape(ph::Vec3(0.30, 0.09, 0.07), ph::Vec3(0.6, 0.6, 0.5), 0.33).control_points;
  ph::RodLoads loads;
  ph::InverseOptions o;
  if (state.range(0)) {
    loads.line_density = 3.0909;
    loads.gravity = ph::Vec3(-9.81, 0, 0);
    loads.tip_force = 0.2 * loads.gravity;
    o.compensate_load = true;
  }
  for (auto _ : state) benchmark::DoNotOptimize(ph::inverse_pressures(P, cbha, loads, o));
}
BENCHMARK(BM_InversePressuresCbha)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
