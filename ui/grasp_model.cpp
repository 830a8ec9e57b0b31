#include "ui/grasp_model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <thread>

#include "core/ph_curve.hpp"
#include "core/validation.hpp"

namespace ph::ui {
namespace {

std::string dir_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

// A file's text, at most 16 MiB, read in chunks (a device such as /dev/zero never ends).
Result<std::string> read_text(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{"", "", "'" + path + "' is a directory"};
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{"", "", "'" + path + "' is not a readable file"};
  std::string text;
  char buf[65536];
  while (f.read(buf, sizeof buf) || f.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(f.gcount()));
    if (text.size() > (16u << 20)) return Error{"", "", "'" + path + "' is larger than 16 MiB"};
  }
  return text;
}

Result<Json> read_json_file(const std::string& path) {
  Result<std::string> text = read_text(path);
  if (!text) return text.error();
  return parse_json_text(*text, "'" + path + "'");
}

}  // namespace

Result<gripper::GraspScene> load_grasp_text(const std::string& text, const std::string& path) {
  Result<Json> j = parse_json_text(text, "'" + path + "'");
  if (!j) return j.error();
  const std::string dir = dir_of(path);
  return gripper::grasp_scene_from_json(*j, [dir](const std::string& p) { return read_json_file(!p.empty() && p[0] == '/' ? p : dir + p); });
}

Result<gripper::GraspScene> load_grasp_file(const std::string& path) {
  Result<std::string> text = read_text(path);
  if (!text) return text.error();
  return load_grasp_text(*text, path);
}

double GraspModel::approach_time() const {
  double t = 0.0;
  for (const gripper::FingerResult& f : sim.result.fingers) t = std::max(t, f.approach.frames.back().t);
  return t;
}

double GraspModel::end_time() const { return approach_time() + sim.steps() * sim.scene.control.dt; }

double GraspModel::computed_until() const {
  return approach_time() + (sim.result.samples.empty() ? 0.0 : sim.result.samples.back().t);
}

namespace {
// The regulation computed up to the clock, at most max_steps more; then the verdict.
void advance(GraspModel& m, int max_steps) {
  const double dt = m.sim.scene.control.dt;
  const std::size_t want = std::min<std::size_t>(m.sim.steps() + 1, static_cast<std::size_t>(std::max(0.0, std::ceil((m.time - m.approach_time()) / dt - 1e-9))) + 1);
  bool stepped = false;
  for (int k = 0; k < max_steps && m.sim.result.samples.size() < want; ++k) gripper::step_grasp(m.sim), stepped = true;
  if (stepped) gripper::judge_grasp(m.sim);
  m.time = std::min(m.time, m.computed_until());
}
}  // namespace

std::string grasp_start(GraspModel& m, const gripper::GraspScene& scene) {
  Result<gripper::GraspSim> sim = gripper::start_grasp(scene);
  if (!sim) return sim.error().message();
  m.opened = scene;
  m.sim = std::move(sim.value());
  gripper::step_grasp(m.sim);  // the regulation's first sample: the goal's pressures
  gripper::judge_grasp(m.sim);
  m.loaded = true;
  m.time = 0.0;
  m.pushed = false;
  m.playing = true;
  return "";
}

std::string grasp_open(GraspModel& m, const std::string& path) {
  Result<gripper::GraspScene> s = load_grasp_file(path);
  if (!s) return s.error().message();
  const std::string why = grasp_start(m, *s);
  if (!why.empty()) return why;
  m.path = path;
  envelope_cancel(m);  // the old scene's envelope: its gripper and control may not be this one's
  GraspEnvelope fresh;
  fresh.spec = envelope_default(*s);
  fresh.retired = std::move(m.envelope.retired);
  if (m.envelope.job) fresh.retired.push_back(std::move(m.envelope.job));
  m.envelope = std::move(fresh);
  return "";
}

