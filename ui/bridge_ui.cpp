// The Bridge panel (ui/bridge_panel.hpp): the console to a rig, and the replay of a recorded session.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/bridge_log.hpp"
#include "ui/studio_ui.hpp"

namespace ph::ui {
namespace {

using namespace ph::bridge;

void tip(const char* text) { item_tip(text); }  // beside the item, wrapped (ui/plot.hpp)

// The goal of the arm's present shape, with the actuator's limits: what a connection commands.
Result<ShapeGoal> goal_of(const Studio& s) {
  if (!s.doc.scene.actuator) return Error{"actuator", "", "the scene has no actuator (the rig's chambers)"};
  return shape_goal(rod_frame_control_points(s, s.derived), s.doc.scene.actuator->segments);
}

SafetyConfig safety_of(const Studio& s) { return safety_for(s.doc.scene.actuator->segments); }

// The measured shape (rod frame) of a telemetry's markers, drawn in the world.
void show_measured(StudioApp& app, const std::optional<Telemetry>& t) {
  app.view.measured_markers.clear(), app.view.measured_curve.clear();
  app.bridge.measured.reset();
  if (!t || !app.bridge.goal) return;
  for (const Vec3& m : t->markers) app.view.measured_markers.push_back(rod_to_world(app.studio, m));
  Result<MeasuredShape> m = measured_shape(t->markers, *app.bridge.goal);
  if (!m) return;
  app.bridge.measured = *m;
  for (const Vec3& p : m->points) app.view.measured_curve.push_back(rod_to_world(app.studio, p));
}

void bars(const char* label, const std::vector<double>& commanded, const std::vector<double>& measured, const std::vector<double>& limits, PressureUnit u) {
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const double c = i < commanded.size() ? commanded[i] : 0.0, m = i < measured.size() ? measured[i] : 0.0, lim = std::max(1.0, limits[i]);
    char text[96];
    const char* f = u == PressureUnit::kPa ? "%s %zu: cmd %.1f / meas %.1f %s (max %.0f)" : "%s %zu: cmd %.3f / meas %.3f %s (max %.2f)";
    std::snprintf(text, sizeof text, f, label, i + 1, pressure_in(c, u), pressure_in(m, u), pressure_unit_name(u), pressure_in(lim, u));
    ImGui::ProgressBar(static_cast<float>(std::clamp(m / lim, 0.0, 1.0)), ImVec2(-1, 0), text);
    // the commanded set-point as a tick over the measured bar
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    const float x = a.x + static_cast<float>(std::clamp(c / lim, 0.0, 1.0)) * (b.x - a.x);
    ImGui::GetWindowDrawList()->AddLine(ImVec2(x, a.y), ImVec2(x, b.y), IM_COL32(255, 230, 80, 255), 2.0f);
  }
}

void errors_line(const StudioApp& app) {
  if (!app.bridge.measured) {
    ImGui::TextDisabled("measured shape: no markers yet");
    return;
  }
  const ShapeError& e = app.bridge.measured->error;
  ImGui::Text("measured vs model: mean %.2f, max %.2f, tip %.2f mm", 1e3 * e.mean, 1e3 * e.max, 1e3 * e.tip);
  tip("Thesis 4.5: the PH curve through the markers (cyan) against the model's shape under the commanded pressures, at equal arc lengths");
}

}  // namespace

std::string bridge_connect(StudioApp& app) {
  if (!app.host.bridge) return "no rig link here (a browser): replay only";
  Result<ShapeGoal> g = goal_of(app.studio);
  if (!g) return g.error().message();
  app.bridge.goal = *g;
  app.bridge.goal_polygon = app.studio.derived.control_points;
  app.bridge.replay.reset();
  SafetyConfig safety = safety_of(app.studio);
  if (app.bridge.connect.watchdog > 0.0) safety.watchdog = app.bridge.connect.watchdog;
  return app.host.bridge->connect(app.bridge.connect, *g, safety);
}

std::string bridge_load_replay(StudioApp& app, const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "cannot read " + path;
  std::stringstream ss;
  ss << f.rdbuf();
  Result<Recording> r = read_recording(ss.str());
  if (!r) return path + ": " + r.error().message();
  Result<ShapeGoal> g = goal_of(app.studio);
  if (g) app.bridge.goal = *g;
  BridgeReplay rep;
  rep.recording = *r, rep.file = path;
  app.bridge.replay = rep;
  return "";
}

