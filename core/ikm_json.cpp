#include "core/ikm_json.hpp"

namespace ph {
namespace {

Result<Pose> read_pose(const Json& j, const std::string& path) {
  if (auto e = check_fields(j, path, {"point", "direction"}, {"point", "direction"})) return *e;
  Result<Vec3> p = read_vec3(j["point"], path + ".point");
  if (!p) return p.error();
  Result<Vec3> d = read_vec3(j["direction"], path + ".direction");
  if (!d) return d.error();
  return Pose{*p, *d};
}

}  // namespace

Result<EnergyKind> energy_kind_from_json(const Json& e, const std::string& path) {
  if (e == "bending") return EnergyKind::bending;
  if (e == "darboux") return EnergyKind::darboux;
  return Error{path, show(e), "must be \"bending\" or \"darboux\""};
}

Result<IkmProblem> ikm_problem_from_json(const Json& j) {
  if (auto e = check_fields(j, "", {"base", "tip", "length", "energy"}, {"base", "tip", "length"})) return *e;
  IkmProblem p;
  Result<Pose> base = read_pose(j["base"], "base");
  if (!base) return base.error();
  Result<Pose> tip = read_pose(j["tip"], "tip");
  if (!tip) return tip.error();
  p.base = *base, p.tip = *tip;
  Result<double> len = read_number(j["length"], "length");
  if (!len) return len.error();
  p.length = *len;
  if (j.contains("energy")) {
    Result<EnergyKind> k = energy_kind_from_json(j["energy"], "energy");
    if (!k) return k.error();
    p.energy = *k;
  }
  if (auto e = validate(p)) return *e;
  return p;
}

OrderedJson ikm_solution_to_json(const IkmSolution& s, EnergyKind kind) {
  OrderedJson out;
  OrderedJson cps = OrderedJson::array();
  for (const Vec3& p : s.control_points) cps.push_back(vec_json(p));
  out["control_points"] = cps;
  OrderedJson pre = OrderedJson::array();
  for (const Quat& q : s.curve.preimage) pre.push_back(quat_json(q));
  out["preimage"] = pre;
  out["psi"] = OrderedJson::array({s.branch.psi0, 0.0, s.branch.psi2});
  out["mu"] = s.branch.mu;
  out["length"] = s.length;
  out["energy"] = s.branch.energy;
  out["energy_kind"] = energy_name(kind);
  out["straight"] = s.straight;
  OrderedJson br = OrderedJson::array();
  for (const IkmBranch& b : s.branches) {
    OrderedJson e;
    e["psi"] = OrderedJson::array({b.psi0, 0.0, b.psi2});
    e["mu"] = b.mu;
    e["energy"] = b.energy;
    br.push_back(e);
  }
  out["branches"] = br;
  return out;
}

}  // namespace ph
