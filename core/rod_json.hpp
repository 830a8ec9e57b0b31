#pragma once
// JSON for the mechanics (math-spec 6; docs/mechanics.md has the format, field by field):
// rod segments given by their stiffness numbers or by material and geometry (the actuator presets in
// assets/actuators), the loads, and the eb-forward / eb-inverse documents.
#include <string>
#include <vector>

#include "core/eb_inverse.hpp"
#include "core/json_io.hpp"
#include "core/rod.hpp"

namespace ph {

// Material and geometry closed forms used by the presets (math-spec 6):
//   E from {"E": Pa} or Yeoh {"yeoh_C1": Pa, "nu": nu} (E = 2 (2 C1)(1 + nu) [5.1-5.3]);
//   I from {"width": b, "height": h, "voids": [...]}: a b x h section whose bottom face is the
//   inextensible (neutral) layer, b h^3 / 3 by Huygens-Steiner [4.5], less each chamber void's own
//   second moment about that layer;
//   Psi from {"shape": "circular", "radius": r, "edge_distance": d} (pi r^2 (d + r) [4.1]) or
//   {"shape": "rectangular", "width": a, "height": H, "offset": e} (a H (H/2 + e) [5.4]).
Result<std::vector<RodSegment>> segments_from_json(const Json& j, const std::string& path = "segments");
// The segments in the raw form (length, E, nu, I, chambers with angle and moment_arm, pressures,
// pressure_range): reads back with segments_from_json to the same values.
OrderedJson segments_to_json(const std::vector<RodSegment>& segments);
Result<RodLoads> loads_from_json(const Json& j);  // tip_force, tip_moment, line_density, gravity (all optional)
Result<MomentModel> moment_model_from_json(const Json& j);  // "moment_model": "local" (default) | "cumulative"

// eb-forward: {"segments", loads..., "moment_model", "steps_per_segment"} ->
// {"solver", "backbone", "tip": {"point", "direction"}, "base_moment", "segment_curvature",
//  "control_points" (the PH quintic of the rod's tip pose and length), "ph_error", "ph_error_percent"}.
Result<OrderedJson> eb_forward_json(const Json& input);
// eb-inverse: {"control_points", "segments", loads..., "moment_model", "compensate_load"} ->
// {"equivalent_curvature", "pressures", "achievable", "messages", "segments": [...]}.
Result<OrderedJson> eb_inverse_json(const Json& input);

}  // namespace ph