std::string grasp_push(GraspModel& m, const Vec3& force) {
  if (!m.loaded) return "no grasp scene is open";
  if (!force.allFinite() || force.norm() > 20 || force.z() != 0) return "the push must be horizontal and at most 20 N";
  const double dt = m.sim.scene.control.dt;
  const double tr = std::max(1.0, m.time - m.approach_time());
  if (tr + 4.0 > 120.0 || (tr + 4.0) / dt > 5000) return "no room for another push: a run is at most 120 s and 5000 steps";
  for (double t = tr; t < tr + 1.0; t += dt) {  // the pushes add up: their sum keeps the 20 N limit too
    Vec3 sum = force;
    for (const gripper::PushSpec& p : m.sim.pushes)
      if (t >= p.start && t < p.start + p.duration) sum += p.force;
    if (sum.norm() > 20) return "the pushes at that time would add up to more than 20 N";
  }
  m.time = m.approach_time() + tr;
  grasp_seek(m, m.time);
  gripper::rewind_grasp(m.sim, static_cast<std::size_t>(std::floor(tr / dt + 1e-9)));
  m.sim.pushes.push_back({tr, 1.0, force});
  m.sim.scene.control.duration = std::max(m.sim.scene.control.duration, tr + 1.0 + 3.0);  // room to see it settle
  gripper::judge_grasp(m.sim);
  m.pushed = true;
  m.playing = true;
  return "";
}

void grasp_tick(GraspModel& m, double dt, int max_steps) {
  if (!m.loaded) return;
  if (m.playing) m.time = std::min(m.end_time(), m.time + dt * m.speed);
  advance(m, max_steps);
  if (m.time >= m.end_time()) m.playing = false;
}

void grasp_seek(GraspModel& m, double t) {
  if (!m.loaded) return;
  m.time = std::clamp(t, 0.0, m.end_time());
  advance(m, 1 << 30);
}

Vec3 finger_world(const gripper::FingerSpec& f, const Eigen::Vector2d& uw) {
  return Vec3(uw.x() * std::cos(f.azimuth), uw.x() * std::sin(f.azimuth), uw.y());
}

namespace {
std::vector<Vec3> curve_world(const gripper::FingerSpec& f, const std::vector<Vec3>& control_points, double L) {
  std::vector<double> s;
  for (int i = 0; i <= 48; ++i) s.push_back(L * i / 48.0);
  std::vector<Vec3> out;
  for (const Vec3& q : bezier_points_at_arc_lengths(control_points, s)) out.push_back(finger_world(f, q.head<2>()));
  return out;
}
}  // namespace

GraspFrame grasp_frame(const GraspModel& m) {
  GraspFrame g;
  if (!m.loaded) return g;
  const double ta = m.approach_time();
  g.approaching = m.time < ta;
  g.t_regulation = std::max(0.0, m.time - ta);
  const std::vector<gripper::GraspSample>& samples = m.sim.result.samples;
  const double dt = m.sim.scene.control.dt;
  const std::size_t n = std::min(samples.size() - 1, static_cast<std::size_t>(std::lround(g.t_regulation / dt)));
  if (!g.approaching) g.cap_shift = samples[n].cap_shift;
  for (std::size_t i = 0; i < m.sim.result.fingers.size(); ++i) {
    const gripper::FingerResult& f = m.sim.result.fingers[i];
    const gripper::FingerSpec& spec = m.sim.scene.gripper.fingers[i];
    if (g.approaching) {
      const auto& fr = f.approach.frames;
      std::size_t k = 0;
      while (k + 1 < fr.size() && fr[k + 1].t <= m.time) ++k;
      g.desired.push_back(curve_world(spec, fr[k].control_points, f.length));
      g.achieved.push_back(g.desired.back());  // the approach is kinematic: the finger follows its APF shape
      g.fsr.push_back(0.0);
      g.setpoint.push_back(samples.empty() ? f.setpoint : samples[0].fingers[i].setpoint);
      g.pressures.push_back({});
    } else {
      g.desired.push_back(curve_world(spec, f.goal.control_points, f.length));
      std::vector<Vec3> c;
      for (const Eigen::Vector2d& q : samples[n].fingers[i].nodes) c.push_back(finger_world(spec, q));
      g.achieved.push_back(c);
      g.fsr.push_back(samples[n].fingers[i].fsr);
      g.setpoint.push_back(samples[n].fingers[i].setpoint);
      g.pressures.push_back(samples[n].fingers[i].pressures);
    }
  }
  return g;
}

