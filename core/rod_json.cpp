#include "core/rod_json.hpp"

#include <cmath>

#include "core/actuation.hpp"
#include "core/shape_error.hpp"
#include "core/validation.hpp"

namespace ph {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A number at j[key] within [lo, hi] (physical ranges: beyond them the model means nothing and the
// arithmetic over- or underflows). `open_lo` refuses lo itself.
Result<double> ranged(const Json& j, const std::string& path, double lo, double hi, const char* unit, bool open_lo = false) {
  Result<double> r = read_number(j, path);
  if (!r) return r;
  if ((open_lo ? *r <= lo : *r < lo) || *r > hi)
    return Error{path, format_number(*r),
                 std::string("must be ") + (open_lo ? "above " : "from ") + format_number(lo) + (open_lo ? " and at most " : " to ") +
                     format_number(hi) + (*unit ? std::string(" ") + unit : std::string())};
  return r;
}

Result<double> length_field(const Json& j, const std::string& path) { return ranged(j, path, 0.0, 1.0, "m", true); }

// A chamber's Psi and its void's second moment about the neutral layer, from its geometry.
struct ChamberGeometry {
  double moment_arm = 0.0, void_I = 0.0;
  bool has_void = false;
  double width = 0.0, top = 0.0, bottom = 0.0;  // the void's extent across and above the neutral layer
};

Result<ChamberGeometry> chamber_geometry(const Json& j, const std::string& path) {
  ChamberGeometry g;
  if (j.contains("moment_arm")) {
    if (j.contains("shape")) return Error{path + ".shape", "", "give either moment_arm or a shape, not both"};
    if (auto e = check_fields(j, path, {"angle", "moment_arm"}, {})) return *e;
    Result<double> m = ranged(j["moment_arm"], path + ".moment_arm", 0.0, 1.0, "m^3", true);
    if (!m) return m.error();
    g.moment_arm = *m;
    return g;
  }
  if (!j.contains("shape")) return Error{path, "", "needs moment_arm (m^3) or a shape (\"circular\" or \"rectangular\")"};
  if (!j["shape"].is_string()) return Error{path + ".shape", show(j["shape"]), "must be \"circular\" or \"rectangular\""};
  const std::string shape = j["shape"].get<std::string>();
  if (shape == "circular") {
    if (auto e = check_fields(j, path, {"shape", "radius", "edge_distance", "angle"}, {"radius", "edge_distance"})) return *e;
    Result<double> r = length_field(j["radius"], path + ".radius");
    if (!r) return r.error();
    Result<double> d = ranged(j["edge_distance"], path + ".edge_distance", 0.0, 1.0, "m");
    if (!d) return d.error();
    g.moment_arm = moment_arm_circular(*r, *d);  // [4.1]
    g.width = 2 * *r, g.bottom = *d, g.top = *d + 2 * *r;
    const double A = kPi * *r * *r;
    g.void_I = parallel_axis(0.25 * kPi * std::pow(*r, 4), A, *d + *r);  // [4.5]
  } else if (shape == "rectangular") {
    if (auto e = check_fields(j, path, {"shape", "width", "height", "offset", "angle"}, {"width", "height", "offset"})) return *e;
    Result<double> a = length_field(j["width"], path + ".width");
    if (!a) return a.error();
    Result<double> H = length_field(j["height"], path + ".height");
    if (!H) return H.error();
    Result<double> e = ranged(j["offset"], path + ".offset", 0.0, 1.0, "m");
    if (!e) return e.error();
    g.moment_arm = moment_arm_rectangular(*a, *H, *e);  // [5.4]
    g.width = *a, g.bottom = *e, g.top = *e + *H;
    g.void_I = parallel_axis(*a * std::pow(*H, 3) / 12.0, *a * *H, *e + 0.5 * *H);  // [4.5]
  } else {
    return Error{path + ".shape", show(j["shape"]), "must be \"circular\" or \"rectangular\""};
  }
  g.has_void = true;
  return g;
}

Result<double> pressure_field(const Json& j, const std::string& path) { return ranged(j, path, -1e7, 1e8, "Pa"); }

Result<double> young_modulus(const Json& j, const std::string& path, double& nu) {
  if (j.contains("E") == j.contains("material")) return Error{path, "", "needs exactly one of E (Pa) or material"};
  if (j.contains("E")) return ranged(j["E"], path + ".E", 0.0, 1e12, "Pa", true);
  const Json& m = j["material"];
  const std::string mp = path + ".material";
  if (auto e = check_fields(m, mp, {"name", "note", "E", "yeoh_C1", "nu"}, {})) return *e;
  for (const char* key : {"name", "note"})
    if (m.contains(key) && !m[key].is_string()) return Error{mp + "." + key, show(m[key]), "must be a string"};
  if (m.contains("nu")) {
    if (j.contains("nu")) return Error{mp + ".nu", "", "is given twice (also as " + path + ".nu): give one"};
    Result<double> n = ranged(m["nu"], mp + ".nu", -0.99, 0.4999, "");
    if (!n) return n.error();
    nu = *n;
  }
  if (m.contains("E") && m.contains("yeoh_C1")) return Error{mp, "", "give E or yeoh_C1 (with nu), not both"};
  if (m.contains("E")) return ranged(m["E"], mp + ".E", 0.0, 1e12, "Pa", true);
  if (!m.contains("yeoh_C1")) return Error{mp, "", "needs E (Pa) or yeoh_C1 (Pa) with nu"};
  if (!m.contains("nu") && !j.contains("nu")) return Error{mp + ".nu", "", "is required with yeoh_C1 (E = 4 C1 (1 + nu))"};
  Result<double> c1 = ranged(m["yeoh_C1"], mp + ".yeoh_C1", 0.0, 1e11, "Pa", true);
  if (!c1) return c1.error();
  return young_from_yeoh(*c1, nu);  // [5.1-5.3]
}

Result<RodSegment> segment_from_json(const Json& j, const std::string& path) {
  if (auto e = check_fields(j, path, {"name", "length", "E", "material", "nu", "I", "cross_section", "moment_arm", "chamber", "pressure",
                                      "chambers", "pressures", "pressure_range"},
                            {"length"}))
    return *e;
  if (j.contains("name") && !j["name"].is_string()) return Error{path + ".name", show(j["name"]), "must be a string"};
  RodSegment s;
  Result<double> L = ranged(j["length"], path + ".length", 1e-6, 100.0, "m");
  if (!L) return L.error();
  s.length = *L;
  if (j.contains("nu")) {
    Result<double> n = ranged(j["nu"], path + ".nu", -0.99, 0.4999, "");
    if (!n) return n.error();
    s.poisson = *n;
  }
  Result<double> E = young_modulus(j, path, s.poisson);
  if (!E) return E.error();
  s.E = *E;
  // chambers
  const int kinds = j.contains("moment_arm") + j.contains("chamber") + j.contains("chambers");
  if (kinds > 1) return Error{path, "", "give one of moment_arm, chamber or chambers"};
  std::vector<ChamberGeometry> geometry;
  if (j.contains("moment_arm") || j.contains("chamber")) {
    if (j.contains("pressures")) return Error{path + ".pressures", "", "goes with chambers; a single chamber takes pressure"};
    Chamber c;
    if (j.contains("moment_arm")) {
      Result<double> m = ranged(j["moment_arm"], path + ".moment_arm", 0.0, 1.0, "m^3", true);
      if (!m) return m.error();
      c.moment_arm = *m;
      geometry.push_back({});
    } else {
      const Json& cj = j["chamber"];
      if (!cj.is_object()) return Error{path + ".chamber", show(cj), "must be an object"};
      Result<ChamberGeometry> g = chamber_geometry(cj, path + ".chamber");
      if (!g) return g.error();
      if (cj.contains("angle")) {
        Result<double> a = ranged(cj["angle"], path + ".chamber.angle", -10.0, 10.0, "rad");
        if (!a) return a.error();
        c.angle = *a;
      }
      c.moment_arm = g->moment_arm;
      geometry.push_back(*g);
    }
    if (j.contains("pressure")) {
      Result<double> p = pressure_field(j["pressure"], path + ".pressure");
      if (!p) return p.error();
      c.pressure = *p;
    }
    s.chambers = {c};
  } else if (j.contains("chambers")) {
    const Json& cs = j["chambers"];
    if (!cs.is_array() || cs.empty() || cs.size() > 8) return Error{path + ".chambers", show(cs), "must be an array of 1 to 8 chambers"};
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const std::string cp = path + ".chambers[" + std::to_string(k) + "]";
      if (!cs[k].is_object()) return Error{cp, show(cs[k]), "must be an object"};
      if (!cs[k].contains("angle")) return Error{cp + ".angle", "", "is required (rad, from +y toward +z)"};
      Result<ChamberGeometry> g = chamber_geometry(cs[k], cp);
      if (!g) return g.error();
      Result<double> a = ranged(cs[k]["angle"], cp + ".angle", -10.0, 10.0, "rad");
      if (!a) return a.error();
      s.chambers.push_back(Chamber{*a, g->moment_arm, 0.0});
      geometry.push_back(*g);
    }
    if (j.contains("pressure")) return Error{path + ".pressure", "", "goes with a single chamber; chambers take pressures"};
    if (j.contains("pressures")) {
      const Json& ps = j["pressures"];
      if (!ps.is_array() || ps.size() != cs.size())
        return Error{path + ".pressures", show(ps), "must be an array of " + std::to_string(cs.size()) + " pressures (Pa), one per chamber"};
      for (std::size_t k = 0; k < ps.size(); ++k) {
        Result<double> p = pressure_field(ps[k], path + ".pressures[" + std::to_string(k) + "]");
        if (!p) return p.error();
        s.chambers[k].pressure = *p;
      }
    }
  } else if (j.contains("pressure") || j.contains("pressures")) {
    return Error{path, "", "has a pressure but no chamber (moment_arm, chamber or chambers)"};
  }
  // second moment
  if (j.contains("I") == j.contains("cross_section")) return Error{path, "", "needs exactly one of I (m^4) or cross_section"};
  if (j.contains("I")) {
    Result<double> I = ranged(j["I"], path + ".I", 0.0, 1.0, "m^4", true);
    if (!I) return I.error();
    s.I = *I;
  } else {
    const Json& x = j["cross_section"];
    const std::string xp = path + ".cross_section";
    if (auto e = check_fields(x, xp, {"width", "height"}, {"width", "height"})) return *e;
    Result<double> b = length_field(x["width"], xp + ".width");
    if (!b) return b.error();
    Result<double> h = length_field(x["height"], xp + ".height");
    if (!h) return h.error();
    double I = parallel_axis(*b * std::pow(*h, 3) / 12.0, *b * *h, 0.5 * *h);  // b h^3 / 3 about the bottom layer [4.5]
    // The chamber must lie inside the section, above the inextensible bottom layer, on the side
    // opposite the bending (angle pi): the finger layout the void subtraction assumes.
    for (std::size_t k = 0; k < geometry.size(); ++k) {
      const ChamberGeometry& g = geometry[k];
      const std::string cp = j.contains("chamber") ? path + ".chamber" : path + ".chambers[" + std::to_string(k) + "]";
      if (!g.has_void) return Error{cp, "", "needs its shape (not only moment_arm) with cross_section, to subtract its void"};
      if (s.chambers[k].angle != kPi && std::abs(s.chambers[k].angle - kPi) > 1e-12)
        return Error{cp + ".angle", format_number(s.chambers[k].angle), "must be pi with cross_section (the chamber above the inextensible layer)"};
      if (!(g.width < *b)) return Error{cp, "width " + format_number(g.width) + " m", "must be narrower than the section's width " + format_number(*b) + " m"};
      if (!(g.bottom > 0.0)) return Error{cp, "offset " + format_number(g.bottom) + " m", "must leave an inextensible layer below it (offset > 0)"};
      if (!(g.top < *h)) return Error{cp, "top at " + format_number(g.top) + " m", "must stay below the section's height " + format_number(*h) + " m"};
      I -= g.void_I;
    }
    if (!(I > 0.0)) return Error{xp, format_number(I) + " m^4 after the chamber voids", "leaves no material: the chambers do not fit the section"};
    s.I = I;
  }
  if (j.contains("pressure_range")) {
    const Json& r = j["pressure_range"];
    if (!r.is_array() || r.size() != 2) return Error{path + ".pressure_range", show(r), "must be [min, max] in Pa"};
    Result<double> lo = pressure_field(r[0], path + ".pressure_range[0]");
    if (!lo) return lo.error();
    Result<double> hi = pressure_field(r[1], path + ".pressure_range[1]");
    if (!hi) return hi.error();
    s.pressure_min = *lo, s.pressure_max = *hi;
  }
  return s;
}

OrderedJson points_json(const std::vector<Vec3>& p) {
  OrderedJson a = OrderedJson::array();
  for (const Vec3& v : p) a.push_back(vec_json(v));
  return a;
}

OrderedJson vec2_json(const Eigen::Vector2d& v) { return OrderedJson::array({v.x(), v.y()}); }

std::optional<Error> read_bool(const Json& j, const char* key, bool& out) {
  if (!j.contains(key)) return std::nullopt;
  if (!j[key].is_boolean()) return Error{key, show(j[key]), "must be true or false"};
  out = j[key].get<bool>();
  return std::nullopt;
}

std::optional<Error> read_steps(const Json& j, const char* key, int lo, int hi, int& out) {
  if (!j.contains(key)) return std::nullopt;
  Result<double> r = read_number(j[key], key);
  if (!r) return r.error();
  if (*r != std::floor(*r) || *r < lo || *r > hi)
    return Error{key, format_number(*r), "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi)};
  out = static_cast<int>(*r);
  return std::nullopt;
}

const std::vector<std::string> kLoadFields = {"tip_force", "tip_moment", "line_density", "gravity"};

std::vector<std::string> fields(std::vector<std::string> base) {
  base.insert(base.end(), kLoadFields.begin(), kLoadFields.end());
  return base;
}

}  // namespace

Result<std::vector<RodSegment>> segments_from_json(const Json& j, const std::string& path) {
  if (!j.is_array() || j.empty() || j.size() > 16) return Error{path, show(j), "must be an array of 1 to 16 segments"};
  std::vector<RodSegment> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    Result<RodSegment> s = segment_from_json(j[i], path + "[" + std::to_string(i) + "]");
    if (!s) return s.error();
    out.push_back(*s);
  }
  if (auto e = validate_segments(out)) return *e;
  return out;
}