void bridge_frame(StudioApp& app) {
  BridgeUi& b = app.bridge;
  if (b.replay) {  // the recording's clock: the view only, never a rig
    BridgeReplay& r = *b.replay;
    if (r.playing) {
      r.t += r.rate * ImGui::GetIO().DeltaTime;
      if (r.t > r.recording.duration) r.t = r.loop ? 0.0 : r.recording.duration, r.playing = r.loop;
    }
    const Recording::Rx* x = telemetry_at(r.recording, r.t);
    show_measured(app, x ? x->packet : std::nullopt);
    return;
  }
  b.snap = app.host.bridge ? app.host.bridge->snapshot() : BridgeSnapshot{};
  if (!b.snap.connected) {
    app.view.measured_markers.clear(), app.view.measured_curve.clear();
    return;
  }
  if (app.studio.derived.control_points != b.goal_polygon) {  // the arm was edited: a new goal
    b.goal_polygon = app.studio.derived.control_points;
    if (Result<ShapeGoal> g = goal_of(app.studio)) {
      b.goal = *g;
      app.host.bridge->set_goal(*g);
    }
  }
  show_measured(app, b.snap.last);
}

void bridge_panel(StudioApp& app) {
  BridgeUi& b = app.bridge;
  BridgeSnapshot& s = b.snap;
  if (app.host.bridge) {
    if (!s.connected) {
      static char rig[64] = "127.0.0.1:5005";
      ImGui::SetNextItemWidth(150);
      if (ImGui::InputText("rig", rig, sizeof rig)) b.connect.rig = rig;
      int codec = b.connect.codec == Codec::json ? 0 : 1;
      ImGui::SameLine();
      ImGui::SetNextItemWidth(70);
      if (ImGui::Combo("##codec", &codec, "json\0f64\0")) b.connect.codec = codec == 0 ? Codec::json : Codec::f64;
      if (ImGui::Button("Connect")) b.message = bridge_connect(app);
      tip("Opens the link and starts the 1 kHz loop in idle (zero pressures); arm once telemetry is live");
    } else {
      ImGui::Text("%s (%s): %s", s.rig.c_str(), s.codec.c_str(), mode_name(s.state.mode));
      ImGui::SameLine();
      if (ImGui::SmallButton("Disconnect")) app.host.bridge->disconnect();
      ImGui::TextColored(s.live ? ImVec4(0.4f, 1, 0.4f, 1) : ImVec4(1, 0.4f, 0.3f, 1), s.live ? "link live" : "no telemetry");
      ImGui::SameLine();
      ImGui::Text("| rx %.0f/s tx %.0f/s | loss %.1f %% | latency %.1f ms", s.rx_rate, s.tx_rate, 100 * s.loss, s.latency_ms);
      const Counters& c = s.state.counters;
      ImGui::Text("dropped: %llu dup, %llu out of order, %llu stale, %llu malformed | watchdog trips %llu", (unsigned long long)c.duplicate,
                  (unsigned long long)c.out_of_order, (unsigned long long)c.stale, (unsigned long long)c.malformed, (unsigned long long)c.watchdog_trips);
      for (Request r : {Request::arm, Request::run, Request::hold, Request::vent, Request::reset}) {
        if (ImGui::Button(request_name(r))) app.host.bridge->request(r);
        ImGui::SameLine();
      }
      ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.75f, 0.1f, 0.1f, 1));
      if (ImGui::Button("E-STOP (F9)")) app.host.bridge->request(Request::estop);
      ImGui::PopStyleColor();
      tip("Vents at once and latches until reset; reset returns to idle (disarmed). A real rig also needs a hardwired e-stop.");
      bars("ch", s.state.commanded, s.last ? s.last->pressures : std::vector<double>{}, s.limits, app.pressure_unit);
      if (s.last && !s.last->faults.empty()) {
        std::string f;
        for (const std::string& x : s.last->faults) f += (f.empty() ? "" : ", ") + x;
        ImGui::TextColored(ImVec4(1, 0.6f, 0.2f, 1), "rig faults: %s", f.c_str());
      }
      errors_line(app);
      for (std::size_t i = s.events.size() > 4 ? s.events.size() - 4 : 0; i < s.events.size(); ++i)
        ImGui::TextDisabled("%.3f s  %s", s.events[i].first, s.events[i].second.c_str());
    }
  } else {
    ImGui::TextDisabled("no rig link here: replay a recorded session");
  }
  if (!b.message.empty()) ImGui::TextColored(ImVec4(1, 0.5f, 0.4f, 1), "%s", b.message.c_str());
  ImGui::Separator();
  if (!b.replay) {
    static char file[256] = "bridge.log";
    ImGui::SetNextItemWidth(180);
    ImGui::InputText("##replay", file, sizeof file);
    ImGui::SameLine();
    if (ImGui::Button("Replay")) b.message = bridge_load_replay(app, file);
    tip("Open a recorded session (phstudio bridge --log) and scrub through it; it drives the view only, never a rig");
    return;
  }
  BridgeReplay& r = *b.replay;
  ImGui::Text("replay %s: %zu received, %zu sent, %.2f s", r.file.c_str(), r.recording.rx.size(), r.recording.tx.size(), r.recording.duration);
  double t = r.t;
  const double t0 = 0.0, t1 = std::max(1e-3, r.recording.duration);
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderScalar("##t", ImGuiDataType_Double, &t, &t0, &t1, "t = %.3f s")) r.t = t, r.playing = false;
  if (ImGui::Button(r.playing ? "Pause" : "Play")) r.playing = !r.playing;
  ImGui::SameLine();
  if (ImGui::Button("Step")) r.t = next_packet_time(r.recording, r.t), r.playing = false;
  ImGui::SameLine();
  ImGui::SetNextItemWidth(80);
  double rate = r.rate;
  const double slow = 0.1, fast = 4.0;
  if (ImGui::SliderScalar("rate", ImGuiDataType_Double, &rate, &slow, &fast, "%.1fx")) r.rate = rate;
  ImGui::SameLine();
  ImGui::Checkbox("loop", &r.loop);
  const Recording::Rx* x = telemetry_at(r.recording, r.t);
  const Recording::Tx* c = command_at(r.recording, r.t);
  std::vector<double> limits;
  if (app.studio.doc.scene.actuator) limits = safety_of(app.studio).p_max;
  if (c) ImGui::Text("command %llu: %s", (unsigned long long)c->packet.seq, mode_name(c->packet.mode));
  bars("ch", c ? c->packet.pressures : std::vector<double>{}, x && x->packet ? x->packet->pressures : std::vector<double>{}, limits, app.pressure_unit);
  errors_line(app);
  for (const auto& e : r.recording.events)
    if (e.first <= r.t && e.first > r.t - 2.0) ImGui::TextDisabled("%.3f s  %s", e.first, e.second.c_str());
  if (ImGui::Button("Close replay")) b.replay.reset(), app.view.measured_markers.clear(), app.view.measured_curve.clear();
}

