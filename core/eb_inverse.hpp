#pragma once
// The inverse Euler-Bernoulli model of math-spec 6 [4.20]-[4.24], [5.13]-[5.16]: from a desired shape
// (a Bezier curve, normally the PH curve of the IKM or the GL inverse) to the chamber pressures.
//
// 1. Equivalent curvature of each segment: the arc-length mean of the body curvature vector over the
//    segment's arc, kappa_eq = (1/l) int (kappa b . d2, kappa b . d3) ds, with (d2, d3) the rotation-
//    minimising frame carried from the base (the rod's frame when it does not twist). For a planar
//    shape in the xy-plane it is exactly (theta(end) - theta(start)) / l about d3.
// 2. Load moment (optional, `compensate_load`): the internal moment the loads produce along the desired
//    shape, m(s) = M_tip + (r(L) - r(s)) x F + int_s^L (r(t) - r(s)) x w dt, its body components
//    averaged over the segment the same way; then (load_iterations) the same moment along the forward
//    rod under the commanded pressures, to a fixed point.
// 3. Pressures: the forward model's balance (E + mean p) I kappa_eq = M_active + mean m, solved for p,
//    segment by segment from the tip (the cumulative model feeds the distal active moments in).
//      one chamber:  p = (E I kappa - m) / (Psi - I kappa) along the chamber's bending axis [4.24];
//      three chambers: two equations, three pressures; the free common mode puts the smallest pressure
//      at the lower limit.
//    A curvature no pressure reaches (Psi - I kappa <= 0, or a component the chambers cannot produce) or
//    a pressure outside [pressure_min, pressure_max] is reported with the curvature that is achievable
//    within the range; never silently clamped.
#include <string>
#include <vector>

#include "core/rod.hpp"

namespace ph {

struct InverseOptions {
  MomentModel model = MomentModel::local;
  bool compensate_load = false;   // include the loads' moment along the desired shape
  int samples_per_segment = 64;   // arc-length samples of the non-planar / loaded path (even)
  // With compensate_load: Newton iterations that take the load moment from the forward rod under the
  // commanded pressures instead of the desired shape (0: the desired shape's moment only, the thesis's
  // one-pass compensation).
  int load_iterations = 20;
  int forward_steps = 100;        // RK4 steps per segment of those forward solves
};

struct SegmentInverse {
  Eigen::Vector2d equivalent_curvature = Eigen::Vector2d::Zero();  // about (d2, d3), 1/m
  Eigen::Vector2d load_moment = Eigen::Vector2d::Zero();           // mean body moment of the loads, N m
  bool reachable = true;
  std::vector<double> required;   // the exact pressures of the model (empty where none is finite)
  std::vector<double> pressures;  // within the range: `required` when reachable, else the achievable ones
  Eigen::Vector2d achievable_curvature = Eigen::Vector2d::Zero();  // what `pressures` give, 1/m
};

// What the load compensation did (InverseOptions::compensate_load).
enum class LoadCompensation {
  off,            // compensate_load false: the loads, if any, are ignored
  no_load,        // nothing to compensate (no tip force, tip moment or weight): exact, no forward solve
  one_pass,       // load_iterations = 0: the desired shape's load moment only, not checked on the rod
  converged,      // the forward rod's load moment equals the compensated one (to 1e-10 of the loads' scale)
  not_converged,  // the iterations ran out, stalled, or a forward solve failed: the shape is not achievable
};
const char* load_compensation_name(LoadCompensation c);

struct InverseSolution {
  std::vector<SegmentInverse> segments;
  bool achievable = true;             // every segment reachable, and the compensation (if it ran) converged
  std::vector<std::string> messages;  // one per unreachable segment
  double length = 0.0;                // the shape's arc length
  bool planar = false;                // the shape lies in the xy-plane (to 1e-12 L): curvatures about z only
  LoadCompensation load_compensation = LoadCompensation::off;
  int load_iterations = 0;            // forward solves the load compensation took
  // The compensated load moment is the forward rod's own: converged, or no_load (zero along any shape).
  // Whenever the compensation iterated and did not converge, `achievable` is false.
  bool load_converged = false;
};

// `control_points`: the desired shape as a Bezier curve starting at the origin with tangent +x (the
// rod's clamp), of the segments' total length (to 1e-6 relative). The chambers' pressures in
// `segments` are ignored (they are the unknowns); their layout and range are used.
Result<InverseSolution> inverse_pressures(const std::vector<Vec3>& control_points, const std::vector<RodSegment>& segments,
                                          const RodLoads& loads, const InverseOptions& options = {});

// Points of the Bezier curve at the given arc lengths (clamped to [0, its length]).
std::vector<Vec3> bezier_points_at_arc_lengths(const std::vector<Vec3>& control_points, const std::vector<double>& s);

// The segments with the inverse's pressures (the in-range ones) filled in: the input of the forward model.
std::vector<RodSegment> with_pressures(std::vector<RodSegment> segments, const InverseSolution& inverse);

}  // namespace ph
