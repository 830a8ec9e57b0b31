#include "core/gl_json.hpp"

#include <cmath>

#include "core/gauss_lobatto.hpp"
#include "core/ikm_json.hpp"
#include "core/validation.hpp"

namespace ph {
namespace {

OrderedJson points_json(const std::vector<Vec3>& pts) {
  OrderedJson a = OrderedJson::array();
  for (const Vec3& p : pts) a.push_back(vec_json(p));
  return a;
}

}  // namespace

Result<GlPolygonRequest> gl_polygon_request_from_json(const Json& j) {
  if (auto e = check_fields(j, "", {"preimage", "origin", "nodes"}, {"preimage", "nodes"})) return *e;
  GlPolygonRequest r;
  const Json& pre = j["preimage"];
  if (!pre.is_array() || pre.empty() || pre.size() > 9)
    return Error{"preimage", show(pre), "must be an array of 1 to 9 quaternions [w, x, y, z] (degree 0 to 8)"};
  for (std::size_t k = 0; k < pre.size(); ++k) {
    Result<Quat> q = read_quat(pre[k], "preimage[" + std::to_string(k) + "]");
    if (!q) return q.error();
    r.curve.preimage.push_back(*q);
  }
  if (j.contains("origin")) {
    Result<Vec3> o = read_vec3(j["origin"], "origin");
    if (!o) return o.error();
    r.curve.origin = *o;
  }
  const Json& m = j["nodes"];
  if (!m.is_number_integer() || m.get<long long>() < 2 || m.get<long long>() > 64)
    return Error{"nodes", show(m), "must be an integer from 2 to 64 (the Gauss-Lobatto nodes, = edges)"};
  r.nodes = m.get<int>();
  return r;
}

OrderedJson gl_polygon_to_json(const GlPolygonRequest& r) {
  const std::vector<Vec3> poly = gauss_lobatto_polygon(r.curve, r.nodes);
  OrderedJson out;
  out["polygon"] = points_json(poly);
  out["length"] = polygon_length(poly);
  out["arc_length"] = arc_length(r.curve);
  out["rectifying"] = r.nodes >= preimage_degree(r.curve) + 2;  // [Prop. 3.3.3]
  return out;
}

Result<GlInverseRequest> gl_inverse_request_from_json(const Json& j) {
  if (auto e = check_fields(j, "", {"polygon", "energy"}, {"polygon"})) return *e;
  GlInverseRequest r;
  Result<std::vector<Vec3>> pts = read_points(j["polygon"], "polygon");
  if (!pts) return pts.error();
  r.polygon = *pts;
  if (auto e = validate_gl_polygon(r.polygon)) return *e;
  if (j.contains("energy")) {
    Result<EnergyKind> k = energy_kind_from_json(j["energy"], "energy");
    if (!k) return k.error();
    r.options.energy = *k;
  }
  return r;
}

OrderedJson gl_inverse_to_json(const GlInverse& g) {
  OrderedJson out;
  out["exact"] = g.exact;
  out["degenerate"] = g.degenerate;
  out["note"] = g.note;
  OrderedJson sols = OrderedJson::array();
  for (const SepticSolution& s : g.solutions) {
    OrderedJson e;
    e["control_points"] = points_json(s.control_points);
    OrderedJson pre = OrderedJson::array();
    for (const Quat& q : s.curve.preimage) pre.push_back(quat_json(q));
    e["preimage"] = pre;
    e["energy"] = s.energy;
    e["residual"] = s.residual;
    e["reducible"] = s.reducible;
    if (s.reducible) e["quintic_control_points"] = points_json(s.quintic_control_points);
    sols.push_back(e);
  }
  out["solutions"] = sols;
  return out;
}

}  // namespace ph