// ---- the envelope --------------------------------------------------------------------------------

struct EnvelopeJob {
  gripper::GraspScene base;  // a copy: the workers never touch the live simulation
  gripper::EnvelopeSpec spec;
  std::vector<gripper::EnvelopeCap> caps;
  std::vector<gripper::EnvelopeRow> rows;      // rows[k] is written by the one worker that took k
  std::unique_ptr<std::atomic<bool>[]> done;   // then released here
  std::atomic<std::size_t> next{0};
  std::atomic<bool> cancel{false};
  std::atomic<int> active{0};                  // workers still running
  std::vector<std::thread> threads;            // none: envelope_poll computes a cell per call
  std::function<void(std::size_t)> after_row;

  // One cell: its row, or (should the grasp throw) a refusal naming why.
  void compute(std::size_t k) {
    try {
      rows[k] = gripper::envelope_row(base, spec, caps[k]);
    } catch (const std::exception& e) {
      gripper::EnvelopeRow r;
      r.cap = caps[k], r.refused = true, r.causes = {"refused"}, r.messages = {std::string("the grasp failed: ") + e.what()};
      rows[k] = r;
    }
    done[k].store(true, std::memory_order_release);
    if (after_row) after_row(k);
  }
  void work() {
    for (std::size_t k; !cancel.load() && (k = next++) < caps.size();) compute(k);
    active.fetch_sub(1);
  }
  bool finished() const { return threads.empty() ? cancel.load() || next.load() >= caps.size() : active.load() == 0; }
  void join() {
    for (std::thread& t : threads)
      if (t.joinable()) t.join();
  }
  ~EnvelopeJob() {
    cancel = true;
    join();
  }
};

std::size_t GraspEnvelope::done_count() const { return static_cast<std::size_t>(std::count(done.begin(), done.end(), 1)); }
bool GraspEnvelope::running() const { return job && !job->cancel.load(); }

gripper::EnvelopeSpec envelope_default(const gripper::GraspScene& scene) {
  gripper::EnvelopeSpec e;
  const gripper::CapSpec& c = scene.cap;
  const double d = std::clamp(c.diameter, 0.025, 0.19), z = std::clamp(c.depth, 0.003, 0.29);
  e.diameters = {d - 0.010, d + 0.010, 5};
  e.depths = {z - 0.002, z + 0.002, 3};
  const double rim = std::clamp(std::round(c.rim_angle * 180.0 / kRodPi * 10) / 10, 95.0, 175.0);
  e.rims = {rim, rim, 1};
  e.shapes = {c.shape == gripper::CapShape::ellipsoid ? gripper::CapShape::ellipsoid : gripper::CapShape::sphere};
  if (c.shape == gripper::CapShape::ellipsoid && c.diameter > 0) e.ellipsoid_ratio = c.height / (0.5 * c.diameter);
  e.push = scene.push ? scene.push->force.head<2>().norm() : 0.0;
  if (scene.push && e.push > 0) e.push_direction = std::atan2(scene.push->force.y(), scene.push->force.x()) * 180.0 / kRodPi;
  return e;
}

