#include "core/scene_json.hpp"

#include <cmath>

#include "core/rod_json.hpp"
#include "core/validation.hpp"

namespace ph {
namespace {

std::optional<Error> positive(double v, const std::string& path) {
  if (!(v > 0.0)) return Error{path, format_number(v), "must be > 0"};
  return std::nullopt;
}

// Reads an optional or required number at j[key] into out, refusing non-positive values when asked.
std::optional<Error> number(const Json& j, const std::string& base, const char* key, double& out, bool must_be_positive) {
  if (!j.contains(key)) return std::nullopt;
  const std::string path = base.empty() ? key : base + "." + key;
  Result<double> r = read_number(j[key], path);
  if (!r) return r.error();
  if (must_be_positive)
    if (auto e = positive(*r, path)) return e;
  out = *r;
  return std::nullopt;
}

// Physical ranges: beyond them the model means nothing and the arithmetic over- or underflows.
std::optional<Error> in_range(const Json& j, const std::string& base, const char* key, double lo, double hi,
                              const char* unit) {
  if (!j.contains(key)) return std::nullopt;
  const double v = j[key].get<double>();
  if (v < lo || v > hi)
    return Error{base + "." + key, format_number(v),
                 "must be from " + format_number(lo) + " to " + format_number(hi) + (*unit ? std::string(" ") + unit : "")};
  return std::nullopt;
}

std::optional<Error> vec_in_range(const Vec3& v, const std::string& path, double bound, const char* what) {
  if (v.cwiseAbs().maxCoeff() > bound)
    return Error{path, format_vec(v), std::string("must have coordinates within ±") + format_number(bound) + " " + what};
  return std::nullopt;
}

std::optional<Error> integer(const Json& j, const std::string& base, const char* key, int& out, int lo, int hi) {
  if (!j.contains(key)) return std::nullopt;
  const std::string path = base + "." + key;
  Result<double> r = read_number(j[key], path);
  if (!r) return r.error();
  if (*r != std::floor(*r) || *r < lo || *r > hi)
    return Error{path, format_number(*r), "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi)};
  out = static_cast<int>(*r);
  return std::nullopt;
}

std::optional<Error> vec(const Json& j, const std::string& base, const char* key, Vec3& out, bool nonzero = false) {
  if (!j.contains(key)) return std::nullopt;
  const std::string path = base + "." + key;
  Result<Vec3> r = read_vec3(j[key], path);
  if (!r) return r.error();
  if (nonzero && !(r->stableNorm() > 0.0)) return Error{path, format_vec(*r), "must not be the zero vector"};
  out = *r;
  return std::nullopt;
}

#define PH_TRY(expr) \
  if (auto e_ = (expr)) return *e_

Result<Scene::Robot> read_robot(const Json& j) {
  PH_TRY(check_fields(j, "robot", {"kind", "length", "kappa_max", "base_speed", "base", "self_avoidance"},
                      {"kind", "length", "kappa_max", "base"}));
  Scene::Robot r;
  if (j["kind"] == "mobile") r.kind = RobotKind::mobile;
  else if (j["kind"] == "fixed") r.kind = RobotKind::fixed;
  else return Error{"robot.kind", show(j["kind"]), "must be \"mobile\" or \"fixed\""};
  PH_TRY(number(j, "robot", "length", r.length, true));
  PH_TRY(in_range(j, "robot", "length", 1e-3, 100.0, "m"));
  if (j["kappa_max"].is_array()) {  // kappa_max(s): values at equally spaced s from 0 to L
    const Json& a = j["kappa_max"];
    if (a.size() < 2 || a.size() > 1000)
      return Error{"robot.kappa_max", show(a), "must be a number or an array of 2 to 1000 numbers (kappa_max at equally spaced s from 0 to L)"};
    r.kappa_max = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string path = "robot.kappa_max[" + std::to_string(i) + "]";
      Result<double> v = read_number(a[i], path);
      if (!v) return v.error();
      if (!(*v >= 1e-3 && *v <= 1e4)) return Error{path, format_number(*v), "must be from 0.001 to 10000 1/m"};
      r.kappa_profile.push_back(*v);
      r.kappa_max = std::max(r.kappa_max, *v);
    }
  } else {
    PH_TRY(number(j, "robot", "kappa_max", r.kappa_max, true));
    PH_TRY(in_range(j, "robot", "kappa_max", 1e-3, 1e4, "1/m"));
  }
  if (r.kind == RobotKind::mobile && !j.contains("base_speed"))
    return Error{"robot.base_speed", "missing", "is required for a mobile robot"};
  PH_TRY(number(j, "robot", "base_speed", r.base_speed, true));
  PH_TRY(in_range(j, "robot", "base_speed", 1e-6, 100.0, "m/s"));
  const Json& b = j["base"];
  PH_TRY(check_fields(b, "robot.base", {"point", "direction", "heading"}, {"point", "direction"}));
  PH_TRY(vec(b, "robot.base", "point", r.base_point));
  PH_TRY(vec_in_range(r.base_point, "robot.base.point", 1e4, "m"));
  PH_TRY(vec(b, "robot.base", "direction", r.base_direction, true));
  r.base_direction = r.base_direction / r.base_direction.stableNorm();
  PH_TRY(number(b, "robot.base", "heading", r.heading, false));
  if (j.contains("self_avoidance")) {
    const Json& a = j["self_avoidance"];
    PH_TRY(check_fields(a, "robot.self_avoidance", {"radius", "influence"}, {"radius", "influence"}));
    SelfAvoidance sa;
    PH_TRY(number(a, "robot.self_avoidance", "radius", sa.radius, true));
    PH_TRY(in_range(a, "robot.self_avoidance", "radius", 1e-6, 10.0, "m"));
    PH_TRY(number(a, "robot.self_avoidance", "influence", sa.influence, true));
    PH_TRY(in_range(a, "robot.self_avoidance", "influence", 1e-6, 10.0, "m"));
    r.self_avoidance = sa;
  }
  return r;
}

Result<Obstacle> read_obstacle(const Json& j, const std::string& path) {
  PH_TRY(check_fields(j, path, {"center", "radius", "influence", "velocity"}, {"center", "radius", "influence"}));
  Obstacle o;
  PH_TRY(vec(j, path, "center", o.center));
  PH_TRY(vec_in_range(o.center, path + ".center", 1e4, "m"));
  PH_TRY(number(j, path, "radius", o.radius, true));
  PH_TRY(in_range(j, path, "radius", 1e-6, 1e3, "m"));
  PH_TRY(number(j, path, "influence", o.influence, true));
  PH_TRY(in_range(j, path, "influence", 1e-6, 1e3, "m"));
  PH_TRY(vec(j, path, "velocity", o.velocity));
  PH_TRY(vec_in_range(o.velocity, path + ".velocity", 100.0, "m/s"));
  return o;
}

}  // namespace

Result<Scene> scene_from_json(const Json& j) {
  PH_TRY(check_fields(j, "", {"version", "name", "robot", "target", "obstacles", "planner", "actuator"}, {"version", "robot", "target"}));
  if (!(j["version"].is_number_integer() && j["version"] == 1))
    return Error{"version", show(j["version"]), "must be 1 (the only scene format version)"};
  Scene s;
  if (j.contains("name")) {
    if (!j["name"].is_string() || j["name"].get<std::string>().size() > 200) return Error{"name", show(j["name"]), "must be a string of at most 200 characters"};
    s.name = j["name"].get<std::string>();
  }
  Result<Scene::Robot> r = read_robot(j["robot"]);
  if (!r) return r.error();
  s.robot = *r;
  if (j.contains("actuator")) {
    const Json& a = j["actuator"];
    PH_TRY(check_fields(a, "actuator", {"name", "segments"}, {"segments"}));
    Scene::Actuator act;
    if (a.contains("name")) {
      if (!a["name"].is_string() || a["name"].get<std::string>().size() > 200) return Error{"actuator.name", show(a["name"]), "must be a string of at most 200 characters"};
      act.name = a["name"].get<std::string>();
    }
    Result<std::vector<RodSegment>> seg = segments_from_json(a["segments"], "actuator.segments");
    if (!seg) return seg.error();
    act.segments = *seg;
    double L = 0.0;
    for (const RodSegment& g : act.segments) L += g.length;
    if (std::abs(L - s.robot.length) > 1e-9 * s.robot.length)
      return Error{"actuator.segments", "total length " + format_rounded(L) + " m", "must equal robot.length " + format_rounded(s.robot.length) + " m"};
    s.actuator = act;
  }
  const Json& t = j["target"];
  PH_TRY(check_fields(t, "target", {"point", "velocity"}, {"point"}));
  PH_TRY(vec(t, "target", "point", s.target.point));
  PH_TRY(vec_in_range(s.target.point, "target.point", 1e4, "m"));
  PH_TRY(vec(t, "target", "velocity", s.target.velocity));
  PH_TRY(vec_in_range(s.target.velocity, "target.velocity", 100.0, "m/s"));
  if (j.contains("obstacles")) {
    if (!j["obstacles"].is_array()) return Error{"obstacles", show(j["obstacles"]), "must be an array of obstacles"};
    if (j["obstacles"].size() > 1000)
      return Error{"obstacles", std::to_string(j["obstacles"].size()) + " obstacles", "must hold at most 1000"};
    for (std::size_t i = 0; i < j["obstacles"].size(); ++i) {
      Result<Obstacle> o = read_obstacle(j["obstacles"][i], "obstacles[" + std::to_string(i) + "]");
      if (!o) return o.error();
      s.obstacles.push_back(*o);
    }
  }
  if (j.contains("planner")) {
    const Json& p = j["planner"];
    PH_TRY(check_fields(p, "planner", {"mode", "k_att", "k_rep", "dt", "max_steps", "tolerance", "settle_time", "arc_steps", "approach", "stall_time"}, {}));
    if (p.contains("mode")) {
      if (!p["mode"].is_string()) return Error{"planner.mode", p["mode"].dump(), "must be \"guided\" or \"thesis\""};
      const std::string m = p["mode"].get<std::string>();
      if (m != "guided" && m != "thesis") return Error{"planner.mode", "\"" + m + "\"", "must be \"guided\" or \"thesis\""};
      s.planner.mode = m == "thesis" ? PlannerMode::thesis : PlannerMode::guided;
    }
    if (p.contains("settle_time")) {
      PH_TRY(number(p, "planner", "settle_time", s.planner.settle_time, false));
      PH_TRY(in_range(p, "planner", "settle_time", 0.0, 1e6, "s"));
    }
    PH_TRY(number(p, "planner", "k_att", s.planner.k_att, true));
    PH_TRY(number(p, "planner", "k_rep", s.planner.k_rep, false));
    if (s.planner.k_rep < 0.0) return Error{"planner.k_rep", format_number(s.planner.k_rep), "must be >= 0"};
    PH_TRY(number(p, "planner", "dt", s.planner.dt, true));
    PH_TRY(in_range(p, "planner", "dt", 1e-6, 10.0, "s"));
    PH_TRY(integer(p, "planner", "max_steps", s.planner.max_steps, 1, 1000000));
    PH_TRY(number(p, "planner", "tolerance", s.planner.tolerance, true));
    PH_TRY(in_range(p, "planner", "tolerance", 1e-9, 1e3, "m"));
    PH_TRY(integer(p, "planner", "arc_steps", s.planner.arc_steps, 200, 10000));
    PH_TRY(number(p, "planner", "approach", s.planner.approach, true));
    PH_TRY(in_range(p, "planner", "approach", 1e-6, 1e3, "m"));
    PH_TRY(number(p, "planner", "stall_time", s.planner.stall_time, true));
    PH_TRY(in_range(p, "planner", "stall_time", 1e-6, 1e6, "s"));
    PH_TRY(in_range(p, "planner", "k_att", 1e-9, 1e9, ""));
    PH_TRY(in_range(p, "planner", "k_rep", 0.0, 1e9, ""));
  }
  return s;
}

OrderedJson scene_to_json(const Scene& s) {
  OrderedJson j;
  j["version"] = 1;
  if (!s.name.empty()) j["name"] = s.name;
  OrderedJson r;
  r["kind"] = s.robot.kind == RobotKind::mobile ? "mobile" : "fixed";
  r["length"] = s.robot.length;
  if (s.robot.kappa_profile.empty()) r["kappa_max"] = s.robot.kappa_max;
  else r["kappa_max"] = s.robot.kappa_profile;
  r["base_speed"] = s.robot.base_speed;
  r["base"]["point"] = vec_json(s.robot.base_point);
  r["base"]["direction"] = vec_json(s.robot.base_direction);
  r["base"]["heading"] = s.robot.heading;
  if (s.robot.self_avoidance) {
    r["self_avoidance"]["radius"] = s.robot.self_avoidance->radius;
    r["self_avoidance"]["influence"] = s.robot.self_avoidance->influence;
  }
  j["robot"] = r;
  j["target"]["point"] = vec_json(s.target.point);
  j["target"]["velocity"] = vec_json(s.target.velocity);
  j["obstacles"] = OrderedJson::array();
  for (const Obstacle& o : s.obstacles) {
    OrderedJson e;
    e["center"] = vec_json(o.center);
    e["radius"] = o.radius;
    e["influence"] = o.influence;
    e["velocity"] = vec_json(o.velocity);
    j["obstacles"].push_back(e);
  }
  OrderedJson p;
  p["mode"] = mode_name(s.planner.mode);
  p["k_att"] = s.planner.k_att;
  p["k_rep"] = s.planner.k_rep;
  p["dt"] = s.planner.dt;
  p["max_steps"] = s.planner.max_steps;
  p["tolerance"] = s.planner.tolerance;
  p["settle_time"] = s.planner.settle_time;
  p["arc_steps"] = s.planner.arc_steps;
  p["approach"] = s.planner.approach;
  p["stall_time"] = s.planner.stall_time;
  j["planner"] = p;
  if (s.actuator) {
    j["actuator"]["name"] = s.actuator->name;
    j["actuator"]["segments"] = segments_to_json(s.actuator->segments);
  }
  return j;
}

OrderedJson plan_step_to_json(const PlanStep& p) {
  OrderedJson j;
  j["t"] = p.t;
  j["base"] = vec_json(p.base);
  j["heading"] = p.heading;
  OrderedJson cps = OrderedJson::array();
  for (const Vec3& c : p.control_points) cps.push_back(vec_json(c));
  j["control_points"] = cps;
  j["tip"] = vec_json(p.tip);
  j["target"] = vec_json(p.target);
  j["tip_error"] = p.tip_error;
  j["min_clearance"] = p.min_clearance ? OrderedJson(*p.min_clearance) : OrderedJson(nullptr);
  j["rom_max_curvature"] = p.rom_max_curvature;
  j["rom_curvature_ok"] = p.rom_curvature_ok;
  j["backbone_tip"] = vec_json(p.backbone_tip);
  j["backbone_tip_error"] = p.backbone_tip_error;
  j["backbone_min_clearance"] = p.backbone_min_clearance ? OrderedJson(*p.backbone_min_clearance) : OrderedJson(nullptr);
  j["max_curvature"] = p.max_curvature;
  j["length"] = p.length;
  j["energy"] = p.energy;
  j["sigma_max"] = p.sigma_max;
  j["rom_error"] = p.rom_error;
  j["polygon_error"] = p.polygon_error;
  j["rom"] = p.rom_kind == RomKind::exact ? "exact" : "fit";
  j["septic_exact"] = p.septic_exact;
  j["existence"] = p.existence_fraction;
  j["mode"] = mode_name(p.mode);
  j["route"] = route_name(p.route) ? OrderedJson(route_name(p.route)) : OrderedJson(nullptr);
  j["base_velocity"] = vec_json(p.base_velocity);
  j["base_speed"] = p.base_speed;
  j["yaw_rate"] = p.yaw_rate;
  return j;
}

OrderedJson plan_summary_to_json(const PlanSummary& s) {
  OrderedJson j;
  j["mode"] = mode_name(s.mode);
  j["reached"] = s.reached;
  j["stalled"] = s.stalled;
  j["collided"] = s.collided;
  j["steps"] = s.steps;
  j["final_tip_error"] = s.final_tip_error;
  j["final_backbone_tip_error"] = s.final_backbone_tip_error;
  j["rom_curvature_violations"] = s.rom_curvature_violations;
  j["min_clearance"] = s.min_clearance ? OrderedJson(*s.min_clearance) : OrderedJson(nullptr);
  j["safety"]["delta_max"] = s.delta_max;
  j["safety"]["limit"] = s.safety_limit;
  j["safety"]["violations"] = s.safety_violations;
  if (!s.reason.empty()) j["reason"] = s.reason;
  if (s.stall) {
    OrderedJson st;
    st["cause"] = s.stall->cause, st["obstacles"] = s.stall->obstacles, st["suggestion"] = s.stall->suggestion;
    st["base"] = vec_json(s.stall->base), st["tip"] = vec_json(s.stall->tip);
    st["tip_error"] = s.stall->tip_error, st["best_tip_error"] = s.stall->best_tip_error, st["best_t"] = s.stall->best_t;
    j["stall"] = st;
  }
  if (s.planning_time) j["planning_time"] = *s.planning_time;
  OrderedJson out;
  out["summary"] = j;
  return out;
}

namespace {
// The unit suffix of each field of plan_step_to_json (docs/planner.md).
const char* plan_unit(const std::string& key) {
  static const std::pair<const char*, const char*> units[] = {
      {"t", "_s"}, {"base", "_m"}, {"heading", "_rad"}, {"control_points", "_m"}, {"tip", "_m"}, {"target", "_m"},
      {"tip_error", "_m"}, {"min_clearance", "_m"}, {"rom_max_curvature", "_per_m"}, {"backbone_tip", "_m"},
      {"backbone_tip_error", "_m"}, {"backbone_min_clearance", "_m"}, {"max_curvature", "_per_m"}, {"length", "_m"},
      {"energy", "_per_m"}, {"rom_error", "_m"}, {"polygon_error", "_m"}, {"base_velocity", "_m_per_s"},
      {"base_speed", "_m_per_s"}, {"yaw_rate", "_rad_per_s"}};
  for (const auto& [k, u] : units)
    if (key == k) return u;
  return "";  // sigma_max, existence (ratios), the flags and the words
}
// A field as the JSON Lines write it; a string without its quotes, null empty.
std::string csv_field(const OrderedJson& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}
}  // namespace

std::string plan_csv_header() {
  PlanStep p;  // the fields' shape: 8 control points, a clearance (a null one still has its column)
  p.control_points.assign(8, Vec3::Zero());
  std::string h;
  const OrderedJson j = plan_step_to_json(p);  // kept: items() views it
  for (const auto& [key, v] : j.items()) {
    const std::string u = plan_unit(key);
    const auto add = [&](const std::string& name) { h += (h.empty() ? "" : ",") + name + u; };
    if (key == "control_points") {
      for (int k = 0; k < 8; ++k)
        for (const char* c : {"_x", "_y", "_z"}) add("cp" + std::to_string(k) + c);
    } else if (v.is_array()) {
      for (const char* c : {"_x", "_y", "_z"}) add(key + c);
    } else {
      add(key);
    }
  }
  return h + "\n";
}

std::string plan_step_csv_row(const PlanStep& p) {
  std::string r;
  bool first = true;
  const auto add = [&](const std::string& f) { r += (first ? "" : ",") + f, first = false; };
  const OrderedJson j = plan_step_to_json(p);
  for (const auto& [key, v] : j.items()) {
    if (key == "control_points") {
      for (std::size_t k = 0; k < 8; ++k)
        for (int c = 0; c < 3; ++c) add(k < v.size() ? csv_field(v[k][c]) : "");
    } else if (v.is_array()) {
      for (const OrderedJson& c : v) add(csv_field(c));
    } else {
      add(csv_field(v));
    }
  }
  return r + "\n";
}

}  // namespace ph
