#include "core/bridge_control.hpp"

#include <algorithm>
#include <cmath>

#include "core/ikm.hpp"
#include "core/validation.hpp"

namespace ph::bridge {
namespace {

constexpr int kSamples = 33;

// The turn of the tangent between two arc lengths of a Bezier curve, summed over 64 steps (signed
// about +z, unsigned off the plane; no wrap at pi), as the rig's bend sensors measure it.
double turn(const std::vector<Vec3>& cp, double s0, double s1) {
  std::vector<double> at;
  for (int i = 0; i <= 128; ++i) at.push_back(s0 + (s1 - s0) * i / 128.0);
  const std::vector<Vec3> p = bezier_points_at_arc_lengths(cp, at);
  double sum = 0.0;
  for (std::size_t i = 2; i < p.size(); ++i) {
    const Vec3 a = (p[i - 1] - p[i - 2]).normalized(), b = (p[i] - p[i - 1]).normalized(), x = a.cross(b);
    sum += std::atan2(x.z() < 0 ? -x.norm() : x.norm(), a.dot(b));
  }
  // the chords' directions miss half a step's turn at each end
  return sum * 128.0 / 127.0;
}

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
  double s0 = 0.0, L = 0.0;
  for (const RodSegment& seg : segments) L += seg.length;
  for (const RodSegment& seg : segments) {
    g.bend.push_back(turn(control_points, s0, s0 + seg.length));
    s0 += seg.length;
  }
  for (int i = 0; i < kSamples; ++i) g.s.push_back(L * i / (kSamples - 1));
  g.points = bezier_points_at_arc_lengths(control_points, g.s);
  return g;
}

bool trim_applies(const ShapeGoal& g) {
  for (const RodSegment& s : g.segments)
    if (s.chambers.size() != 1) return false;
  return !g.segments.empty();
}

std::vector<double> control_target(const ShapeGoal& g, Trim& trim, const std::vector<double>& measured_bend, double dt) {
  const std::size_t n = g.feedforward.size();
  if (trim.integral.size() != n) trim.integral.assign(n, 0.0);
  if (trim_applies(g) && measured_bend.size() == g.segments.size() && dt > 0) {
    for (std::size_t i = 0; i < n; ++i) {
      const RodSegment& seg = g.segments[i];
      const Chamber& ch = seg.chambers[0];
      // the bend per pascal about +z of a chamber at angle phi: Psi (-cos phi) l / (E I)
      const double gain = -std::cos(ch.angle) * ch.moment_arm * seg.length / (seg.E * seg.I);
      if (!(std::abs(gain) > 0) || !std::isfinite(measured_bend[i])) continue;
      trim.integral[i] += (g.bend[i] - measured_bend[i]) / gain * dt / trim.time_constant;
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