OrderedJson segments_to_json(const std::vector<RodSegment>& segments) {
  OrderedJson a = OrderedJson::array();
  for (const RodSegment& g : segments) {
    OrderedJson s;
    s["length"] = g.length;
    s["E"] = g.E;
    s["nu"] = g.poisson;
    s["I"] = g.I;
    if (!g.chambers.empty()) {
      OrderedJson cs = OrderedJson::array(), ps = OrderedJson::array();
      for (const Chamber& c : g.chambers) {
        cs.push_back({{"angle", c.angle}, {"moment_arm", c.moment_arm}});
        ps.push_back(c.pressure);
      }
      s["chambers"] = cs;
      s["pressures"] = ps;
    }
    s["pressure_range"] = {g.pressure_min, g.pressure_max};
    a.push_back(s);
  }
  return a;
}

Result<RodLoads> loads_from_json(const Json& j) {
  RodLoads l;
  const auto vec = [&](const char* key, double bound, const char* unit, Vec3& out) -> std::optional<Error> {
    if (!j.contains(key)) return std::nullopt;
    Result<Vec3> v = read_vec3(j[key], key);
    if (!v) return v.error();
    if (v->cwiseAbs().maxCoeff() > bound)
      return Error{key, format_vec(*v), "must have components within ±" + format_number(bound) + " " + unit};
    out = *v;
    return std::nullopt;
  };
  if (auto e = vec("tip_force", 1e6, "N", l.tip_force)) return *e;
  if (auto e = vec("tip_moment", 1e6, "N m", l.tip_moment)) return *e;
  if (auto e = vec("gravity", 1e3, "m/s^2", l.gravity)) return *e;
  if (j.contains("line_density")) {
    Result<double> d = ranged(j["line_density"], "line_density", 0.0, 1e4, "kg/m");
    if (!d) return d.error();
    l.line_density = *d;
  }
  if (l.gravity.norm() > 0.0 && !(l.line_density > 0.0))
    return Error{"gravity", format_vec(l.gravity), "weighs nothing without line_density (kg/m): give it, or leave gravity out"};
  return l;
}

