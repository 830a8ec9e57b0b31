#include "core/grasp_json.hpp"

#include <cmath>

#include "core/rod_json.hpp"
#include "core/validation.hpp"

namespace ph::gripper {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

#define PH_TRY(expr) \
  if (auto e_ = (expr)) return *e_

// An optional number j[key] within [lo, hi] (unit for the message), into out.
std::optional<Error> number(const Json& j, const std::string& path, const char* key, double& out, double lo, double hi, const char* unit) {
  if (!j.contains(key)) return std::nullopt;
  const std::string p = path.empty() ? key : path + "." + key;
  Result<double> v = read_number(j[key], p);
  if (!v) return v.error();
  if (!(*v >= lo && *v <= hi)) return Error{p, format_number(*v), "must be from " + format_number(lo) + " to " + format_number(hi) + " " + unit};
  out = *v;
  return std::nullopt;
}

std::optional<Error> required(const Json& j, const std::string& path, const char* key, double& out, double lo, double hi, const char* unit) {
  if (!j.contains(key)) return Error{path + "." + key, "missing", "is required"};
  return number(j, path, key, out, lo, hi, unit);
}

Result<FingerSpec> read_finger(const Json& j, const std::string& path, const ActuatorLoader& load) {
  PH_TRY(check_fields(j, path, {"name", "azimuth_deg", "actuator", "segments", "thickness", "width", "fsr"}, {"name", "azimuth_deg"}));
  FingerSpec f;
  if (!j["name"].is_string() || j["name"].get<std::string>().empty() || j["name"].get<std::string>().size() > 60)
    return Error{path + ".name", show(j["name"]), "must be a string of 1 to 60 characters"};
  f.name = j["name"].get<std::string>();
  double az = 0;
  PH_TRY(required(j, path, "azimuth_deg", az, -360, 360, "degrees"));
  f.azimuth = az * kDeg;
  if (j.contains("actuator") == j.contains("segments")) return Error{path, "", "needs exactly one of \"actuator\" (a preset's path) and \"segments\""};
  Json segs;
  if (j.contains("actuator")) {
    if (!j["actuator"].is_string()) return Error{path + ".actuator", show(j["actuator"]), "must be the path of an actuator preset"};
    if (!load) return Error{path + ".actuator", show(j["actuator"]), "cannot be read here: give the \"segments\" inline"};
    Result<Json> a = load(j["actuator"].get<std::string>());
    if (!a) return Error{path + ".actuator", "", a.error().message()};
    if (!a->is_object() || !a->contains("segments")) return Error{path + ".actuator", show(j["actuator"]), "the preset has no \"segments\""};
    segs = (*a)["segments"];
  } else {
    segs = j["segments"];
  }
  Result<std::vector<RodSegment>> s = segments_from_json(segs, path + ".segments");
  if (!s) return s.error();
  f.segments = *s;
  for (std::size_t k = 0; k < f.segments.size(); ++k)
    if (f.segments[k].chambers.size() != 1 || std::abs(f.segments[k].chambers[0].angle - kRodPi) > 1e-9)
      return Error{path + ".segments[" + std::to_string(k) + "]", "", "a gripper phalange has one chamber on its outer side (angle pi)"};
  double L = 0;
  for (const RodSegment& seg : f.segments) L += seg.length;
  if (L > 0.3) return Error{path + ".segments", format_rounded(L, 6) + " m long", "a gripper finger is at most 0.3 m long"};
  if (f.segments.size() > 8) return Error{path + ".segments", std::to_string(f.segments.size()) + " phalanges", "a gripper finger has at most 8"};
  PH_TRY(number(j, path, "thickness", f.thickness, 1e-4, 0.1, "m"));
  PH_TRY(number(j, path, "width", f.width, 1e-4, 0.1, "m"));
  f.fsr_at = 0.6 * L;
  if (j.contains("fsr")) {
    const Json& s2 = j["fsr"];
    PH_TRY(check_fields(s2, path + ".fsr", {"at", "diameter"}, {"at"}));
    PH_TRY(number(s2, path + ".fsr", "at", f.fsr_at, 0.0, L, "m (along the finger)"));
    PH_TRY(number(s2, path + ".fsr", "diameter", f.fsr_diameter, 1e-3, 0.05, "m"));
  }
  return f;
}

Result<GripperSpec> read_gripper(const Json& j, const ActuatorLoader& load) {
  PH_TRY(check_fields(j, "gripper", {"name", "palm", "fingers"}, {"fingers"}));
  GripperSpec g;
  if (j.contains("name")) {
    if (!j["name"].is_string()) return Error{"gripper.name", show(j["name"]), "must be a string"};
    g.name = j["name"].get<std::string>();
  }
  if (j.contains("palm")) {
    const Json& p = j["palm"];
    PH_TRY(check_fields(p, "gripper.palm", {"radius", "slide"}, {}));
    PH_TRY(number(p, "gripper.palm", "radius", g.palm_radius, 1e-3, 0.5, "m"));
    if (p.contains("slide")) {
      const Json& s = p["slide"];
      if (!s.is_array() || s.size() != 2) return Error{"gripper.palm.slide", show(s), "must be [min, max] in m"};
      Result<double> lo = read_number(s[0], "gripper.palm.slide[0]"), hi = read_number(s[1], "gripper.palm.slide[1]");
      if (!lo) return lo.error();
      if (!hi) return hi.error();
      if (!(*lo >= 0 && *lo < *hi && *hi <= g.palm_radius)) return Error{"gripper.palm.slide", show(s), "must be 0 <= min < max <= the palm's radius"};
      g.slide_min = *lo, g.slide_max = *hi;
    }
  }
  if (g.slide_max > g.palm_radius)
    return Error{"gripper.palm.radius", format_number(g.palm_radius), "must reach the slides' outer end (" + format_number(g.slide_max) + " m)"};
  const Json& f = j["fingers"];
  if (!f.is_array() || f.empty() || f.size() > 8) return Error{"gripper.fingers", show(f), "must be an array of 1 to 8 fingers"};
  for (std::size_t i = 0; i < f.size(); ++i) {
    Result<FingerSpec> fs = read_finger(f[i], "gripper.fingers[" + std::to_string(i) + "]", load);
    if (!fs) return fs.error();
    g.fingers.push_back(*fs);
  }
  return g;
}

Result<CapSpec> read_cap(const Json& j) {
  PH_TRY(check_fields(j, "cap", {"shape", "diameter", "height", "rim_angle_deg", "depth", "contour", "flesh", "stem_stiffness"}, {"shape", "depth"}));
  CapSpec c;
  const Json& s = j["shape"];
  if (s == "sphere") c.shape = CapShape::sphere;
  else if (s == "ellipsoid") c.shape = CapShape::ellipsoid;
  else if (s == "contour") c.shape = CapShape::contour;
  else return Error{"cap.shape", show(s), "must be \"sphere\", \"ellipsoid\" or \"contour\""};
  PH_TRY(required(j, "cap", "depth", c.depth, 1e-3, 1.0, "m (the widest point below the palm)"));
  if (c.shape == CapShape::contour) {
    if (j.contains("diameter") || j.contains("height") || j.contains("rim_angle_deg")) return Error{"cap", "", "a contour cap takes its size from \"contour\""};
    if (!j.contains("contour")) return Error{"cap.contour", "missing", "is required for a contour cap"};
    const Json& pts = j["contour"];
    if (!pts.is_array() || pts.size() < 3 || pts.size() > 4096) return Error{"cap.contour", show(pts), "must be 3 to 4096 [rho, z] points"};
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::string p = "cap.contour[" + std::to_string(i) + "]";
      if (!pts[i].is_array() || pts[i].size() != 2) return Error{p, show(pts[i]), "must be [rho, z] in m"};
      Result<double> r = read_number(pts[i][0], p + "[0]"), z = read_number(pts[i][1], p + "[1]");
      if (!r) return r.error();
      if (!z) return z.error();
      if (std::abs(*r) > 0.5 || std::abs(*z) > 0.5) return Error{p, show(pts[i]), "must be within 0.5 m"};
      c.contour.emplace_back(*r, *z);
    }
    Result<CapProfile> shape = contour_cap(c.contour);  // the contour's own checks, named under cap.
    if (!shape) return Error{"cap." + shape.error().field, shape.error().value, shape.error().reason};
  } else {
    if (j.contains("contour")) return Error{"cap.contour", "", "is only for a contour cap"};
    PH_TRY(required(j, "cap", "diameter", c.diameter, 1e-3, 0.5, "m"));
    c.height = 0.5 * c.diameter;
    if (c.shape == CapShape::ellipsoid) {
      PH_TRY(required(j, "cap", "height", c.height, 1e-4, 0.5, "m (the vertical semi-axis)"));
    } else if (j.contains("height")) return Error{"cap.height", show(j["height"]), "is only for an ellipsoidal cap (a sphere's is its radius)"};
    double rim = c.rim_angle / kDeg;
    PH_TRY(number(j, "cap", "rim_angle_deg", rim, 95.0, 175.0, "degrees from the top (past 90: the rim curls under)"));
    c.rim_angle = rim * kDeg;
  }
  if (j.contains("flesh")) {
    const Json& f = j["flesh"];
    PH_TRY(check_fields(f, "cap.flesh", {"contact_stiffness", "creep_stiffness", "creep_time"}, {}));
    PH_TRY(number(f, "cap.flesh", "contact_stiffness", c.contact_stiffness, 1e3, 1e8, "N/m per m"));
    PH_TRY(number(f, "cap.flesh", "creep_stiffness", c.creep_stiffness, 1.0, 1e7, "N/m"));
    PH_TRY(number(f, "cap.flesh", "creep_time", c.creep_time, 0.01, 1e4, "s"));
  }
  PH_TRY(number(j, "cap", "stem_stiffness", c.stem_stiffness, 1.0, 1e6, "N/m"));
  return c;
}

