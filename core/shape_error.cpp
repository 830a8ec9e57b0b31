#include "core/shape_error.hpp"

#include <algorithm>

#include "core/backbone.hpp"

namespace ph {

ShapeError shape_error(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  ShapeError e;
  const std::size_t n = std::min(a.size(), b.size());
  if (n == 0) return e;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = (a[i] - b[i]).norm();
    e.mean += d, e.max = std::max(e.max, d);
  }
  e.mean /= static_cast<double>(n);
  e.tip = (a[n - 1] - b[n - 1]).norm();
  return e;
}

std::vector<Vec3> points_at_arc_lengths(const PhCurve& c, const std::vector<double>& s) {
  std::vector<Vec3> out;
  out.reserve(s.size());
  double xi = 0.0;
  for (double si : s) {
    xi = parameter_at_arc_length(c, si, xi);
    out.push_back(point(c, xi));
  }
  return out;
}

Result<RodPhModel> ph_model_of_rod(const RodSolution& rod) {
  if (rod.points.size() < 2) return Error{"rod", "", "has no backbone"};
  const double L = rod.s.back();
  const Vec3 tip = rod.points.back(), dir = rotate(rod.frames.back(), Vec3::UnitX());
  RodPhModel m;
  IkmProblem p;
  p.base = {Vec3::Zero(), Vec3::UnitX()};
  p.tip = {tip, dir};
  p.length = L;
  if (tip.norm() >= L * (1.0 - 1e-12)) {  // straight to round-off: the segment itself (uniform speed)
    m.straight = true;
    p.length = tip.norm();
    p.base.direction = p.tip.direction = tip.normalized();
  }
  Result<IkmSolution> s = solve_ikm(p);
  if (!s) return Error{"", "", "no length-constrained PH quintic has the rod's tip pose and length (" + s.error().message() + ")"};
  m.control_points = s->control_points;
  m.curve = s->curve;
  std::vector<double> at = rod.s;
  for (double& x : at) x = std::min(x * s->length / L, s->length);
  m.error = shape_error(points_at_arc_lengths(m.curve, at), rod.points);
  return m;
}

}  // namespace ph