OrderedJson bridge_state_json(const StudioApp& app) {
  const BridgeUi& b = app.bridge;
  OrderedJson j;
  j["connected"] = b.snap.connected;
  j["mode"] = mode_name(b.snap.state.mode);
  j["live"] = b.snap.live;
  j["sent"] = b.snap.sent, j["received"] = b.snap.received, j["accepted"] = b.snap.state.counters.accepted;
  j["watchdog_trips"] = b.snap.state.counters.watchdog_trips;
  j["commanded"] = b.snap.state.commanded;
  j["measured_pressures"] = b.snap.last ? OrderedJson(b.snap.last->pressures) : OrderedJson(nullptr);
  if (b.measured) j["shape_error"] = {{"mean", b.measured->error.mean}, {"max", b.measured->error.max}, {"tip", b.measured->error.tip}};
  else j["shape_error"] = nullptr;
  OrderedJson ev = OrderedJson::array();
  for (const auto& e : b.snap.events) ev.push_back(e.second);
  j["events"] = ev;
  if (b.replay) j["replay"] = {{"file", b.replay->file}, {"t", b.replay->t}, {"duration", b.replay->recording.duration}, {"received", b.replay->recording.rx.size()}};
  j["message"] = b.message;
  return j;
}

}  // namespace ph::ui