Result<ControlSpec> read_control(const Json& j) {
  PH_TRY(check_fields(j, "control", {"mode", "shape_bound", "force_band", "shape_period", "force_setpoint", "setpoints", "kp", "ki", "regulator_lag", "regulator_step", "fsr_lag", "dt", "duration"}, {}));
  ControlSpec c;
  if (j.contains("mode")) {
    const Json& m = j["mode"];
    if (m == "optimal") c.mode = ControlMode::optimal;
    else if (m == "thesis") c.mode = ControlMode::thesis;
    else return Error{"control.mode", show(m), "must be \"optimal\" (the pressures chosen for the shape under contact) or \"thesis\" (5.5.2's regulation)"};
  }
  PH_TRY(number(j, "control", "shape_bound", c.shape_bound, 1e-4, 1.0, "(a fraction of the finger's length)"));
  PH_TRY(number(j, "control", "force_band", c.force_band, 1e-3, 1.0, "(a fraction of the set point)"));
  PH_TRY(number(j, "control", "shape_period", c.shape_period, 0.0, 120.0, "s"));
  PH_TRY(number(j, "control", "force_setpoint", c.force_setpoint, 1e-3, 20.0, "N"));
  if (j.contains("setpoints")) {
    const Json& m = j["setpoints"];
    if (m == "optimal") c.equal_setpoints = false;
    else if (m == "equal") c.equal_setpoints = true;
    else return Error{"control.setpoints", show(m), "must be \"optimal\" (chosen with the pressures, their mean force_setpoint) or \"equal\" (every finger at force_setpoint)"};
  }
  PH_TRY(number(j, "control", "kp", c.kp, 0.0, 10.0, "(per relative force error)"));
  PH_TRY(number(j, "control", "ki", c.ki, 0.0, 100.0, "1/s"));
  PH_TRY(number(j, "control", "regulator_lag", c.regulator_lag, 1e-4, 10.0, "s"));
  PH_TRY(number(j, "control", "regulator_step", c.regulator_step, 0.0, 1e5, "Pa"));
  if (c.regulator_step > 0 && c.regulator_step < 1.0)
    return Error{"control.regulator_step", format_number(c.regulator_step), "must be 0 (no steps) or at least 1 Pa"};
  PH_TRY(number(j, "control", "fsr_lag", c.fsr_lag, 1e-4, 10.0, "s"));
  PH_TRY(number(j, "control", "dt", c.dt, 1e-4, 0.1, "s"));
  PH_TRY(number(j, "control", "duration", c.duration, 0.0, 120.0, "s"));
  if (c.duration / c.dt > 5000) return Error{"control.duration", format_number(c.duration), "is more than 5000 steps of control.dt"};
  return c;
}

