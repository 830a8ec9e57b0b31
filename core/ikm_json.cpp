#include "core/ikm_json.hpp"

#include "core/validation.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace ph {
namespace {

using nlohmann::json;

std::string show(const json& j) {
  std::string s = j.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

const char* type_name(const json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

std::optional<Error> check_fields(const json& j, const std::string& path, const std::vector<std::string>& allowed,
                                  const std::vector<std::string>& required) {
  const std::string prefix = path.empty() ? "" : path + ".";
  if (!j.is_object()) return Error{path.empty() ? "(input)" : path, show(j), std::string("must be a JSON object, not ") + type_name(j)};
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const std::string& a : allowed) known = known || it.key() == a;
    if (!known) return Error{prefix + it.key(), "", "unknown field (expected " + list + ")"};
  }
  for (const std::string& r : required)
    if (!j.contains(r)) return Error{prefix + r, "", "is required"};
  return std::nullopt;
}

Result<Vec3> read_vec3(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3)
    return Error{path, show(j), "must be an array of 3 numbers"};
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    const json& e = j[k];
    const std::string p = path + "[" + std::to_string(k) + "]";
    if (!e.is_number()) return Error{p, show(e), std::string("must be a number, not ") + type_name(e)};
    v[k] = e.get<double>();
    if (!std::isfinite(v[k])) return Error{p, format_number(v[k]), "must be a finite number"};
  }
  return v;
}

Result<Pose> read_pose(const json& j, const std::string& path) {
  if (auto e = check_fields(j, path, {"point", "direction"}, {"point", "direction"})) return *e;
  Result<Vec3> p = read_vec3(j["point"], path + ".point");
  if (!p) return p.error();
  Result<Vec3> d = read_vec3(j["direction"], path + ".direction");
  if (!d) return d.error();
  return Pose{*p, *d};
}

using ojson = nlohmann::ordered_json;

ojson vec_json(const Vec3& v) { return ojson::array({v.x(), v.y(), v.z()}); }

bool is_flat_array(const ojson& j) {
  for (const ojson& e : j)
    if (e.is_array() || e.is_object()) return false;
  return true;
}

void dump_into(const ojson& j, int indent, std::string& out) {
  const std::string pad(indent, ' '), inner(indent + 2, ' ');
  if (j.is_object()) {
    if (j.empty()) return void(out += "{}");
    out += "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out += (first ? "" : ",\n") + inner + ojson(it.key()).dump() + ": ";
      dump_into(it.value(), indent + 2, out);
      first = false;
    }
    out += "\n" + pad + "}";
  } else if (j.is_array() && !is_flat_array(j)) {
    out += "[\n";
    for (std::size_t k = 0; k < j.size(); ++k) {
      out += (k ? ",\n" : "") + inner;
      dump_into(j[k], indent + 2, out);
    }
    out += "\n" + pad + "]";
  } else if (j.is_array()) {
    out += "[";
    for (std::size_t k = 0; k < j.size(); ++k) out += (k ? ", " : "") + j[k].dump();
    out += "]";
  } else {
    out += j.dump();
  }
}

}  // namespace

Result<IkmProblem> ikm_problem_from_json(const json& j) {
  if (auto e = check_fields(j, "", {"base", "tip", "length", "energy"}, {"base", "tip", "length"})) return *e;
  IkmProblem p;
  Result<Pose> base = read_pose(j["base"], "base");
  if (!base) return base.error();
  Result<Pose> tip = read_pose(j["tip"], "tip");
  if (!tip) return tip.error();
  p.base = *base, p.tip = *tip;
  const json& len = j["length"];
  if (!len.is_number()) return Error{"length", show(len), std::string("must be a number, not ") + type_name(len)};
  p.length = len.get<double>();
  if (!std::isfinite(p.length)) return Error{"length", format_number(p.length), "must be a finite number"};
  if (j.contains("energy")) {
    const json& e = j["energy"];
    if (e == "bending") p.energy = EnergyKind::bending;
    else if (e == "darboux") p.energy = EnergyKind::darboux;
    else return Error{"energy", show(e), "must be \"bending\" or \"darboux\""};
  }
  if (auto e = validate(p)) return *e;
  return p;
}

ojson ikm_solution_to_json(const IkmSolution& s, EnergyKind kind) {
  ojson out;
  ojson cps = ojson::array();
  for (const Vec3& p : s.control_points) cps.push_back(vec_json(p));
  out["control_points"] = cps;
  ojson pre = ojson::array();
  for (const Quat& q : s.curve.preimage) pre.push_back(ojson::array({q.w, q.x, q.y, q.z}));
  out["preimage"] = pre;
  out["psi"] = ojson::array({s.branch.psi0, 0.0, s.branch.psi2});
  out["mu"] = s.branch.mu;
  out["length"] = s.length;
  out["energy"] = s.branch.energy;
  out["energy_kind"] = energy_name(kind);
  out["straight"] = s.straight;
  ojson br = ojson::array();
  for (const IkmBranch& b : s.branches) {
    ojson e;
    e["psi"] = ojson::array({b.psi0, 0.0, b.psi2});
    e["mu"] = b.mu;
    e["energy"] = b.energy;
    br.push_back(e);
  }
  out["branches"] = br;
  return out;
}

std::string dump_pretty(const ojson& j) {
  std::string out;
  dump_into(j, 0, out);
  return out;
}

bool all_finite(const ojson& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object()) {
    for (const ojson& e : j)
      if (!all_finite(e)) return false;
  }
  return true;
}

}  // namespace ph