std::string envelope_check(const gripper::EnvelopeSpec& e) {
  const auto sweep = [](const gripper::Sweep& w, const char* name, double lo, double hi, double unit, const char* u) -> std::string {
    const std::string range = " (" + format_number(lo * unit) + " to " + format_number(hi * unit) + " " + u + ")";
    if (!(w.count >= 1 && w.count <= 50)) return std::string(name) + ": the count must be from 1 to 50";
    if (!(w.from >= lo && w.from <= hi) || (w.count > 1 && !(w.to >= lo && w.to <= hi))) return std::string(name) + " must lie within the gripper's range" + range;
    if (w.count > 1 && !(w.to > w.from)) return std::string(name) + ": 'to' must be above 'from' when the count is above 1";
    return "";
  };
  for (const std::string& why : {sweep(e.diameters, "the diameters", 0.005, 0.2, 1e3, "mm"), sweep(e.depths, "the depths", 0.001, 0.3, 1e3, "mm"),
                                 sweep(e.rims, "the rim angles", 95.0, 175.0, 1.0, "deg")})
    if (!why.empty()) return why;
  if (e.shapes.empty()) return "choose a shape: sphere, ellipsoid or both";
  if (!(e.push >= 0 && e.push <= 20)) return "the push must be from 0 to 20 N";
  if (!std::isfinite(e.push_direction)) return "the push's direction must be an angle";
  if (!(e.ellipsoid_ratio > 0.05 && e.ellipsoid_ratio <= 2.0)) return "the ellipsoid's height ratio must be from 0.05 to 2";
  const std::size_t n = e.shapes.size() * e.diameters.count * e.depths.count * e.rims.count;
  if (n > 5000) return std::to_string(n) + " caps: at most 5000 (phstudio grasp-envelope takes larger sweeps)";
  return "";
}

Result<gripper::EnvelopeSpec> envelope_spec_from_json(const Json& j, const gripper::EnvelopeSpec& base, const std::string& path) {
  if (!j.is_object()) return Error{path, j.dump(), "must be an object {diameters, depths, rims, shapes, push, push_direction}"};
  gripper::EnvelopeSpec e = base;
  for (const auto& [key, value] : j.items())
    if (key != "diameters" && key != "depths" && key != "rims" && key != "shapes" && key != "push" && key != "push_direction")
      return Error{path + "." + key, value.dump(), "is not a sweep field (diameters, depths, rims, shapes, push, push_direction)"};
  const auto sweep = [&](const char* key, double unit, gripper::Sweep& out) -> std::optional<Error> {
    if (!j.contains(key)) return std::nullopt;
    const Json& v = j[key];
    const std::string p = path + "." + key;
    if (v.is_number()) {
      out = {v.get<double>() * unit, v.get<double>() * unit, 1};
      return std::nullopt;
    }
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number_integer())
      return Error{p, v.dump(), "must be [from, to, count] (count a whole number) or one number"};
    out = {v[0].get<double>() * unit, v[1].get<double>() * unit, v[2].get<int>()};
    return std::nullopt;
  };
  if (auto err = sweep("diameters", 1e-3, e.diameters)) return *err;
  if (auto err = sweep("depths", 1e-3, e.depths)) return *err;
  if (auto err = sweep("rims", 1.0, e.rims)) return *err;
  if (j.contains("shapes")) {
    const Json& v = j["shapes"];
    e.shapes.clear();
    if (!v.is_array()) return Error{path + ".shapes", v.dump(), "must be a list of \"sphere\" and \"ellipsoid\""};
    for (const Json& s : v) {
      if (s == "sphere") e.shapes.push_back(gripper::CapShape::sphere);
      else if (s == "ellipsoid") e.shapes.push_back(gripper::CapShape::ellipsoid);
      else return Error{path + ".shapes", s.dump(), "is not \"sphere\" or \"ellipsoid\""};
    }
  }
  for (const char* key : {"push", "push_direction"})
    if (j.contains(key)) {
      if (!j[key].is_number()) return Error{path + "." + key, j[key].dump(), "must be a number"};
      (std::string(key) == "push" ? e.push : e.push_direction) = j[key].get<double>();
    }
  const std::string why = envelope_check(e);
  if (!why.empty()) return Error{path, j.dump(), why};
  return e;
}

