#include "ui/studio_model.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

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

// What the first n steps of a timeline hold.
std::size_t prefix_bytes(const Timeline& t, std::size_t n) {
  std::size_t b = 0;
  for (std::size_t i = 0; i < n; ++i) b += timeline_step_bytes(t.steps[i], t.after[i], t.samples[i]);
  return b;
}

// The timeline, to append the run's next step to: appended in place when the run's prefix is the whole
// timeline (shared or not: a snapshot's prefix does not change); when it is shorter (an edit at a
// scrubbed step, an undo), cut in place if nothing else holds it, else a new one from the prefix.
Timeline& appendable_timeline(Run& r) {
  if (!r.timeline) r.timeline = std::make_shared<Timeline>(), r.timeline_steps = 0, r.timeline_bytes = 0;
  Timeline& t = *r.timeline;
  const std::size_t n = r.timeline_steps;
  if (t.steps.size() > n) {
    if (r.timeline.use_count() == 1) {
      t.steps.resize(n), t.after.resize(n), t.samples.resize(n);
      t.bytes = r.timeline_bytes;
    } else {
      auto c = std::make_shared<Timeline>();
      c->steps.assign(t.steps.begin(), t.steps.begin() + n);
      c->after.assign(t.after.begin(), t.after.begin() + n);
      c->samples.assign(t.samples.begin(), t.samples.begin() + n);
      c->bytes = r.timeline_bytes;
      r.timeline = std::move(c);
    }
  }
  return *r.timeline;
}

// The steps after the playhead are dropped from the run (its prefix; the timeline itself is cut or
// copied only when a new step is computed): the run restarts from the step shown.
void truncate_timeline(Studio& s) {
  const std::size_t keep = static_cast<std::size_t>(s.run.playhead + 1);
  if (keep >= s.run.timeline_steps) return;
  s.run.timeline_steps = keep;
  s.run.timeline_bytes = prefix_bytes(*s.run.timeline, keep);
  s.run.full = false;
}

