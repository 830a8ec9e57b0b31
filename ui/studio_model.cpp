#include "ui/studio_model.hpp"

#include <algorithm>
#include <cmath>

#include "core/backbone.hpp"
#include "core/drag.hpp"
#include "core/gauss_lobatto.hpp"
#include "core/json_io.hpp"
#include "core/ph_curve.hpp"
#include "core/rod_json.hpp"
#include "core/scene_json.hpp"
#include "core/validation.hpp"

namespace ph::ui {
namespace {

constexpr int kSamples = 128;
constexpr std::size_t kMaxHistory = 200;   // undo depth
constexpr std::size_t kMaxTimeSamples = 4000;

double now_t(const Studio& s) { return s.run.planner.step * s.doc.scene.planner.dt; }  // the planner's next step
// The time of the arm on screen (the last step taken, t = 0 before any): the derived figures (tip error,
// clearance) are measured against the target and obstacles where they were then, as phstudio plan's.
double shown_t(const Studio& s) { return s.run.last ? s.run.last->t : now_t(s); }

// The rotation taking the arm's base direction to +x (the rod frame of core/rod.hpp): the smallest one,
// or a half turn about z when the direction is -x.
Eigen::Matrix3d to_rod_frame(const Vec3& direction) {
  const Vec3 d = direction.normalized();
  if (d.dot(Vec3::UnitX()) < -1.0 + 1e-12) return Eigen::AngleAxisd(3.14159265358979323846, Vec3::UnitZ()).toRotationMatrix();
  return Eigen::Quaterniond::FromTwoVectors(d, Vec3::UnitX()).toRotationMatrix();
}

Vec3 base_direction(const Studio& s) { return hodograph(s.doc.shape.curve, 0.0).normalized(); }

}  // namespace

Vec3 rod_to_world(const Studio& s, const Vec3& p) {
  const Vec3 base = s.derived.control_points.empty() ? Vec3::Zero() : s.derived.control_points.front();
  return base + to_rod_frame(base_direction(s)).transpose() * p;
}

std::vector<Vec3> rod_frame_control_points(const Studio& s, const Derived& d) {
  const Eigen::Matrix3d R = to_rod_frame(base_direction(s));
  std::vector<Vec3> P;
  for (const Vec3& p : d.control_points) P.push_back(R * (p - d.control_points.front()));
  if (!P.empty()) P.front() = Vec3::Zero();
  return P;
}

namespace {

void compute_pressures(Studio& s, Derived& d) {
  const Scene& sc = s.doc.scene;
  if (!sc.actuator) {
    d.pressure_note = "no actuator in this scene (add one in the Robot panel or the scene file)";
    return;
  }
  if (std::abs(d.length - d.prescribed_length) > 1e-6 * d.prescribed_length) {
    d.pressure_note = "the shape's length differs from the actuator's (free mode): no pressures";
    return;
  }
  Result<InverseSolution> inv = inverse_pressures(rod_frame_control_points(s, d), sc.actuator->segments, {});
  if (!inv) {
    d.pressure_note = inv.error().message();
    return;
  }
  d.pressures = *inv;
}

void record_time_sample(Studio& s) {
  TimeSample t;
  t.t = shown_t(s);
  t.energy = s.derived.energy;
  t.tip_error = s.derived.tip_error;
  t.clearance = s.derived.clearance.value_or(0.0);
  t.control_points = s.derived.control_points;
  if (s.derived.pressures)
    for (const SegmentInverse& g : s.derived.pressures->segments) t.pressures.insert(t.pressures.end(), g.pressures.begin(), g.pressures.end());
  s.run.history.push_back(std::move(t));
  if (s.run.history.size() > kMaxTimeSamples) s.run.history.erase(s.run.history.begin(), s.run.history.begin() + kMaxTimeSamples / 4);
}

ArmShape shape_from_curve(const PhCurve& c, bool from_planner) {
  return {c, gauss_lobatto_polygon(c, 5), from_planner};
}

}  // namespace

ArmShape planner_shape(const PlanStep& step, const PlannerState& state) {
  PhCurve c;
  c.origin = step.base;
  c.preimage = *state.rom.septic;
  return shape_from_curve(c, true);
}

Studio make_studio(const Scene& scene) {
  Studio s;
  s.doc.scene = scene;
  planner_reset(s);
  return s;
}

void planner_reset(Studio& s) {
  s.run.planner = initial_state(s.doc.scene);
  s.run.history.clear();
  PlannerState probe = s.run.planner;
  const PlanStep first = plan_step(s.doc.scene, probe);  // the arm at t = 0, no step taken
  s.run.last = first;
  s.doc.shape = planner_shape(first, probe);  // the run itself starts afresh: the CLI's steps
  update_derived(s);
}

void planner_step(Studio& s) {
  if (plan_done(s.doc.scene, s.run.planner, s.doc.scene.planner.max_steps)) {
    s.run.playing = false;
    return;
  }
  const PlanStep step = plan_step(s.doc.scene, s.run.planner);
  s.doc.shape = planner_shape(step, s.run.planner);
  s.run.last = step;
  update_derived(s);
  record_time_sample(s);
  if (plan_done(s.doc.scene, s.run.planner, s.doc.scene.planner.max_steps)) s.run.playing = false;
}

void update_derived(Studio& s) {
  Derived d;
  d.solve_us = s.derived.solve_us;
  const Scene& sc = s.doc.scene;
  const PhCurve& c = s.doc.shape.curve;
  d.control_points = control_points(c);
  d.length = arc_length(c);
  d.prescribed_length = sc.robot.length;
  d.energy = energy(c, EnergyKind::bending);
  BackboneOptions bound;  // kappa_max(s) [3.46]
  bound.length = sc.robot.length, bound.kappa_max = sc.robot.kappa_max, bound.kappa_profile = sc.robot.kappa_profile;
  const PotentialField f = field_at(sc, shown_t(s));
  double xi = 0.0;
  for (int i = 0; i <= kSamples; ++i) {
    const double si = d.length * i / kSamples;
    xi = parameter_at_arc_length(c, si, xi);
    const Derivatives dv = derivatives(c, xi);
    const double k = curvature(dv), t = torsion(dv);
    const Vec3 T = dv.d1.normalized(), b = dv.d1.cross(dv.d2);
    const Vec3 N = b.norm() > 1e-300 ? Vec3(b.cross(dv.d1).normalized()) : Vec3::Zero();
    d.s.push_back(si), d.kappa.push_back(std::isfinite(k) ? k : 0.0), d.tau.push_back(std::isfinite(t) ? t : 0.0);
    d.points.push_back(point(c, xi)), d.tangents.push_back(T), d.normals.push_back(N);
    d.max_kappa = std::max(d.max_kappa, d.kappa.back());
    if (d.kappa.back() > bound.kappa_at(std::min(si, sc.robot.length)) * (1.0 + 1e-9)) d.kappa_exceeded = true;
    for (const Obstacle& o : f.obstacles) {
      const double cl = surface_distance(d.points.back(), o);
      d.clearance = d.clearance ? std::min(*d.clearance, cl) : cl;
    }
  }
  d.tip = d.points.back(), d.tip_direction = d.tangents.back();
  d.tip_error = (d.tip - f.target).norm();
  s.derived = d;
  compute_pressures(s, s.derived);
  // the other septics with this GL polygon [3.3]: the ghost branches
  if (Result<GlInverse> g = gl_inverse(s.doc.shape.polygon); g && g->exact) {
    s.derived.branches = g->solutions;
    double best = 1e300;
    for (std::size_t i = 0; i < g->solutions.size(); ++i) {
      const double dist = preimage_distance(g->solutions[i].curve.preimage, c.preimage);
      if (dist < best) best = dist, s.derived.branch = static_cast<int>(i);
    }
  }
  std::vector<std::string>& w = s.derived.warnings;
  if (s.derived.kappa_exceeded)
    w.push_back("curvature " + format_rounded(s.derived.max_kappa, 4) + " 1/m exceeds kappa_max [3.46]");
  if (s.derived.clearance && *s.derived.clearance <= 0.0) w.push_back("the arm touches an obstacle");
  s.derived.stall.reset();
  if (s.run.last) {
    const PlanSummary sum = summarize(sc, s.run.planner, *s.run.last);  // explains a stall once a frame
    s.derived.stall = sum.stall;
    if (sum.stall) w.push_back("stall: " + sum.stall->reason);
    if (!sum.safety_violations.empty())
      w.push_back("safety [3.61]: an obstacle's influence range exceeds 1/kappa_max - Delta_max = " + format_rounded(sum.safety_limit, 4) + " m");
  }
  if (s.derived.pressures && !s.derived.pressures->achievable) w.push_back("not reachable with the actuator's pressures (Pressures panel)");
  if (std::abs(s.derived.length - s.derived.prescribed_length) > 1e-6 * s.derived.prescribed_length)
    w.push_back("length " + format_rounded(s.derived.length * 1e3, 6) + " mm differs from L (free mode)");
}

namespace {
Snapshot snapshot(const Studio& s) { return {s.doc, s.run.planner, s.run.last, s.scene_path}; }
void restore(Studio& s, const Snapshot& x) {
  s.doc = x.doc, s.run.planner = x.planner, s.run.last = x.last, s.scene_path = x.scene_path;
  s.run.playing = false;
  update_derived(s);
}
}  // namespace

void begin_edit(Studio& s) {
  s.history.undo.push_back(snapshot(s));
  if (s.history.undo.size() > kMaxHistory) s.history.undo.erase(s.history.undo.begin());
  s.history.redo.clear();
  s.tip_ikm.reset();
}

void undo(Studio& s) {
  if (s.history.undo.empty()) return;
  s.history.redo.push_back(snapshot(s));
  const Snapshot x = s.history.undo.back();
  s.history.undo.pop_back();
  restore(s, x);
}

void redo(Studio& s) {
  if (s.history.redo.empty()) return;
  s.history.undo.push_back(snapshot(s));
  const Snapshot x = s.history.redo.back();
  s.history.redo.pop_back();
  restore(s, x);
}

std::string drag_point(Studio& s, int k, const Vec3& target, DragKind kind) {
  if (k < 1 || k > 5) return "point " + std::to_string(k) + ": only GL points 1 to 5 move (0 is the clamped base)";
  if (!target.allFinite()) return "the drag target is not finite";
  s.run.playing = false;
  ArmShape& shape = s.doc.shape;
  s.at_boundary = false;
  if (k == 5 && kind == DragKind::inextensible) {  // the tip: the length-constrained IKM [3.2]
    IkmProblem p;
    p.base = {shape.polygon.front(), base_direction(s)};
    p.tip = {target, s.derived.tip_direction};
    p.length = s.doc.scene.robot.length;
    if (std::optional<Error> e = validate(p)) {
      s.at_boundary = true;
      return "the tip cannot go there (" + e->message() + ")";
    }
    Result<IkmSolution> sol = s.tip_ikm ? solve_ikm_warm(p, *s.tip_ikm) : solve_ikm(p);
    if (!sol) return sol.error().message();
    s.tip_ikm = *sol;
    PhCurve c = sol->curve;
    c.preimage = elevate_preimage(c.preimage);  // the quintic as a septic, the same curve [A.12]
    shape = shape_from_curve(c, false);
    update_derived(s);
    return "";
  }
  DragRequest r;
  r.polygon = shape.polygon;
  r.preimage = shape.curve.preimage;
  r.index = k;
  r.target = target;
  r.mode = kind == DragKind::inextensible ? DragMode::inextensible : DragMode::free;
  Result<DragResult> d = drag_gl_point(r);
  if (!d) return d.error().message();
  if (d->fraction == 0.0 && d->at_boundary) {
    // The continuation cannot leave the current curve: it sits on a fold of the GL map (a planar arm,
    // an elevated quintic), or it is the planner's fitted ROM, which is not an exact septic of its own
    // polygon. The exact inverse of the moved polygon may still have a curve close to this one (planar
    // polygons are solved exactly, docs/gl.md): take the nearest, if it is within 5 % of L plus the move.
    const std::vector<Vec3> moved = constrained_polygon(shape.polygon, k, target, r.mode);
    if (Result<GlInverse> g = gl_inverse(moved); g && g->exact) {
      const std::vector<Vec3> now = control_points(shape.curve);
      const SepticSolution* best = nullptr;
      double best_d = 1e300;
      for (const SepticSolution& c : g->solutions) {
        double dist = 0.0;
        for (std::size_t i = 0; i < now.size() && i < c.control_points.size(); ++i) dist = std::max(dist, (c.control_points[i] - now[i]).norm());
        if (dist < best_d) best_d = dist, best = &c;
      }
      const double move = (moved[k] - shape.polygon[k]).norm();
      if (best && best_d <= 4.0 * move + 0.05 * s.doc.scene.robot.length) {
        shape.polygon = moved;
        shape.curve = best->curve;
        shape.from_planner = false;
        s.at_boundary = false;
        update_derived(s);
        return "";
      }
    }
  }
  shape.polygon = d->polygon;
  shape.curve = d->solution.curve;
  shape.from_planner = false;
  s.at_boundary = d->at_boundary;
  update_derived(s);
  return "";
}

void select_branch(Studio& s, int index) {
  if (index < 0 || index >= static_cast<int>(s.derived.branches.size())) return;
  begin_edit(s);
  s.doc.shape.curve = s.derived.branches[index].curve;
  s.doc.shape.from_planner = false;
  update_derived(s);
}

namespace {
// The scene changed under a run: the guided planner's route was searched in the old one.
void scene_edited(Studio& s) {
  s.run.planner.route_step = -1;
  update_derived(s);
}
}  // namespace

void add_obstacle(Studio& s, const Obstacle& o) {
  s.doc.scene.obstacles.push_back(o);
  scene_edited(s);
}

void set_obstacle(Studio& s, int i, const Obstacle& o) {
  if (i < 0 || i >= static_cast<int>(s.doc.scene.obstacles.size())) return;
  s.doc.scene.obstacles[i] = o;
  scene_edited(s);
}

void delete_obstacle(Studio& s, int i) {
  if (i < 0 || i >= static_cast<int>(s.doc.scene.obstacles.size())) return;
  s.doc.scene.obstacles.erase(s.doc.scene.obstacles.begin() + i);
  scene_edited(s);
}

void set_target(Studio& s, const Vec3& p) {
  s.doc.scene.target.point = p;
  scene_edited(s);
}

std::optional<Error> set_scene(Studio& s, const Scene& scene) {
  // Validated by the format's own rules: write it out and read it back.
  Result<Scene> checked = scene_from_json(Json::parse(scene_to_json(scene).dump()));
  if (!checked) return checked.error();
  const bool arm_changed = checked->robot.length != s.doc.scene.robot.length || checked->robot.base_point != s.doc.scene.robot.base_point ||
                           checked->robot.base_direction != s.doc.scene.robot.base_direction || checked->robot.heading != s.doc.scene.robot.heading;
  s.doc.scene = *checked;
  if (arm_changed) planner_reset(s);
  else scene_edited(s);
  return std::nullopt;
}

OrderedJson state_json(const Studio& s) {
  const Derived& d = s.derived;
  OrderedJson j;
  j["length"] = d.length;
  j["prescribed_length"] = d.prescribed_length;
  OrderedJson cps = OrderedJson::array(), gl = OrderedJson::array();
  for (const Vec3& p : d.control_points) cps.push_back(vec_json(p));
  for (const Vec3& p : s.doc.shape.polygon) gl.push_back(vec_json(p));
  j["control_points"] = cps;
  j["gl_polygon"] = gl;
  j["energy"] = d.energy;
  j["max_curvature"] = d.max_kappa;
  j["tip"] = vec_json(d.tip);
  j["tip_error"] = d.tip_error;
  j["clearance"] = d.clearance ? OrderedJson(*d.clearance) : OrderedJson(nullptr);
  j["branches"] = d.branches.size();
  j["branch"] = d.branch;
  j["at_boundary"] = s.at_boundary;
  OrderedJson pl;
  pl["step"] = s.run.planner.step;
  pl["t"] = now_t(s);
  pl["shown_t"] = shown_t(s);  // the time of the arm on screen and of tip_error, clearance
  pl["base"] = vec_json(s.run.planner.base);
  pl["heading"] = s.run.planner.heading;
  pl["reached"] = s.run.planner.reached;
  pl["stalled"] = s.run.planner.stalled;
  pl["collided"] = s.run.planner.collided;
  pl["playing"] = s.run.playing;
  j["planner"] = pl;
  if (d.pressures) {
    OrderedJson p = OrderedJson::array();
    for (const SegmentInverse& g : d.pressures->segments) p.push_back(g.pressures);
    j["pressures"] = p;
    j["pressures_achievable"] = d.pressures->achievable;
  } else {
    j["pressures"] = nullptr;
    j["pressure_note"] = d.pressure_note;
  }
  j["warnings"] = d.warnings;
  j["undo_depth"] = s.history.undo.size();
  j["scene"] = scene_to_json(s.doc.scene);
  return j;
}

}  // namespace ph::ui