Result<MomentModel> moment_model_from_json(const Json& j) {
  if (!j.contains("moment_model")) return MomentModel::local;
  const Json& m = j["moment_model"];
  if (m == "local") return MomentModel::local;
  if (m == "cumulative") return MomentModel::cumulative;
  return Error{"moment_model", show(m), "must be \"local\" (a chamber bends its own segment) or \"cumulative\" (thesis [4.24])"};
}

std::optional<Error> text_fields(const Json& j) {
  for (const char* key : {"name", "description"})
    if (j.contains(key) && !j[key].is_string()) return Error{key, show(j[key]), "must be a string"};
  return std::nullopt;
}

// What both documents share: the segments, the loads and the moment model.
struct RodInput {
  std::vector<RodSegment> segments;
  RodLoads loads;
  MomentModel model = MomentModel::local;
};
Result<RodInput> rod_input_from_json(const Json& j) {
  RodInput in;
  Result<std::vector<RodSegment>> seg = segments_from_json(j["segments"]);
  if (!seg) return seg.error();
  in.segments = *seg;
  Result<RodLoads> loads = loads_from_json(j);
  if (!loads) return loads.error();
  in.loads = *loads;
  Result<MomentModel> model = moment_model_from_json(j);
  if (!model) return model.error();
  in.model = *model;
  return in;
}