Result<ApproachSpec> read_approach(const Json& j) {
  PH_TRY(check_fields(j, "approach", {"speed", "boundary", "dt", "tolerance", "max_steps", "kappa_headroom"}, {}));
  ApproachSpec a;
  PH_TRY(number(j, "approach", "speed", a.speed, 1e-3, 10.0, "m/s"));
  PH_TRY(number(j, "approach", "boundary", a.boundary, 1e-6, 0.1, "m"));
  PH_TRY(number(j, "approach", "dt", a.dt, 1e-5, 0.1, "s"));
  PH_TRY(number(j, "approach", "tolerance", a.tolerance, 1e-7, 0.01, "m"));
  double steps = a.max_steps;
  PH_TRY(number(j, "approach", "max_steps", steps, 1, 20000, "steps"));
  if (steps != std::floor(steps)) return Error{"approach.max_steps", format_number(steps), "must be a whole number"};
  a.max_steps = static_cast<int>(steps);
  PH_TRY(number(j, "approach", "kappa_headroom", a.kappa_headroom, 0.0, 10.0, ""));
  return a;
}

Result<PushSpec> read_push(const Json& j, double duration) {
  PH_TRY(check_fields(j, "push", {"start", "duration", "force"}, {"start", "duration", "force"}));
  PushSpec p;
  PH_TRY(number(j, "push", "start", p.start, 0.0, duration, "s (within control.duration)"));
  PH_TRY(number(j, "push", "duration", p.duration, 0.0, duration, "s"));
  Result<Vec3> f = read_vec3(j["force"], "push.force");
  if (!f) return f.error();
  if (f->norm() > 20.0) return Error{"push.force", format_vec(*f), "must be at most 20 N"};
  if (std::abs(f->z()) > 0) return Error{"push.force", format_vec(*f), "must be horizontal (z = 0): the stem carries vertical loads"};
  p.force = *f;
  return p;
}

}  // namespace

