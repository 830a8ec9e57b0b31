#include "ui/grasp_model.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/ph_curve.hpp"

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

std::string grasp_open(GraspModel& m, const std::string& path) {
  Result<gripper::GraspScene> s = load_grasp_file(path);
  if (!s) return s.error().message();
  Result<gripper::GraspSim> sim = gripper::start_grasp(*s);
  if (!sim) return sim.error().message();
  m.path = path;
  m.sim = std::move(sim.value());
  gripper::step_grasp(m.sim);  // the regulation's first sample: the goal's pressures
  gripper::judge_grasp(m.sim);
  m.loaded = true;
  m.time = 0.0;
  m.pushed = false;
  m.playing = true;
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
      g.pressures.push_back({});
    } else {
      g.desired.push_back(curve_world(spec, f.goal.control_points, f.length));
      std::vector<Vec3> c;
      for (const Eigen::Vector2d& q : samples[n].fingers[i].nodes) c.push_back(finger_world(spec, q));
      g.achieved.push_back(c);
      g.fsr.push_back(samples[n].fingers[i].fsr);
      g.pressures.push_back(samples[n].fingers[i].pressures);
    }
  }
  return g;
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
  j["summary"] = gripper::grasp_summary_json(m.sim.scene, m.sim.result);
  return j;
}

}  // namespace ph::ui