namespace {
void launch(EnvelopeJob& job, unsigned threads) {
#ifdef __EMSCRIPTEN__
  threads = 0;  // no threads in the page: envelope_poll computes the cells
#endif
  if (threads == 0) return;
  for (unsigned t = 0; t < threads && t < job.caps.size(); ++t) {
    job.active.fetch_add(1);
    try {
      job.threads.emplace_back([&job] { job.work(); });
    } catch (const std::system_error&) {  // no more threads: those started do the work, or poll does
      job.active.fetch_sub(1);
      break;
    }
  }
}

void take_rows(GraspEnvelope& e) {
  const EnvelopeJob& job = *e.job;
  for (std::size_t k = 0; k < job.caps.size(); ++k)
    if (!e.done[k] && job.done[k].load(std::memory_order_acquire)) e.rows[k] = job.rows[k], e.done[k] = 1;
}
}  // namespace

std::string envelope_start(GraspModel& m, unsigned threads, std::function<void(std::size_t)> after_row) {
  if (!m.loaded) return "no grasp scene is open";
  const std::string why = envelope_check(m.envelope.spec);
  if (!why.empty()) return why;
  GraspEnvelope& e = m.envelope;
  envelope_cancel(m);
  if (e.job) e.retired.push_back(std::move(e.job));
  auto job = std::make_shared<EnvelopeJob>();
  job->base = m.opened;
  job->spec = e.spec;
  job->caps = gripper::envelope_caps(e.spec, m.opened.cap);
  job->rows.resize(job->caps.size());
  job->done = std::make_unique<std::atomic<bool>[]>(job->caps.size());
  for (std::size_t k = 0; k < job->caps.size(); ++k) job->done[k].store(false);
  job->after_row = std::move(after_row);
  e.computed = e.spec;
  e.caps = job->caps;
  e.rows.assign(e.caps.size(), gripper::EnvelopeRow{});
  e.done.assign(e.caps.size(), 0);
  e.cancelled = false;
  const std::optional<std::size_t> here = envelope_marker(e.computed, m.sim.scene.cap);
  e.map = here ? envelope_map_of(e.computed, *here) : 0;
  e.job = job;
  launch(*job, threads == 0 ? std::clamp(std::thread::hardware_concurrency(), 1u, 8u) : threads);
  return "";
}

void envelope_cancel(GraspModel& m) {
  if (m.envelope.job) m.envelope.job->cancel = true;
}

void envelope_poll(GraspModel& m) {
  GraspEnvelope& e = m.envelope;
  e.retired.erase(std::remove_if(e.retired.begin(), e.retired.end(), [](const std::shared_ptr<EnvelopeJob>& j) { return j->finished(); }), e.retired.end());
  if (!e.job) return;
  EnvelopeJob& job = *e.job;
  if (job.threads.empty() && !job.finished()) {
    const std::size_t k = job.next++;
    if (k < job.caps.size()) job.compute(k);
  }
  take_rows(e);
  if (job.finished()) {
    e.cancelled = job.cancel.load() && e.done_count() < e.caps.size();
    e.job.reset();  // joins its threads, all done
  }
}

void envelope_wait(GraspModel& m) {
  GraspEnvelope& e = m.envelope;
  for (const std::shared_ptr<EnvelopeJob>& j : e.retired) j->join();
  if (e.job) {
    if (e.job->threads.empty())
      while (!e.job->finished()) envelope_poll(m);
    else
      e.job->join();
  }
  envelope_poll(m);
}