bool is_grasp_scene(const Json& j) { return j.is_object() && j.contains("kind") && j["kind"] == "grasp"; }

Result<GraspScene> grasp_scene_from_json(const Json& j, const ActuatorLoader& load) {
  if (!j.is_object()) return Error{"", show(j), "a grasp scene must be a JSON object"};
  if (!is_grasp_scene(j)) return Error{"kind", j.contains("kind") ? show(j["kind"]) : "missing", "must be \"grasp\" (an arm's scene opens as a scene, not here)"};
  PH_TRY(check_fields(j, "", {"version", "kind", "name", "description", "gripper", "cap", "control", "approach", "push"}, {"version", "kind", "gripper", "cap"}));
  if (j["version"] != 1) return Error{"version", show(j["version"]), "must be 1"};
  GraspScene s;
  if (j.contains("name")) {
    if (!j["name"].is_string() || j["name"].get<std::string>().size() > 200) return Error{"name", show(j["name"]), "must be a string of at most 200 characters"};
    s.name = j["name"].get<std::string>();
  }
  Result<GripperSpec> g = Error{"gripper", show(j["gripper"]), "must be an object or the path of a gripper file"};
  if (j["gripper"].is_string()) {  // a gripper file; its own paths are relative to it
    const std::string path = j["gripper"].get<std::string>();
    if (!load) return Error{"gripper", show(j["gripper"]), "cannot be read here: give the gripper inline"};
    Result<Json> gj = load(path);
    if (!gj) return Error{"gripper", "", gj.error().message()};
    const std::size_t slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    const ActuatorLoader nested = [&](const std::string& p) { return load(p.empty() || p[0] == '/' ? p : dir + p); };
    g = read_gripper(*gj, nested);
    if (!g) g = Error{"gripper (" + path + ")", "", g.error().message()};
  } else if (j["gripper"].is_object()) {
    g = read_gripper(j["gripper"], load);
  }
  if (!g) return g.error();
  s.gripper = *g;
  Result<CapSpec> c = read_cap(j["cap"]);
  if (!c) return c.error();
  s.cap = *c;
  if (j.contains("control")) {
    Result<ControlSpec> ctl = read_control(j["control"]);
    if (!ctl) return ctl.error();
    s.control = *ctl;
  }
  if (j.contains("approach")) {
    Result<ApproachSpec> a = read_approach(j["approach"]);
    if (!a) return a.error();
    s.approach = *a;
  }
  if (j.contains("push") && !j["push"].is_null()) {
    Result<PushSpec> p = read_push(j["push"], s.control.duration);
    if (!p) return p.error();
    if (p->start + p->duration + 2.0 > s.control.duration)
      return Error{"push", "", "must end at least 2 s before control.duration (" + format_number(s.control.duration) + " s): the hold is judged from 2 s after it"};
    s.push = *p;
  }
  return s;
}