void record_time_sample(Studio& s, const PlanStep& step) {
  TimeSample t;
  t.t = shown_t(s);
  t.energy = s.derived.energy;
  t.tip_error = s.derived.tip_error;
  t.clearance = s.derived.clearance.value_or(0.0);
  t.control_points = s.derived.control_points;
  if (s.derived.pressures)
    for (const SegmentInverse& g : s.derived.pressures->segments) t.pressures.insert(t.pressures.end(), g.pressures.begin(), g.pressures.end());
  PlanStep kept = step;
  kept.backbone = Backbone{};  // recomputed when scrubbed to (scrub_to)
  Timeline& tl = appendable_timeline(s.run);
  tl.bytes += timeline_step_bytes(kept, s.run.planner, t);
  tl.steps.push_back(std::move(kept));
  tl.after.push_back(s.run.planner);
  tl.samples.push_back(std::move(t));
  s.run.timeline_steps = tl.steps.size(), s.run.timeline_bytes = tl.bytes;
  s.run.playhead = static_cast<int>(tl.steps.size()) - 1;
  if (tl.bytes >= s.run.cap_bytes) {
    s.run.full = true;
    s.run.playing = false;
    post_message(s, Severity::warning,
                 "the timeline is full (" + std::to_string(tl.steps.size()) + " steps, " + std::to_string(tl.bytes >> 20) +
                     " MiB, its cap): the run stops here; export the run's logs or Reset");
  }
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

namespace {
void planarize(Studio& s);
}  // namespace

void planner_reset(Studio& s) {
  s.at_boundary = false;  // the shape is the planner's again: the last drag's boundary has ended
  s.run.planner = initial_state(s.doc.scene);
  s.run.timeline = std::make_shared<Timeline>(), s.run.timeline_steps = 0, s.run.timeline_bytes = 0;
  drop_carry(s.run);
  s.run.playhead = -1, s.run.full = false;
  PlannerState probe = s.run.planner;
  const PlanStep first = plan_step(s.doc.scene, probe);  // the arm at t = 0, no step taken
  s.run.last = first;
  s.doc.shape = planner_shape(first, probe);  // the run itself starts afresh: the CLI's steps
  planarize(s);
  update_derived(s);
}

void planner_step(Studio& s) {
  const int n = timeline_size(s);
  if (s.run.playhead + 1 < n) {  // behind the timeline's end: replay the step computed
    scrub_to(s, s.run.playhead + 1);
    if (s.run.playhead + 1 == n && (s.run.full || plan_done(s.doc.scene, s.run.planner, s.doc.scene.planner.max_steps))) s.run.playing = false;
    return;
  }
  if (s.run.full || plan_done(s.doc.scene, s.run.planner, s.doc.scene.planner.max_steps)) {
    s.run.playing = false;
    return;
  }
  const PlanStep step = plan_step(s.doc.scene, s.run.planner);
  s.doc.shape = planner_shape(step, s.run.planner);
  planarize(s);  // a planar actuator's planar branch
  s.at_boundary = false;
  s.run.last = step;
  update_derived(s);
  record_time_sample(s, step);
  if (plan_done(s.doc.scene, s.run.planner, s.doc.scene.planner.max_steps)) s.run.playing = false;
}

void planner_step_back(Studio& s) {
  if (s.run.playhead >= 0) scrub_to(s, s.run.playhead - 1);
}

std::string timeline_label(const Studio& s) {
  char b[96];
  if (s.run.playhead < 0) std::snprintf(b, sizeof b, "start (no step), t = %.2f s", shown_t(s));
  else std::snprintf(b, sizeof b, "step %d of %d, t = %.2f s", s.run.playhead + 1, timeline_size(s), shown_t(s));
  return b;
}

int timeline_size(const Studio& s) { return s.run.timeline ? static_cast<int>(s.run.timeline_steps) : 0; }

std::span<const TimeSample> run_samples(const Studio& s) {
  if (!s.run.timeline) return {};
  return {s.run.timeline->samples.data(), static_cast<std::size_t>(timeline_size(s))};
}

std::size_t timeline_step_bytes(const PlanStep& p, const PlannerState& a, const TimeSample& t) {
  std::size_t b = sizeof(PlanStep) + sizeof(PlannerState) + sizeof(TimeSample);
  b += p.control_points.capacity() * sizeof(Vec3);
  const Backbone& k = p.backbone;
  b += (k.points.capacity() + k.tangents.capacity() + k.axis.capacity()) * sizeof(Vec3) +
       (k.turn.capacity() + k.sigma.capacity() + k.lyapunov.capacity()) * sizeof(double);
  if (a.rom.septic) b += a.rom.septic->capacity() * sizeof(Quat);
  b += a.route.points.capacity() * sizeof(Vec3);
  b += t.control_points.capacity() * sizeof(Vec3) + t.pressures.capacity() * sizeof(double);
  return b;
}

void scrub_to(Studio& s, int step) {
  const Scene& sc = s.doc.scene;
  const int n = timeline_size(s);
  step = std::clamp(step, -1, n - 1);
  s.run.playhead = step;
  s.at_boundary = false;
  if (step < 0) {  // the scene's start, as planner_reset leaves it (the timeline kept)
    s.run.planner = initial_state(sc);
    PlannerState probe = s.run.planner;
    const PlanStep first = plan_step(sc, probe);
    s.run.last = first;
    s.doc.shape = planner_shape(first, probe);
    planarize(s);
    update_derived(s);
    return;
  }
  const Timeline& tl = *s.run.timeline;
  PlanStep shown = tl.steps[step];
  // The backbone (the sigma plot, the backbone overlay): the step again from the state before it, kept
  // only when it is the recorded step (the scene unchanged since; plan_step is a function of both).
  PlannerState before = step == 0 ? initial_state(sc) : tl.after[step - 1];
  PlanStep again = plan_step(sc, before);
  if (again.t == shown.t && again.base == shown.base && again.control_points == shown.control_points) shown.backbone = std::move(again.backbone);
  s.run.planner = tl.after[step];
  s.doc.shape = planner_shape(shown, s.run.planner);
  planarize(s);
  s.run.last = std::move(shown);
  update_derived(s);
}

int step_at_time(const Studio& s, double t) {
  const int n = timeline_size(s);
  if (n == 0) return -1;
  const double dt = s.doc.scene.planner.dt;
  if (!std::isfinite(t) || !(dt > 0)) return n - 1;
  return static_cast<int>(std::clamp(std::lround(t / dt), 0L, static_cast<long>(n - 1)));
}

int playback_steps(double wall, double speed, double dt, double& carry, double* dropped) {
  if (dropped) *dropped = 0.0;
  if (speed == kSpeedMax) return -1;
  if (!(wall > 0) || !(speed > 0) || !(dt > 0) || !std::isfinite(wall) || !std::isfinite(speed)) return 0;
  if (dropped) *dropped = speed * (wall - std::min(wall, kMaxFrameWall));
  const double owed = carry + speed * std::min(wall, kMaxFrameWall);
  int k = static_cast<int>(std::floor(owed / dt));
  carry = owed - k * dt;
  if (carry >= dt) ++k, carry -= dt;  // round-off at a whole number of steps
  if (carry < 0) carry = 0.0;
  return k;
}

void drop_carry(Run& r) {
  r.meter.total_dropped += r.carry;
  r.carry = 0.0;
}

void playback_frame(Studio& s, double wall, const std::function<bool()>& over_budget) {
  if (!s.run.playing) {
    drop_carry(s.run);
    return;
  }
  const double dt = s.doc.scene.planner.dt;
  double dropped = 0.0;  // the simulated time owed and not simulated (RealTimeMeter)
  const int owed = playback_steps(wall, s.run.speed, dt, s.run.carry, &dropped);
  const int before = s.run.playhead;
  for (int k = 0; s.run.playing && (owed < 0 || k < owed); ++k) {
    if (k > 0 && over_budget && over_budget()) break;
    if (owed < 0 && !over_budget && k > 0) break;  // max without a clock: a step a frame
    planner_step(s);
  }
  const int taken = s.run.playhead - before;
  if (owed >= 0 && taken < owed) {  // over budget, or the run ended: the rest of the debt is dropped
    dropped += (owed - taken) * dt;
    drop_carry(s.run);
  }
  // owed: this frame's speed x wall (the carry that came in was owed by an earlier frame)
  s.run.meter.add(wall, taken * dt, owed >= 0 ? s.run.speed * wall : 0.0, owed >= 0 ? dropped : 0.0);
}

void RealTimeMeter::add(double wall_s, double sim_s, double owed_s, double dropped_s) {
  wall += wall_s, sim += sim_s;
  total_wall += wall_s, total_sim += sim_s;
  total_owed += owed_s, total_dropped += dropped_s;
  if (wall >= 0.5) factor = sim / wall, wall = sim = 0.0;
}

std::string run_log_jsonl(const Studio& s) {
  const int n = timeline_size(s);
  if (n == 0) return "";
  const Timeline& tl = *s.run.timeline;
  std::string o;
  for (int i = 0; i < n; ++i) o += plan_step_to_json(tl.steps[i]).dump() + "\n";
  o += plan_summary_to_json(summarize(s.doc.scene, tl.after[n - 1], tl.steps[n - 1])).dump() + "\n";
  return o;
}

std::string run_log_csv(const Studio& s) {
  std::string o = plan_csv_header();
  for (int i = 0, n = timeline_size(s); i < n; ++i) o += plan_step_csv_row(s.run.timeline->steps[i]);
  return o;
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
  for (double t : d.tau) d.max_torsion = std::max(d.max_torsion, std::abs(t));
  d.bending_plane = bending_plane_normal(sc, sc.robot.base_direction);
  if (d.bending_plane) {  // in the plane through the base: every control point within 1e-9 L
    double off = 0.0;
    for (const Vec3& p : d.control_points) off = std::max(off, std::abs((p - d.control_points.front()).dot(*d.bending_plane)));
    d.planar_curve = off <= 1e-9 * sc.robot.length;
  }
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
  sync_state_messages(s);
}

namespace {
Snapshot snapshot(const Studio& s) {
  Snapshot x;
  x.doc = s.doc, x.planner = s.run.planner, x.last = s.run.last, x.scene_path = s.scene_path;
  x.timeline = s.run.timeline, x.timeline_steps = s.run.timeline_steps, x.timeline_bytes = s.run.timeline_bytes, x.playhead = s.run.playhead;
  x.at_boundary = s.at_boundary;
  for (const LogEntry& e : s.log.entries)
    if (e.state == "boundary" && !e.ended) x.boundary_messages.push_back(e);
  return x;
}
void restore(Studio& s, const Snapshot& x) {
  s.doc = x.doc, s.run.planner = x.planner, s.run.last = x.last, s.scene_path = x.scene_path;
  s.run.timeline = x.timeline ? x.timeline : std::make_shared<Timeline>();
  s.run.timeline_steps = x.timeline ? x.timeline_steps : 0, s.run.timeline_bytes = x.timeline ? x.timeline_bytes : 0;
  s.run.playhead = std::min(x.playhead, timeline_size(s) - 1);
  s.run.full = s.run.timeline_bytes >= s.run.cap_bytes;
  s.run.playing = false;
  s.at_boundary = false, s.drag_reason.clear(), s.drag_handle = -1, s.branch_note.clear();
  s.at_boundary = x.at_boundary;
  for (LogEntry& e : s.log.entries)  // the state left: its boundary messages end ...
    if (e.state == "boundary") e.ended = true;
  for (const LogEntry& e : x.boundary_messages) post_message(s, e.severity, e.text, e.state);  // ... the one returned to's come back
  update_derived(s);
}
}  // namespace

void begin_edit(Studio& s) {
  s.history.undo.push_back(snapshot(s));
  if (s.history.undo.size() > kMaxHistory) s.history.undo.erase(s.history.undo.begin());
  s.history.redo.clear();
  s.at_boundary = false;  // a new edit: the last drag's boundary has ended (a drag sets it again)
  sync_state_messages(s);
}

const char* severity_name(Severity v) { return v == Severity::error ? "error" : v == Severity::warning ? "warning" : "info"; }

namespace {
bool state_on(const Studio& s, const std::string& state) {
  if (state == "boundary") return s.at_boundary;
  if (state.rfind("warning:", 0) == 0) {
    for (const std::string& w : s.derived.warnings)
      if ("warning:" + warning_state(w) == state) return true;
    return false;
  }
  return true;  // an unknown state: on until told otherwise
}
}  // namespace

void post_message(Studio& s, Severity severity, const std::string& text, const std::string& state) {
  LogEntry e;
  e.time = s.now, e.severity = severity, e.text = text, e.state = state;
  e.ended = !state.empty() && !state_on(s, state);
  s.log.entries.push_back(std::move(e));
  if (s.log.entries.size() > kLogCap) s.log.entries.erase(s.log.entries.begin(), s.log.entries.end() - kLogCap);
}

std::string warning_state(const std::string& w) {
  std::string k;
  for (char c : w)
    if (!std::isdigit(static_cast<unsigned char>(c)) && c != '.' && c != '+' && c != '-') k += c;
  return k;
}

void sync_state_messages(Studio& s) {
  std::vector<LogEntry>& log = s.log.entries;
  for (LogEntry& e : log)
    if (!e.ended && !e.state.empty() && !state_on(s, e.state)) e.ended = true;
  const auto live = [&](const std::string& state) -> LogEntry* {
    for (auto it = log.rbegin(); it != log.rend(); ++it)
      if (it->state == state && !it->ended) return &*it;
    return nullptr;
  };
  if (s.at_boundary) {  // the drag's stop: its reason (drag_reason), one entry while it lasts
    const std::string why = s.drag_reason.empty() ? "the drag stopped short of the cursor (the realizable boundary)" : "the drag stopped: " + s.drag_reason;
    LogEntry* e = live("boundary");
    if (!e) post_message(s, Severity::warning, why, "boundary");
    else if (!s.drag_reason.empty() && e->text.rfind("the drag stopped", 0) == 0) e->text = why;  // a drag's new reason (undo keeps the text)
  }
  for (const std::string& w : s.derived.warnings) {
    const std::string state = "warning:" + warning_state(w);
    if (LogEntry* e = live(state)) e->text = w;  // still on: one entry, its numbers updated
    else post_message(s, Severity::warning, w, state);
  }
}

const LogEntry* status_message(const Studio& s, int* others) {
  const LogEntry* shown = nullptr;
  int n = 0;
  for (auto it = s.log.entries.rbegin(); it != s.log.entries.rend(); ++it) {
    if (it->ended) continue;
    if (!shown) shown = &*it;
    else if (!it->state.empty()) ++n;
  }
  if (others) *others = n;
  return shown;
}

std::string elide(const std::string& text, double max_width, const std::function<double(const std::string&)>& width) {
  if (width(text) <= max_width) return text;
  std::vector<std::size_t> cuts;  // code point boundaries (UTF-8)
  for (std::size_t i = 1; i <= text.size(); ++i)
    if (i == text.size() || (static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) cuts.push_back(i);
  std::size_t lo = 0, hi = cuts.size();  // the longest fitting prefix: width grows with the prefix
  while (lo < hi) {
    const std::size_t mid = (lo + hi + 1) / 2;
    if (width(text.substr(0, cuts[mid - 1]) + "...") <= max_width) lo = mid;
    else hi = mid - 1;
  }
  std::string head = lo == 0 ? std::string() : text.substr(0, cuts[lo - 1]);
  while (!head.empty() && head.back() == ' ') head.pop_back();
  return head + "...";
}

std::string decimal_text(double v, int k) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
  if (v == 0.0) return "0";
  char b[40];
  for (int p = 1; p <= 17; ++p) {  // the fewest significant digits that read back as v
    std::snprintf(b, sizeof b, "%.*e", p - 1, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  const std::string e = b;  // [-]d.ddde[+-]xx
  const std::size_t x = e.find('e');
  const bool negative = e[0] == '-';
  std::string digits;
  for (std::size_t i = negative ? 1 : 0; i < x; ++i)
    if (e[i] != '.') digits += e[i];
  const long exponent = std::strtol(e.c_str() + x + 1, nullptr, 10) + k;  // v = d.ddd 10^exponent (shown units)
  const long n = static_cast<long>(digits.size());
  std::string out = negative ? "-" : "";
  if (exponent < -6 || exponent > 15) {
    out += digits.substr(0, 1) + (n > 1 ? "." + digits.substr(1) : "") + "e" + std::to_string(exponent);
  } else if (exponent < 0) {
    out += "0." + std::string(static_cast<std::size_t>(-exponent - 1), '0') + digits;
  } else if (exponent + 1 >= n) {
    out += digits + std::string(static_cast<std::size_t>(exponent + 1 - n), '0');
  } else {
    out += digits.substr(0, static_cast<std::size_t>(exponent + 1)) + "." + digits.substr(static_cast<std::size_t>(exponent + 1));
  }
  return out;
}

std::optional<double> parse_decimal(const std::string& text, int k) {
  std::size_t i = 0, end = text.size();
  while (i < end && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  while (end > i && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  const std::size_t start = i;
  if (i < end && (text[i] == '+' || text[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < end && std::isdigit(static_cast<unsigned char>(text[i]))) ++i, ++digits;
  if (i < end && text[i] == '.') {
    ++i;
    while (i < end && std::isdigit(static_cast<unsigned char>(text[i]))) ++i, ++digits;
  }
  if (digits == 0) return std::nullopt;
  const std::string mantissa = text.substr(start, i - start);
  long exponent = 0;
  if (i < end && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    const std::size_t e0 = i;
    if (i < end && (text[i] == '+' || text[i] == '-')) ++i;
    const std::size_t d0 = i;
    while (i < end && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
    if (i == d0 || i - d0 > 6) return std::nullopt;
    exponent = std::strtol(text.substr(e0, i - e0).c_str(), nullptr, 10);
  }
  if (i != end) return std::nullopt;
  const std::string shifted = mantissa + "e" + std::to_string(exponent - k);  // one rounding, by strtod
  errno = 0;
  const double v = std::strtod(shifted.c_str(), nullptr);
  if (!std::isfinite(v) || errno == ERANGE) return std::nullopt;  // beyond a double's range, or under its normal range (lost digits)
  return v;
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

std::optional<Vec3> bending_plane_normal(const Scene& sc, const Vec3& base_direction) {
  if (!sc.actuator) return std::nullopt;
  std::optional<double> phi;
  for (const RodSegment& g : sc.actuator->segments)
    for (const Chamber& c : g.chambers) {
      if (!phi) phi = c.angle;
      else if (std::abs(std::sin(c.angle - *phi)) > 1e-9) return std::nullopt;  // two bending directions
    }
  if (!phi) return std::nullopt;
  // the moment axis in the rod frame (d1 = +x along the base) [math-spec 6], then in the world
  const Vec3 axis(0.0, std::sin(*phi), -std::cos(*phi));
  return Vec3(to_rod_frame(base_direction).transpose() * axis);
}

namespace {
// A planar actuator's shape: the planar septic nearest the given one's polygon projected onto the plane
// (core/drag.hpp planar_septic_fit), length L. Other scenes: unchanged.
// The plane is the clamp's: through the base, normal from the robot's base direction (the ROM's base
// tangent can lean out of it by round-off of the planner's fit; it is taken back into the plane).
Vec3 in_plane(const Vec3& d, const Vec3& n) {
  const Vec3 p = d - d.dot(n) * n;
  return p.norm() > 1e-12 * d.norm() ? Vec3(p.normalized()) : d;
}

void planarize(Studio& s) {
  const std::optional<Vec3> n = bending_plane_normal(s.doc.scene, s.doc.scene.robot.base_direction);
  if (!n) return;
  const Vec3 d = in_plane(base_direction(s), *n);
  const double L = s.doc.scene.robot.length, was = s.planar_fit_miss;
  double miss = 0.0;
  Result<PhCurve> c = planar_septic_fit(s.doc.shape.polygon, d, *n, L, &miss);
  s.planar_fit_miss = c ? miss : std::numeric_limits<double>::infinity();
  if (c && miss <= kPlanarFitTolerance * L) {
    s.doc.shape = shape_from_curve(*c, s.doc.shape.from_planner);
    return;
  }
  // the unfitted shape is kept; said once when the fit goes bad (not on every step that stays bad)
  if (was <= kPlanarFitTolerance * L)
    post_message(s, Severity::warning,
                 "the planar fit of the planner's shape misses its polygon by " + (c ? format_rounded(1e3 * miss, 3) + " mm" : c.error().message()) +
                     " (over " + format_rounded(1e3 * kPlanarFitTolerance * L, 3) + " mm): the planner's shape is shown, not in the bending plane");
}

std::string apply_shape_drag(Studio& s, ShapeDragRequest& r, int handle) {
  s.run.playing = false;
  r.curve = s.doc.shape.curve;
  r.plane_normal = bending_plane_normal(s.doc.scene, s.doc.scene.robot.base_direction);
  r.base_direction = r.plane_normal ? in_plane(base_direction(s), *r.plane_normal) : base_direction(s);
  Result<ShapeDragResult> res = drag_shape(r);
  if (!res) return res.error().message();
  s.doc.shape = shape_from_curve(res->curve, false);
  s.at_boundary = res->stopped;
  s.drag_handle = handle;
  s.drag_wanted = handle == 6 ? Vec3(s.doc.shape.polygon[5] + 0.25 * s.doc.scene.robot.length * r.tip_direction->normalized()) : r.target;
  if (r.plane_normal) s.drag_wanted -= (s.drag_wanted - r.curve.origin).dot(*r.plane_normal) * *r.plane_normal;
  s.drag_reason = res->reason;
  s.branch_note.clear();
  update_derived(s);
  return "";
}
}  // namespace

std::string drag_point(Studio& s, int k, const Vec3& target, DragKind kind) {
  if (k < 1 || k > 5) return "point " + std::to_string(k) + ": only GL points 1 to 5 move (0 is the clamped base)";
  if (!target.allFinite()) return "the drag target is not finite";
  ShapeDragRequest r;
  r.index = k;
  r.target = target;
  if (kind == DragKind::inextensible) r.length = s.doc.scene.robot.length;
  return apply_shape_drag(s, r, k);
}

std::string turn_tip(Studio& s, const Vec3& direction) {
  if (!direction.allFinite() || direction.norm() == 0.0) return "the tip direction must be a finite nonzero vector";
  ShapeDragRequest r;
  r.index = 5;
  r.target = s.doc.shape.polygon[5];
  r.tip_direction = direction.normalized();
  r.length = s.doc.scene.robot.length;
  r.max_iterations = 1000;  // a turn is one step of the handle: converge (about 10 us an iteration)
  return apply_shape_drag(s, r, 6);
}

std::string turn_tip_toward(Studio& s, const Vec3& point) {
  const Vec3 d = point - s.derived.tip;
  if (!(d.norm() >= kTipTurnDeadZone * s.doc.scene.robot.length)) return "";  // too near the tip (or not finite)
  return turn_tip(s, d);
}

Vec3 tip_direction_handle(const Studio& s) { return s.derived.tip + 0.25 * s.doc.scene.robot.length * s.derived.tip_direction; }

std::string select_branch(Studio& s, int index) {
  if (index < 0 || index >= static_cast<int>(s.derived.branches.size())) return "";
  const int from = s.derived.branch;
  const double e0 = s.derived.energy;
  begin_edit(s);
  s.doc.shape.curve = s.derived.branches[index].curve;
  s.doc.shape.from_planner = false;
  s.at_boundary = false, s.drag_reason.clear(), s.drag_handle = -1;
  update_derived(s);
  // 1-based, as the Shape panel lists them ("branch 1" is branches[0])
  s.branch_note = "branch switched " + std::to_string(from + 1) + " -> " + std::to_string(s.derived.branch + 1) + " of " + std::to_string(s.derived.branches.size()) +
                  ": energy " + format_rounded(e0, 4) + " -> " + format_rounded(s.derived.energy, 4) + " 1/m (undo to go back)";
  return s.branch_note;
}

namespace {
// The scene changed under a run: the guided planner's route was searched in the old one.
void scene_edited(Studio& s) {
  truncate_timeline(s);  // edited at a scrubbed time: the run restarts from the step shown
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
  // The actuator (E, I, Psi, p_max, chambers) and the name are not the planner's: the run and its
  // timeline stay (the pressures shown from now on are the new actuator's).
  OrderedJson was = scene_to_json(s.doc.scene), now = scene_to_json(*checked);
  for (OrderedJson* j : {&was, &now}) j->erase("actuator"), j->erase("name");
  const bool planner_changed = was != now;
  s.doc.scene = *checked;
  if (arm_changed) planner_reset(s);  // the arm at t = 0 (L, the base's start): the run starts again
  else if (planner_changed) scene_edited(s);
  else update_derived(s);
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
  j["drag_reason"] = s.drag_reason;
  j["tip_direction"] = vec_json(d.tip_direction);
  j["tip_direction_handle"] = vec_json(tip_direction_handle(s));
  j["branch_energy"] = d.branch >= 0 && d.branch < static_cast<int>(d.branches.size()) ? OrderedJson(d.branches[d.branch].energy) : OrderedJson(nullptr);
  j["branch_note"] = s.branch_note;
  j["max_torsion"] = d.max_torsion;
  j["planar_actuator"] = d.bending_plane.has_value();
  j["planar_curve"] = d.planar_curve;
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
  pl["playhead"] = s.run.playhead;  // the timeline step shown (-1: the start); its t is shown_t
  pl["timeline_steps"] = timeline_size(s);
  pl["timeline_bytes"] = s.run.timeline_bytes;  // the run's prefix (the timeline, shared with undo, may hold more)
  pl["timeline_full"] = s.run.full;
  pl["speed"] = s.run.speed == kSpeedMax ? OrderedJson("max") : OrderedJson(s.run.speed);
  pl["playback"] = {{"wall_s", s.run.meter.total_wall}, {"sim_s", s.run.meter.total_sim}, {"owed_s", s.run.meter.total_owed},
                    {"dropped_s", s.run.meter.total_dropped}, {"carry_s", s.run.carry}};
  if (s.run.meter.factor >= 0) pl["playback"]["real_time_factor"] = s.run.meter.factor;  // once half a second has played (never a -1 sentinel)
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
  OrderedJson log = OrderedJson::array();
  for (const LogEntry& e : s.log.entries)
    log.push_back({{"time", e.time}, {"severity", severity_name(e.severity)}, {"text", e.text}, {"state", e.state}, {"ended", e.ended}});
  j["log"] = log;
  const LogEntry* shown = status_message(s);
  j["status_message"] = shown ? shown->text : "";
  j["undo_depth"] = s.history.undo.size();
  j["scene"] = scene_to_json(s.doc.scene);
  return j;
}

}  // namespace ph::ui
