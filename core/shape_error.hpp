#pragma once
// Shape error metrics (math-spec 8, thesis 3.5.2 and 4.5) and the PH reduced model of a rod (math-spec 6:
// the length-constrained PH quintic of the rod's tip pose and length, [3.17]-[3.26]).
#include <vector>

#include "core/ikm.hpp"
#include "core/rod.hpp"

namespace ph {

// Two backbones compared at the same arc-length samples (same count, same s): mean error (the thesis's
// MERS / SME), maximum error and tip error (MTE), in m.
struct ShapeError {
  double mean = 0.0, max = 0.0, tip = 0.0;
};
ShapeError shape_error(const std::vector<Vec3>& a, const std::vector<Vec3>& b);

// The PH curve's points at the given arc lengths (0 <= s <= its length).
std::vector<Vec3> points_at_arc_lengths(const PhCurve& c, const std::vector<double>& s);

struct RodPhModel {
  std::vector<Vec3> control_points;  // p_0 .. p_5
  PhCurve curve;
  ShapeError error;  // PH curve against the rod, at the rod's samples
  bool straight = false;
};
// The IKM interpolant of the rod's base pose, tip pose and length (bending energy, lowest branch).
Result<RodPhModel> ph_model_of_rod(const RodSolution& rod);

}  // namespace ph