namespace {
// The index along one axis nearest x, when x is within half a step of the axis (tol for one value).
std::optional<int> nearest(const gripper::Sweep& w, double x, double tol) {
  if (w.count <= 1) return std::abs(x - w.from) <= tol ? std::optional<int>(0) : std::nullopt;
  const double step = (w.to - w.from) / (w.count - 1), eps = 1e-9 * std::max(1.0, std::abs(step));
  if (x < w.from - 0.5 * step - eps || x > w.to + 0.5 * step + eps) return std::nullopt;
  return std::clamp(static_cast<int>(std::lround((x - w.from) / step)), 0, w.count - 1);
}
}  // namespace

std::optional<std::size_t> envelope_marker(const gripper::EnvelopeSpec& spec, const gripper::CapSpec& cap) {
  const auto s = std::find(spec.shapes.begin(), spec.shapes.end(), cap.shape);
  if (s == spec.shapes.end()) return std::nullopt;
  const std::optional<int> i = nearest(spec.diameters, cap.diameter, 0.001), j = nearest(spec.depths, cap.depth, 0.001),
                           k = nearest(spec.rims, cap.rim_angle * 180.0 / kRodPi, 2.5);
  if (!i || !j || !k) return std::nullopt;
  const std::size_t si = static_cast<std::size_t>(s - spec.shapes.begin());
  return ((si * spec.diameters.count + *i) * spec.depths.count + *j) * spec.rims.count + *k;
}

int envelope_map_count(const gripper::EnvelopeSpec& spec) { return static_cast<int>(spec.shapes.size()) * spec.rims.count; }

int envelope_map_of(const gripper::EnvelopeSpec& spec, std::size_t cell) {
  const std::size_t per_shape = static_cast<std::size_t>(spec.diameters.count) * spec.depths.count * spec.rims.count;
  return static_cast<int>(cell / per_shape) * spec.rims.count + static_cast<int>(cell % spec.rims.count);
}

std::size_t envelope_cell(const gripper::EnvelopeSpec& spec, int map, int i, int j) {
  const std::size_t s = static_cast<std::size_t>(map / spec.rims.count), k = static_cast<std::size_t>(map % spec.rims.count);
  return ((s * spec.diameters.count + i) * spec.depths.count + j) * spec.rims.count + k;
}

std::string envelope_open_cell(GraspModel& m, std::size_t cell) {
  const GraspEnvelope& e = m.envelope;
  if (!m.loaded) return "no grasp scene is open";
  if (cell >= e.caps.size()) return "no envelope cell " + std::to_string(cell) + " (the map has " + std::to_string(e.caps.size()) + ")";
  gripper::GraspScene scene = m.opened;  // the cell's own run: its cap and the sweep's push (envelope_row)
  scene.cap = e.caps[cell].cap;
  scene.push.reset();
  if (e.computed.push > 0) {
    const double a = e.computed.push_direction * kRodPi / 180.0;
    gripper::PushSpec p;
    p.force = e.computed.push * Vec3(std::cos(a), std::sin(a), 0.0);
    scene.push = p;
  }
  return grasp_start(m, scene);
}

std::string envelope_verdict(const GraspEnvelope& e, std::size_t cell) {
  if (cell >= e.done.size() || !e.done[cell]) return "pending";
  const gripper::EnvelopeRow& r = e.rows[cell];
  if (r.holds) return "holds";
  return r.causes.empty() ? (r.refused ? "refused" : "incomplete") : r.causes.front();
}

const std::vector<std::string>& envelope_causes() {
  static const std::vector<std::string> causes = {"shape_bound", "force_band", "pressure_limit", "through_flesh", "left_grasp", "finger_too_short",
                                                  "slide_stop", "cap_above_palm", "approach_cut", "approach_stalled", "incomplete", "refused"};
  return causes;
}

