#include "core/bridge_control.hpp"

#include <algorithm>
#include <cmath>

#include "core/ikm.hpp"
#include "core/validation.hpp"

namespace ph::bridge {
namespace {

constexpr int kSamples = 33;

}  // namespace

Result<ShapeGoal> shape_goal(const std::vector<Vec3>& control_points, const std::vector<RodSegment>& segments) {
  Result<InverseSolution> inv = inverse_pressures(control_points, segments, {});
  if (!inv) return inv.error();
  ShapeGoal g;
  g.segments = segments;
  g.control_points = control_points;
  g.reachable = inv->achievable;
  g.messages = inv->messages;
  for (const SegmentInverse& si : inv->segments) g.feedforward.insert(g.feedforward.end(), si.pressures.begin(), si.pressures.end());
  Result<RodSolution> rod = solve_rod(with_pressures(segments, *inv), {});
  if (!rod) return Error{"model", "", "the forward rod under the inverse's pressures: " + rod.error().message()};
  const double L = rod->s.back();
  for (int i = 0; i < kSamples; ++i) g.s.push_back(L * i / (kSamples - 1));
  g.desired = bezier_points_at_arc_lengths(control_points, g.s);
  for (double x : g.s) g.points.push_back(rod_point_at(*rod, x));
  g.bend = segment_bends(*rod, segments);
  g.model_error = shape_error(g.points, g.desired);
  return g;
}

SafetyConfig safety_for(const std::vector<RodSegment>& segments) {
  SafetyConfig c;
  for (const RodSegment& g : segments)
    for (std::size_t i = 0; i < g.chambers.size(); ++i) c.p_min.push_back(std::min(0.0, g.pressure_min)), c.p_max.push_back(g.pressure_max);
  c.slew = 1e5;  // 1 bar/s (docs/bridge-protocol.md)
  return c;
}

std::vector<double> segment_bends(const RodSolution& rod, const std::vector<RodSegment>& segments) {
  std::vector<double> out;
  double s0 = 0.0;
  for (const RodSegment& seg : segments) {
    double turn = 0.0;
    for (std::size_t i = 1; i < rod.s.size(); ++i) {
      if (rod.s[i] <= s0 + 1e-12 || rod.s[i - 1] >= s0 + seg.length - 1e-12) continue;
      const Vec3 a = rotate(rod.frames[i - 1], Vec3::UnitX()), b = rotate(rod.frames[i], Vec3::UnitX()), x = a.cross(b);
      turn += std::atan2(x.z() < 0 ? -x.norm() : x.norm(), a.dot(b));
    }
    out.push_back(turn);
    s0 += seg.length;
  }
  return out;
}

Vec3 rod_point_at(const RodSolution& rod, double s) {
  const auto it = std::lower_bound(rod.s.begin(), rod.s.end(), s);
  const std::size_t i = std::clamp<std::size_t>(it - rod.s.begin(), 1, rod.s.size() - 1);
  const double a = std::clamp((s - rod.s[i - 1]) / (rod.s[i] - rod.s[i - 1]), 0.0, 1.0);
  return (1 - a) * rod.points[i - 1] + a * rod.points[i];
}

bool trim_applies(const ShapeGoal& g) {
  for (const RodSegment& s : g.segments)
    if (s.chambers.size() != 1) return false;
  return !g.segments.empty();
}

std::vector<double> control_target(const ShapeGoal& g, Trim& trim, const std::vector<double>& measured_bend, double dt,
                                   const std::vector<double>& commanded) {
  const std::size_t n = g.feedforward.size();
  if (trim.integral.size() != n) trim.integral.assign(n, 0.0);
  if (trim_applies(g) && measured_bend.size() == g.segments.size() && dt > 0) {
    for (std::size_t i = 0; i < n; ++i) {
      const RodSegment& seg = g.segments[i];
      const Chamber& ch = seg.chambers[0];
      // the bend per pascal about +z of a chamber at angle phi: Psi (-cos phi) l / (E I)
      const double gain = -std::cos(ch.angle) * ch.moment_arm * seg.length / (seg.E * seg.I);
      if (!(std::abs(gain) > 0) || !std::isfinite(measured_bend[i])) continue;
      const double last_target = std::clamp(g.feedforward[i] + trim.integral[i], seg.pressure_min, seg.pressure_max);
      if (commanded.size() == n && std::abs(commanded[i] - last_target) > 1.0) continue;  // slew-limited: no windup
      const double error_pa = (g.bend[i] - measured_bend[i]) / gain;  // the bend error as a pressure
      if (trim.deadband > 0 && std::abs(error_pa) <= trim.deadband) continue;
      trim.integral[i] += error_pa * dt / trim.time_constant;
      const double span = seg.pressure_max - seg.pressure_min;
      trim.integral[i] = std::clamp(trim.integral[i], -span, span);
    }
  }
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = g.feedforward[i] + trim.integral[i];
  return out;
}

Result<MeasuredShape> measured_shape(const std::vector<Vec3>& markers, const ShapeGoal& g) {
  if (markers.size() < 2) return Error{"markers", std::to_string(markers.size()), "need the tip marker and the tip cluster's"};
  const Vec3 tip = markers[markers.size() - 2], ahead = markers.back();
  const double L = g.s.back();
  if ((ahead - tip).norm() < 1e-6) return Error{"markers", format_vec(tip), "the tip cluster's markers coincide: no tip direction"};
  if (!tip.allFinite() || !ahead.allFinite()) return Error{"markers", format_vec(tip), "must be finite"};
  IkmProblem p;
  p.base = {Vec3::Zero(), Vec3::UnitX()};
  p.tip = {tip, ahead - tip};
  p.length = L;
  if (tip.norm() >= L) {  // a straight arm seen through marker noise: its chord is the curve
    p.length = tip.norm();
    p.base.direction = p.tip.direction = tip.normalized();
  }
  Result<IkmSolution> s = solve_ikm(p);
  if (!s) return Error{"markers", format_vec(tip), "no length-constrained PH quintic reaches the tip pose (" + s.error().message() + ")"};
  MeasuredShape m;
  m.control_points = s->control_points;
  std::vector<double> at = g.s;
  for (double& x : at) x = std::min(x * s->length / L, s->length);
  m.points = points_at_arc_lengths(s->curve, at);
  m.error = shape_error(m.points, g.points);
  return m;
}

}  // namespace ph::bridge
