// The studio's drag step (issue 20): what a frame of a GL-point drag costs in the model, drag_point
// (core/drag.hpp drag_shape and the derived figures every panel reads: 129 curvature samples, the ghost
// branches' septic inverse, the pressures). The goal: no frame during a drag slower than 50 ms on the
// default presets (docs/studio.md). Each iteration moves the handle 1 mm (a few pixels) and back.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include "core/drag.hpp"
#include "core/gauss_lobatto.hpp"
#include "core/json_io.hpp"
#include "core/scene_json.hpp"
#include "ui/studio_model.hpp"

namespace {

ph::Scene bench_scene(const std::string& name) {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/" + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  return ph::scene_from_json(ph::parse_json_text(ss.str(), name).value()).value();
}

// drag_point on the default preset (three_obstacles) and the others named in the issue: GL point k
// (arg 0) moved 1 mm sideways and back, alternately.
void drag_step(benchmark::State& st, const std::string& scene) {
  ph::ui::Studio s = ph::ui::make_studio(bench_scene(scene));
  const int k = static_cast<int>(st.range(0));
  const ph::Vec3 home = s.doc.shape.polygon[k];
  const ph::Vec3 side = (home - s.doc.shape.polygon[0]).cross(ph::Vec3::UnitZ()).normalized();
  bool out = false;
  for (auto _ : st) {
    out = !out;
    benchmark::DoNotOptimize(ph::ui::drag_point(s, k, home + (out ? 1e-3 : 0.0) * side, ph::ui::DragKind::inextensible));
  }
}
void BM_StudioDragStepThreeObstacles(benchmark::State& st) { drag_step(st, "three_obstacles"); }
void BM_StudioDragStepCbhaTable(benchmark::State& st) { drag_step(st, "cbha_table"); }
void BM_StudioDragStepFingerOne(benchmark::State& st) { drag_step(st, "finger_one"); }
BENCHMARK(BM_StudioDragStepThreeObstacles)->Arg(3)->Arg(5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StudioDragStepCbhaTable)->Arg(1)->Arg(3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StudioDragStepFingerOne)->Arg(3)->Unit(benchmark::kMicrosecond);

// The solve alone: drag_shape, one 1 mm step of GL point 3 of a straight septic (the first launch's arm).
void BM_DragShapeStraightArm(benchmark::State& st) {
  const double L = 0.33;
  ph::PhCurve c;
  for (int j = 0; j < 4; ++j) c.preimage.push_back(std::sqrt(L) * ph::star_sqrt(ph::Vec3::UnitX()));
  ph::ShapeDragRequest r;
  r.curve = c, r.index = 3, r.length = L;
  r.target = ph::gauss_lobatto_polygon(c, 5)[3] + ph::Vec3(0.0, 1e-3, 0.0);
  for (auto _ : st) benchmark::DoNotOptimize(ph::drag_shape(r));
}
BENCHMARK(BM_DragShapeStraightArm)->Unit(benchmark::kMicrosecond);

}  // namespace