const char* envelope_cause_words(const std::string& c) {
  static const std::pair<const char*, const char*> words[] = {
      {"holds", "holds"}, {"pending", "pending"}, {"shape_bound", "shape off the goal"}, {"force_band", "force out of band"},
      {"pressure_limit", "pressure limit"}, {"through_flesh", "through the flesh"}, {"left_grasp", "left the grasp"},
      {"finger_too_short", "finger too short"}, {"slide_stop", "slide at its stop"}, {"cap_above_palm", "cap above the palm"},
      {"approach_cut", "approach cut the cap"}, {"approach_stalled", "approach stalled"}, {"incomplete", "run incomplete"},
      {"refused", "refused"}};
  for (const auto& [code, text] : words)
    if (c == code) return text;
  return c.c_str();
}

namespace {
OrderedJson finite(double x) { return std::isfinite(x) ? OrderedJson(x) : OrderedJson(nullptr); }
OrderedJson sweep_json(const gripper::Sweep& w, double unit) { return OrderedJson::array({finite(w.from * unit), finite(w.to * unit), w.count}); }
}  // namespace

OrderedJson envelope_state_json(const GraspModel& m) {
  const GraspEnvelope& e = m.envelope;
  OrderedJson j;
  const std::size_t done = e.done_count();
  j["state"] = e.caps.empty() ? "none" : e.job ? (e.job->cancel.load() ? "cancelling" : "running") : e.cancelled ? "cancelled" : "done";
  const auto spec_json = [](const gripper::EnvelopeSpec& s) {
    OrderedJson o;
    o["diameters_mm"] = sweep_json(s.diameters, 1e3);
    o["depths_mm"] = sweep_json(s.depths, 1e3);
    o["rims_deg"] = sweep_json(s.rims, 1.0);
    OrderedJson shapes = OrderedJson::array();
    for (gripper::CapShape c : s.shapes) shapes.push_back(gripper::cap_shape_name(c));
    o["shapes"] = shapes;
    o["ellipsoid_ratio"] = finite(s.ellipsoid_ratio);
    o["push"] = finite(s.push);
    o["push_direction_deg"] = finite(s.push_direction);
    return o;
  };
  j["sweep"] = spec_json(e.spec);
  if (e.caps.empty()) return j;
  j["computed"] = spec_json(e.computed);
  j["caps"] = e.caps.size();
  j["done"] = done;
  int holds = 0;
  for (std::size_t k = 0; k < e.caps.size(); ++k) holds += e.done[k] && e.rows[k].holds;
  j["holds"] = holds;
  j["map"] = e.map;
  if (m.loaded)
    if (const std::optional<std::size_t> here = envelope_marker(e.computed, m.sim.scene.cap)) j["current"] = *here;
  OrderedJson cells = OrderedJson::array();
  for (std::size_t k = 0; k < e.caps.size(); ++k) {
    OrderedJson c;
    if (e.done[k]) {
      c = gripper::envelope_row_json(e.rows[k]);
    } else {
      gripper::EnvelopeRow pending;
      pending.cap = e.caps[k];
      const OrderedJson r = gripper::envelope_row_json(pending);
      c["cap"] = r["cap"];
      c["index"] = r["index"];
    }
    c["verdict"] = envelope_verdict(e, k);
    cells.push_back(c);
  }
  j["cells"] = cells;
  return j;
}

OrderedJson grasp_state_json(const GraspModel& m) {
  OrderedJson j;
  j["loaded"] = m.loaded;
  if (!m.loaded) return j;
  j["path"] = m.path;
  j["time"] = m.time;
  j["approach_time"] = m.approach_time();
  j["pushed"] = m.pushed;
  j["computed_until"] = m.computed_until();
  const gripper::CapSpec& c = m.sim.scene.cap;
  j["cap"] = {{"shape", gripper::cap_shape_name(c.shape)}, {"diameter", c.diameter}, {"depth", c.depth}, {"rim_angle_deg", c.rim_angle * 180.0 / kRodPi}};
  j["summary"] = gripper::grasp_summary_json(m.sim.scene, m.sim.result);
  j["envelope"] = envelope_state_json(m);
  return j;
}

}  // namespace ph::ui