OrderedJson grasp_summary_json(const GraspScene& scene, const GraspResult& r) {
  OrderedJson j;
  j["name"] = scene.name;
  j["holds"] = r.holds;
  j["messages"] = r.messages;
  j["causes"] = r.causes;
  j["approach_clear"] = r.approach_clear;
  j["force_setpoint"] = scene.control.force_setpoint;
  j["mode"] = control_mode_name(scene.control.mode);
  j["setpoints"] = scene.control.mode == ControlMode::optimal && !scene.control.equal_setpoints ? "optimal" : "equal";
  j["shape_bound"] = scene.control.shape_bound;
  j["force_band"] = scene.control.force_band;
  j["settle_from"] = r.settle_from;
  OrderedJson fingers = OrderedJson::array();
  for (const FingerResult& f : r.fingers) {
    OrderedJson o;
    o["name"] = f.name;
    o["length"] = f.length;
    o["pressures"] = f.pressures;
    OrderedJson goal_p = OrderedJson::array();
    for (const SegmentInverse& s : f.goal.pressures.segments) goal_p.push_back(s.pressures.empty() ? 0.0 : s.pressures[0]);
    o["goal_pressures"] = goal_p;
    o["conformity_error"] = f.goal.conformity_max + f.goal.margin;  // to the cap's own offset path: at most this
    o["conformity_mean"] = f.goal.conformity_mean + f.goal.margin;
    o["margin"] = f.goal.margin;
    o["setpoint"] = f.setpoint;  // its FSR's set point at the end (N)
    o["contact_force"] = f.contact_force;
    o["total_contact_force"] = f.total_contact_force;
    o["reachable"] = f.reachable;
    o["in_range"] = f.in_range;
    o["max_force_deviation"] = f.max_force_deviation_after_push;
    o["achieved_error"] = f.achieved_error;
    o["achieved_error_relative"] = f.length > 0 ? f.achieved_error / f.length : 0.0;
    o["best_error"] = f.best_error ? OrderedJson(*f.best_error) : OrderedJson(nullptr);  // only where the shape failed its bound (optimal mode)
    o["shape_bound"] = scene.control.shape_bound * f.length;
    o["hold_pressures"] = f.hold_pressures;
    o["regulation_direction"] = f.regulation_direction;
    if (f.optimum) {
      o["optimum"] = {{"pressures", f.optimum->pressures},
                      {"error", f.optimum->error},
                      {"fsr", f.optimum->fsr},
                      {"force_met", f.optimum->force_met},
                      {"start_pressures", f.optimum->start_pressures},
                      {"start_error", f.optimum->start_error},
                      {"equivalent_error", f.optimum->equivalent_error},
                      {"iterations", f.optimum->iterations},
                      {"evaluations", f.optimum->evaluations}};
    } else {
      o["optimum"] = nullptr;
    }
    o["max_penetration"] = f.max_penetration;
    o["approach"] = {{"converged", f.approach.converged},
                     {"time", f.approach.frames.back().t},
                     {"steps", f.approach.frames.size() - 1},
                     {"min_clearance", f.approach.min_clearance},
                     {"kappa_max", f.approach.kappa_max},
                     {"constrained_steps", f.approach.constrained_steps}};
    OrderedJson bend = OrderedJson::array(), goal_k = OrderedJson::array();
    for (double b : f.contact.bend) bend.push_back(b);
    for (const SegmentInverse& s : f.goal.pressures.segments) goal_k.push_back(s.equivalent_curvature(1));
    o["bend"] = bend;
    o["goal_curvature"] = goal_k;
    OrderedJson tracking = OrderedJson::array();
    for (std::size_t k = 0; k < f.goal.pressures.segments.size(); ++k)
      tracking.push_back({{"phalange", k}, {"reference", f.goal.pressures.segments[k].equivalent_curvature(1)}, {"achieved", k < f.contact.bend.size() ? f.contact.bend[k] : 0.0}});
    o["curvature_tracking"] = tracking;
    fingers.push_back(o);
  }
  j["fingers"] = fingers;
  const GraspSample& last = r.samples.back();
  j["cap_shift"] = {last.cap_shift.x(), last.cap_shift.y()};
  OrderedJson rated = OrderedJson::array();
  for (const RatedLoad& l : r.rated_load)
    rated.push_back({{"direction_deg", l.angle * 180.0 / kRodPi}, {"load", l.load}, {"limit", l.limit}});
  j["rated_load"] = rated;
  return j;
}

}  // namespace ph::gripper