Result<OrderedJson> eb_forward_json(const Json& j) {
  if (auto e = check_fields(j, "", fields({"name", "description", "segments", "moment_model", "steps_per_segment", "solver"}), {"segments"})) return *e;
  if (auto e = text_fields(j)) return *e;
  Result<RodInput> in = rod_input_from_json(j);
  if (!in) return in.error();
  const std::vector<RodSegment>* seg = &in->segments;
  const RodLoads* loads = &in->loads;
  const MomentModel* model = &in->model;
  RodOptions o;
  o.model = *model;
  if (auto e = read_steps(j, "steps_per_segment", 8, 10000, o.steps_per_segment)) return *e;
  std::string solver = "auto";
  if (j.contains("solver")) {
    if (!(j["solver"] == "auto" || j["solver"] == "planar" || j["solver"] == "spatial"))
      return Error{"solver", show(j["solver"]), "must be \"auto\", \"planar\" or \"spatial\""};
    solver = j["solver"].get<std::string>();
  }
  const bool planar = solver == "planar" || (solver == "auto" && is_planar_problem(*seg, *loads));
  Result<RodSolution> rod = planar ? solve_planar_rod(*seg, *loads, o) : solve_spatial_rod(*seg, *loads, o);
  if (!rod) return rod.error();
  Result<RodPhModel> ph = ph_model_of_rod(*rod);
  const double L = rod->s.back();
  std::vector<std::string> warnings;
  for (std::size_t i = 0; i < seg->size(); ++i)
    for (std::size_t k = 0; k < (*seg)[i].chambers.size(); ++k) {
      const double p = (*seg)[i].chambers[k].pressure;
      if (p < (*seg)[i].pressure_min || p > (*seg)[i].pressure_max)
        warnings.push_back("segments[" + std::to_string(i) + "]: pressure " + format_number(p) + " Pa lies outside its pressure_range");
    }
  {  // an axial compression beyond Euler's load: the solution may be an unstable (straight) equilibrium
    double ei = INFINITY;
    for (const RodSegment& g : *seg) ei = std::min(ei, bending_stiffness(g));
    const double compression = -loads->tip_force.dot(rotate(rod->frames.back(), Vec3::UnitX()));
    if (compression > kPi * kPi * ei / (4.0 * L * L))
      warnings.push_back("the tip force compresses the rod beyond Euler's buckling load pi^2 EI / 4 L^2 = " + format_rounded(kPi * kPi * ei / (4.0 * L * L), 4) +
                         " N: this equilibrium may be unstable");
  }
  OrderedJson out;
  out["solver"] = planar ? "planar" : "spatial";
  out["moment_model"] = moment_model_name(*model);
  out["length"] = L;
  out["backbone"] = points_json(rod->points);
  out["tip"] = {{"point", vec_json(rod->points.back())}, {"direction", vec_json(rotate(rod->frames.back(), Vec3::UnitX()))}};
  out["base_moment"] = vec_json(rod->base_moment);
  out["segment_curvature"] = points_json(rod->segment_curvature);
  if (ph) {
    out["control_points"] = points_json(ph->control_points);
    out["ph_error"] = ph->error.max;
    out["ph_error_mean"] = ph->error.mean;
    out["ph_error_tip"] = ph->error.tip;
    out["ph_error_percent"] = 100.0 * ph->error.max / L;
  } else {  // e.g. a rod closed into a full circle: no PH quintic has its tip pose and length
    out["control_points"] = nullptr;
    out["ph_error"] = nullptr;
    warnings.push_back("no PH model: " + ph.error().message());
  }
  out["steps_per_segment"] = static_cast<int>((rod->s.size() - 1) / seg->size());
  out["iterations"] = rod->iterations;
  out["warnings"] = warnings;
  return out;
}

