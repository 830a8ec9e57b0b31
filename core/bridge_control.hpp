#pragma once
// The console's closed loop (docs/bridge-protocol.md, "The closed loop"): the set-points that bring a
// rig's arm to a desired shape, and the shape measured back from its motion capture.
//   - feed-forward: the inverse Euler-Bernoulli pressures of the desired shape (core/eb_inverse);
//   - trim: on arms with one chamber per segment, an integral action on each segment's bend-sensor
//     error, scaled by the model's small-pressure sensitivity d(bend)/dp = Psi l / (E I), so the real arm's
//     stiffness need not be the model's;
//   - measured shape: the length-constrained PH quintic (the IKM [3.17]-[3.26]) from the base pose to
//     the tip marker and the tip cluster's direction, compared with the desired shape at equal arc
//     lengths: mean, maximum and tip errors (thesis 4.5).
#include <string>
#include <vector>

#include "core/bridge_protocol.hpp"
#include "core/bridge_safety.hpp"
#include "core/eb_inverse.hpp"
#include "core/shape_error.hpp"

namespace ph::bridge {

// What the console commands: the desired shape (a PH curve), the pressures the inverse model gives
// it, and the model's shape under those pressures (the forward rod: what the arm should take, since a
// few constant-curvature segments cannot follow a PH curve exactly). The loop drives the arm to the
// model's shape; its distance from the desired shape is the model's own error (thesis 4.5).
struct ShapeGoal {
  std::vector<RodSegment> segments;
  std::vector<Vec3> control_points;   // the desired shape, rod frame (Bezier)
  std::vector<double> feedforward;    // Pa per channel (the inverse's in-range pressures)
  std::vector<double> s;              // comparison arc lengths (0 .. L, 33 samples)
  std::vector<Vec3> desired;          // the desired shape at s
  std::vector<Vec3> points;           // the model's shape at s (forward rod under the feed-forward)
  std::vector<double> bend;           // the model's turn over each segment (rad, as segment_bends)
  ShapeError model_error;             // model against desired
  bool reachable = true;
  std::vector<std::string> messages;  // the inverse's, for unreachable segments
};
Result<ShapeGoal> shape_goal(const std::vector<Vec3>& control_points, const std::vector<RodSegment>& segments);

// The console's safety configuration for an actuator: one channel per chamber, base segment first,
// limited to [min(0, pressure_min), pressure_max]; slew 1 bar/s and watchdog 100 ms by default.
SafetyConfig safety_for(const std::vector<RodSegment>& segments);

// The tangent's turn over each segment of a rod, summed sample by sample (a bend sensor integrates
// curvature: no wrap at pi), signed about +z (the plane of a planar arm), unsigned off it.
std::vector<double> segment_bends(const RodSolution& rod, const std::vector<RodSegment>& segments);
// The rod at arc length s (linear between its samples).
Vec3 rod_point_at(const RodSolution& rod, double s);

struct Trim {
  std::vector<double> integral;  // Pa per channel, added to the feed-forward
  double time_constant = 0.4;    // s: how fast a bend error is integrated away
  // No integration while the bend error is worth at most this pressure (0: none). A deadband stops
  // the cycling between two regulator steps but leaves an error up to its size; off by default.
  double deadband = 0.0;         // Pa
};
// Whether the trim applies: one chamber per segment, every segment (planar fingers).
bool trim_applies(const ShapeGoal& g);
// The target set-points now: feed-forward plus the trim, advanced by dt on the measured bends (no
// change when `measured` has the wrong count or dt <= 0). Anti-windup: a channel integrates only while
// the last command (`commanded`, as sent; empty: always) has caught up with its last target, not while
// the slew limit holds it back; and the integral stays within the channel's range.
std::vector<double> control_target(const ShapeGoal& g, Trim& trim, const std::vector<double>& measured_bend, double dt,
                                   const std::vector<double>& commanded = {});

struct MeasuredShape {
  std::vector<Vec3> control_points;  // the PH quintic p_0 .. p_5
  std::vector<Vec3> points;          // at the goal's arc lengths
  ShapeError error;                  // against the goal's points
};
// Markers as rig_model sends them: a quarter, half, three quarters, tip, tip cluster (at least the
// last two). Refuses markers that give no pose (coincident tip markers, a tip beyond the length).
Result<MeasuredShape> measured_shape(const std::vector<Vec3>& markers, const ShapeGoal& g);

}  // namespace ph::bridge
