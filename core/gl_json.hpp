#pragma once
// JSON in and out for `phstudio gl-polygon` and `phstudio gl-inverse` (docs/cli.md).
#include "core/json_io.hpp"
#include "core/septic.hpp"

namespace ph {

struct GlPolygonRequest {
  PhCurve curve;
  int nodes = 5;
};
// {"preimage": [[w,x,y,z], ...], "origin": [x,y,z], "nodes": m}
Result<GlPolygonRequest> gl_polygon_request_from_json(const Json& j);
// {"polygon": [[x,y,z] x (m+1)], "length": L, "arc_length": ..., "rectifying": m >= n + 2}
OrderedJson gl_polygon_to_json(const GlPolygonRequest& r);

struct GlInverseRequest {
  std::vector<Vec3> polygon;
  GlInverseOptions options;
};
// {"polygon": [[x,y,z] x 6], "energy": "bending"|"darboux" (optional)}
Result<GlInverseRequest> gl_inverse_request_from_json(const Json& j);
// {"exact": bool, "degenerate": bool, "note": "...", "solutions": [{"control_points": [...8], "preimage":
//  [...4], "energy": E, "residual": r, "reducible": bool, "quintic_control_points": [...6] if reducible}]}
OrderedJson gl_inverse_to_json(const GlInverse& g);

}  // namespace ph
