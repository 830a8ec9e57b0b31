#pragma once
// Constrained drags of Gauss-Lobatto control points (math-spec 4, "Length while dragging"): the core
// API the studio calls while the user drags a GL point.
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

}  // namespace ph
