#pragma once
// Constrained drags of Gauss-Lobatto control points (math-spec 4, "Length while dragging"): the core
// API the studio calls while the user drags a GL point.
#include <optional>
#include <string>
#include <vector>

#include "core/septic.hpp"

namespace ph {

enum class DragMode {
  inextensible,  // polygon length (= curve length) held at L; base point and base direction clamped
  free,          // the point goes where asked; the length changes and is reported
};

struct DragRequest {
  std::vector<Vec3> polygon;   // the current, realizable GL polygon r_0..r_5
  std::vector<Quat> preimage;  // its current septic preimage (continuity)
  int index = 5;               // the dragged point, 1..5 (r_0 is the clamped base)
  Vec3 target = Vec3::Zero();  // where the cursor asks it to be
  DragMode mode = DragMode::inextensible;
};

struct DragResult {
  std::vector<Vec3> polygon;  // the new polygon (the old one when nothing could move)
  SepticSolution solution;    // the septic PH curve of that polygon, continued from the request's preimage
  double length = 0.0;        // the polygon's (= the curve's) length
  double fraction = 1.0;      // how much of the requested move was applied, in [0, 1]
  bool at_boundary = false;   // the drag stopped where the polygon would stop being realizable
};

// The constrained polygon for the whole requested move (no realizability check):
//  inextensible, index 2..4: the point goes to the nearest point of the prolate spheroid with foci at its
//    neighbours through its current position (both adjacent edges change, their sum does not);
//  inextensible, index 1: it slides along the clamped base ray to the point nearest the target, and r_2
//    moves to the nearest point of the spheroid that restores the length;
//  inextensible, index 5 (the tip): a FABRIK pass (backward from the target, forward from the clamped
//    base) that keeps every edge length;
//  free: the point goes to the target (index 1 stays on the base ray).
std::vector<Vec3> constrained_polygon(const std::vector<Vec3>& polygon, int index, const Vec3& target, DragMode mode);

// The drag: the constrained polygon for the move, solved by continuation along the drag (adaptive
// steps, each continued from the last); if the end is not reached, the largest fraction that was,
// marked at_boundary.
Result<DragResult> drag_gl_point(const DragRequest& request, const GlInverseOptions& options = {});


// The studio's drag (issue 20): the shape follows the handle. drag_gl_point moves one GL point with its
// neighbours fixed and solves the septic inverse; that leaves a straight arm's interior points nowhere to
// go (the spheroid degenerates to a segment), stops a planar arm at once (it sits on a fold, docs/gl.md),
// and can only stay under the cursor where the view plane touches the spheroid. drag_shape moves the
// preimage A_0..A_3 [3.9] itself, by damped minimum-norm Gauss-Newton steps on
//   g(A) = r_k(P(A)) - target   (and, for the direction handle, L (t(1) - D) with r_5 held),
// where r_k is the curve's own GL point [3.32] and P the exact projection onto the clamp: the left
// rotation that turns the base tangent A_0 i A_0* onto the base direction, then (inextensible) the
// scale |A| -> sqrt(L / arc length) |A| [3.9]. The polygon is always the curve's own, so every shape is
// exact; the minimum-norm step never moves the preimage along the gauge A Q(theta) or further than it
// must, and each step is capped at 5 % of |A|, so the curve varies continuously with the cursor: no
// branch is ever chosen (a switch is select_branch's, in the studio). The guarantee is per step; a call
// of max_iterations steps is not capped as a whole (up to 100 x 5 % of |A|), so a large jump of the
// target in one call may end on another branch of the new polygon; small moves keep it. Where the
// target cannot be reached the damped steps stop at the nearest shape they reach (a local minimum of
// |g|), and the result says why.
struct ShapeDragRequest {
  PhCurve curve;                          // the current septic (its origin is the clamped base)
  Vec3 base_direction = Vec3::UnitX();    // the clamped base tangent
  int index = 5;                          // the GL point that follows the target, 1..5
  Vec3 target = Vec3::Zero();
  std::optional<double> length;           // inextensible: the arc length held (L); nullopt: free
  std::optional<Vec3> tip_direction;      // the direction handle: turn the tip tangent to this, r_5 held
  // Planar: the preimage stays in q span(1, k), q the rotation taking (i, k) to (base direction, normal):
  // the hodograph q (a + b k) i (a - b k) q* = q ((a^2 - b^2) i + 2ab j) q* lies in the plane, so the
  // curve is planar exactly (zero torsion) [3.6]. The target is projected onto the plane.
  std::optional<Vec3> plane_normal;
  int max_iterations = 100;  // a call that runs out continues on the next ("following")
};

struct ShapeDragResult {
  PhCurve curve;
  std::vector<Vec3> polygon;  // its GL polygon r_0..r_5
  double miss = 0.0;          // |g| at the end (m): how far the handle is from its target
  bool reached = false;       // miss <= 1e-6 L (the iteration aims at 1e-9 L)
  bool stopped = false;       // not reached and no further step helps: the nearest reachable shape
  std::string reason;         // why not, when not reached
  int iterations = 0;
};

Result<ShapeDragResult> drag_shape(const ShapeDragRequest& request);

// The planar septic (preimage in q span(1, k), as above) whose GL polygon is nearest the polygon's
// projection onto the plane, base and base direction clamped, length L when given: the planar PH branch
// of a planar actuator. Started from the planar star roots of the projected edges with their half
// angles unwrapped (a continuous sign pattern), fitted by least squares [3.41], then Gauss-Newton.
// `miss`, when given, gets the fit's residual |GL polygon - projected polygon| (m, the 15-vector's norm):
// the fit is least squares, so a polygon no planar septic has is fitted with a miss > 0.
// Refused: a plane_normal that is not finite, is zero, or is along the base direction.
Result<PhCurve> planar_septic_fit(const std::vector<Vec3>& polygon, const Vec3& base_direction, const Vec3& plane_normal,
                                  std::optional<double> length, double* miss = nullptr);

}  // namespace ph