Result<OrderedJson> eb_inverse_json(const Json& j) {
  if (auto e = check_fields(j, "", fields({"name", "description", "control_points", "segments", "moment_model", "compensate_load", "samples_per_segment"}),
                            {"control_points", "segments"}))
    return *e;
  if (auto e = text_fields(j)) return *e;
  Result<std::vector<Vec3>> P = read_points(j["control_points"], "control_points");
  if (!P) return P.error();
  if (P->size() < 2 || P->size() > 32) return Error{"control_points", std::to_string(P->size()) + " points", "must hold 2 to 32 points (a Bezier curve)"};
  for (std::size_t i = 0; i < P->size(); ++i)
    if ((*P)[i].cwiseAbs().maxCoeff() > 100.0) return Error{"control_points[" + std::to_string(i) + "]", format_vec((*P)[i]), "must lie within ±100 m"};
  Result<RodInput> in = rod_input_from_json(j);
  if (!in) return in.error();
  const std::vector<RodSegment>* seg = &in->segments;
  const RodLoads* loads = &in->loads;
  const MomentModel* model = &in->model;
  InverseOptions o;
  o.model = *model;
  if (auto e = read_bool(j, "compensate_load", o.compensate_load)) return *e;
  if (auto e = read_steps(j, "samples_per_segment", 2, 4096, o.samples_per_segment)) return *e;
  if (o.samples_per_segment % 2) return Error{"samples_per_segment", std::to_string(o.samples_per_segment), "must be even (Simpson's rule)"};
  Result<InverseSolution> inv = inverse_pressures(*P, *seg, *loads, o);
  if (!inv) return inv.error();
  const bool planar = inv->planar;
  const auto curvature = [&](const Eigen::Vector2d& k) { return planar ? OrderedJson(k.y()) : vec2_json(k); };
  OrderedJson out, kappa = OrderedJson::array(), pressures = OrderedJson::array(), segments = OrderedJson::array();
  for (const SegmentInverse& s : inv->segments) {
    kappa.push_back(curvature(s.equivalent_curvature));
    pressures.push_back(s.pressures);
    OrderedJson d;
    d["equivalent_curvature"] = curvature(s.equivalent_curvature);
    d["load_moment"] = curvature(s.load_moment);
    d["reachable"] = s.reachable;
    if (!s.required.empty()) d["required_pressures"] = s.required;
    d["pressures"] = s.pressures;
    d["achievable_curvature"] = curvature(s.achievable_curvature);
    segments.push_back(d);
  }
  out["equivalent_curvature"] = kappa;
  out["pressures"] = pressures;
  out["achievable"] = inv->achievable;
  out["messages"] = inv->messages;
  out["moment_model"] = moment_model_name(*model);
  out["compensate_load"] = o.compensate_load;
  if (o.compensate_load) {
    out["load_compensation"] = load_compensation_name(inv->load_compensation);
    out["load_iterations"] = inv->load_iterations;
    out["load_converged"] = inv->load_converged;
  }
  out["segments"] = segments;
  // What the forward model predicts for the commanded pressures under the loads, against the shape.
  RodOptions fo;
  fo.model = *model;
  Result<RodSolution> rod = solve_rod(with_pressures(*seg, *inv), *loads, fo);
  if (rod) {
    const ShapeError e = shape_error(bezier_points_at_arc_lengths(*P, rod->s), rod->points);
    out["predicted"] = {{"mean_error", e.mean}, {"max_error", e.max}, {"tip_error", e.tip}, {"backbone", points_json(rod->points)}};
  } else {
    out["predicted"] = {{"failed", rod.error().message()}};
    out["achievable"] = false;
    out["messages"].push_back("the forward model cannot check these pressures: " + rod.error().message());
  }
  return out;
}

}  // namespace ph
