// The Gripper window (thesis chapter 5): the three-finger gripper and the cap in 3D, drawn with ImGui's
// draw lists; the desired (dashed) and achieved (solid) fingers, the FSR pads coloured by their force;
// the curvature tracking (Fig. 5.14a, 5.15b) and force (Fig. 5.14b, 5.16b) plots; the push button.
#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "ui/plot.hpp"
#include "ui/studio_ui.hpp"

namespace ph::ui {
namespace {

constexpr double kPi = 3.14159265358979323846;
const ImU32 kFingerColour[] = {IM_COL32(240, 150, 60, 255), IM_COL32(70, 200, 190, 255), IM_COL32(170, 120, 240, 255), IM_COL32(220, 220, 90, 255)};
ImU32 finger_colour(std::size_t i) { return kFingerColour[i % 4]; }

void tip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

// An orthographic view of the gripper: yaw about z, then pitch; the palm's centre a little above the
// view's middle.
struct View {
  ImVec2 centre;
  double scale, yaw, pitch;
  Vec3 focus;
  ImVec2 operator()(const Vec3& p) const {
    const Vec3 q = p - focus;
    const double x = std::cos(yaw) * q.x() + std::sin(yaw) * q.y(), depth = -std::sin(yaw) * q.x() + std::cos(yaw) * q.y();
    const double up = std::cos(pitch) * q.z() + std::sin(pitch) * depth;
    return ImVec2(float(centre.x + scale * x), float(centre.y - scale * up));
  }
};

void polyline(ImDrawList* dl, const View& v, const std::vector<Vec3>& pts, ImU32 c, float width, bool dashed = false) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    if (!dashed || i % 2 == 0) dl->AddLine(v(pts[i]), v(pts[i + 1]), c, width);
}

void draw_cap(ImDrawList* dl, const View& v, const gripper::GraspScene& scene, const Eigen::Vector2d& shift) {
  const Result<gripper::CapProfile> cap = gripper::cap_profile(scene.cap);
  if (!cap) return;
  const std::vector<Eigen::Vector2d>& m = cap->meridian;
  const ImU32 line = IM_COL32(205, 175, 135, 200), rim = IM_COL32(230, 200, 160, 255);
  for (int k = 0; k < 16; ++k) {  // meridians
    const double a = 2 * kPi * k / 16;
    std::vector<Vec3> pts;
    for (const Eigen::Vector2d& q : m) pts.emplace_back(shift.x() + q.x() * std::cos(a), shift.y() + q.x() * std::sin(a), q.y());
    polyline(dl, v, pts, line, 1.5f);
  }
  for (std::size_t i = m.size() / 6; i < m.size(); i += m.size() / 6) {  // parallels, and the rim
    std::vector<Vec3> pts;
    const std::size_t j = std::min(i, m.size() - 1);
    for (int k = 0; k <= 48; ++k) pts.emplace_back(shift.x() + m[j].x() * std::cos(2 * kPi * k / 48), shift.y() + m[j].x() * std::sin(2 * kPi * k / 48), m[j].y());
    polyline(dl, v, pts, j + 1 == m.size() ? rim : line, j + 1 == m.size() ? 2.5f : 1.5f);
  }
}

void draw_palm(ImDrawList* dl, const View& v, const gripper::GripperSpec& g) {
  std::vector<ImVec2> ring;
  for (int k = 0; k < 48; ++k) ring.push_back(v(Vec3(g.palm_radius * std::cos(2 * kPi * k / 48), g.palm_radius * std::sin(2 * kPi * k / 48), 0.0)));
  dl->AddConvexPolyFilled(ring.data(), static_cast<int>(ring.size()), IM_COL32(110, 115, 125, 150));
  dl->AddPolyline(ring.data(), static_cast<int>(ring.size()), IM_COL32(170, 175, 185, 255), ImDrawFlags_Closed, 2.0f);
  for (const gripper::FingerSpec& f : g.fingers)  // the slides
    dl->AddLine(v(Vec3(g.slide_min * std::cos(f.azimuth), g.slide_min * std::sin(f.azimuth), 0)), v(Vec3(g.slide_max * std::cos(f.azimuth), g.slide_max * std::sin(f.azimuth), 0)),
                IM_COL32(60, 60, 70, 255), 4.0f);
}

// The 3D view in a square of `size`; dragging inside orbits it, the wheel zooms.
void gripper_view(GraspUi& ui, const GraspFrame& fr, ImVec2 size) {
  const gripper::GraspScene& scene = ui.model.sim.scene;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("view3d", size);
  if (ImGui::IsItemActive() && ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
    const ImVec2 d = ImGui::GetIO().MouseDelta;
    ui.yaw -= 0.01f * d.x;
    ui.pitch = std::clamp(ui.pitch + 0.01f * d.y, -1.5f, 1.5f);
  }
  if (ImGui::IsItemHovered() && ImGui::GetIO().MouseWheel != 0) ui.zoom = std::clamp(ui.zoom * std::pow(1.1f, ImGui::GetIO().MouseWheel), 0.3f, 5.0f);
  tip("Drag to orbit, wheel to zoom. Dashed: each finger's desired shape (the APF's during the approach, the goal after); solid: the finger (the contact equilibrium); dots: the FSR pads, brighter with more force.");
  dl->PushClipRect(p0, ImVec2(p0.x + size.x, p0.y + size.y), true);
  dl->AddRectFilled(p0, ImVec2(p0.x + size.x, p0.y + size.y), IM_COL32(24, 26, 30, 255));
  double reach = scene.gripper.palm_radius;
  for (const gripper::FingerSpec& f : scene.gripper.fingers) {
    double L = 0;
    for (const RodSegment& s : f.segments) L += s.length;
    reach = std::max(reach, L);
  }
  const View v{ImVec2(p0.x + 0.5f * size.x, p0.y + 0.5f * size.y), ui.zoom * 0.5 * std::min(size.x, size.y) / reach, ui.yaw, ui.pitch, Vec3(0, 0, -0.5 * reach)};
  draw_palm(dl, v, scene.gripper);
  draw_cap(dl, v, scene, fr.cap_shift);
  for (std::size_t i = 0; i < fr.achieved.size(); ++i) {
    const gripper::FingerSpec& f = scene.gripper.fingers[i];
    polyline(dl, v, fr.achieved[i], finger_colour(i), std::max(2.0f, float(v.scale * f.thickness)));
    polyline(dl, v, fr.desired[i], IM_COL32(255, 255, 255, 220), 1.5f, true);
    // the FSR pad at its arc length along the achieved centreline
    const std::vector<Vec3>& c = fr.achieved[i];
    double L = 0;
    for (const RodSegment& s : f.segments) L += s.length;
    const std::size_t k = std::min(c.size() - 1, static_cast<std::size_t>(std::lround(f.fsr_at / L * (c.size() - 1))));
    const float load = i < fr.fsr.size() ? float(std::clamp(fr.fsr[i] / (2 * ui.model.sim.scene.control.force_setpoint), 0.0, 1.0)) : 0.0f;
    dl->AddCircleFilled(v(c[k]), 4.0f + 4.0f * load, IM_COL32(255, int(255 - 180 * load), int(255 - 220 * load), 255));
    dl->AddText(v(c.back()), finger_colour(i), f.name.c_str());
  }
  dl->PopClipRect();
}

// Which regulation sample the clock is at, and the samples' time axis.
std::size_t sample_index(const GraspModel& m, double t_reg) {
  return std::min(m.sim.result.samples.size() - 1, static_cast<std::size_t>(std::lround(t_reg / m.sim.scene.control.dt)));
}

void plots(GraspUi& ui, const GraspFrame& fr, float width) {
  const GraspModel& m = ui.model;
  const std::size_t now = fr.approaching ? 0 : sample_index(m, fr.t_regulation);
  std::vector<double> t;
  for (std::size_t n = 0; n <= now; ++n) t.push_back(m.sim.result.samples[n].t);
  const std::size_t nf = m.sim.result.fingers.size();
  std::vector<std::vector<double>> fsr(nf);
  for (std::size_t i = 0; i < nf; ++i)
    for (std::size_t n = 0; n <= now; ++n) fsr[i].push_back(m.sim.result.samples[n].fingers[i].fsr);
  std::vector<Series> fs;
  for (std::size_t i = 0; i < nf; ++i) fs.push_back({&fsr[i], finger_colour(i), m.sim.result.fingers[i].name.c_str()});
  plot("force", t, fs, "t (s)", "FSR (N)", ImVec2(width * 0.5f - 6, 150), m.sim.scene.control.force_setpoint, 0.05);
  tip("Each finger's FSR during the regulation (Fig. 5.14b, 5.16b); the magenta line is the set point. A push on the cap moves it and the forces; the regulation raises the proximal pressure while a force decays.");
  ImGui::SameLine();
  const std::size_t f = std::min<std::size_t>(ui.finger, nf - 1);
  const std::size_t np = m.sim.result.fingers[f].goal.pressures.segments.size();
  std::vector<std::vector<double>> bend(np), ref(np);
  for (std::size_t k = 0; k < np; ++k)
    for (std::size_t n = 0; n <= now; ++n) {
      bend[k].push_back(m.sim.result.samples[n].fingers[f].bend[k]);
      ref[k].push_back(m.sim.result.fingers[f].goal.pressures.segments[k].equivalent_curvature(1));
    }
  static const char* const names[] = {"phalange 1", "reference 1", "phalange 2", "reference 2", "phalange 3", "reference 3"};
  std::vector<Series> ks;
  for (std::size_t k = 0; k < np && k < 3; ++k) {
    const ImU32 c = k == 0 ? IM_COL32(90, 170, 255, 255) : k == 1 ? IM_COL32(255, 170, 90, 255) : IM_COL32(150, 230, 120, 255);
    ks.push_back({&bend[k], c, names[2 * k]});
    ks.push_back({&ref[k], (c & 0x00FFFFFF) | 0x90000000, names[2 * k + 1]});
  }
  plot("curvature", t, ks, "t (s)", "bend (1/m)", ImVec2(width * 0.5f - 6, 150), std::nullopt, 1.0);
  tip("The selected finger's bend sensors against each phalange's reference, the goal's equivalent curvature [5.15] (Fig. 5.14a, 5.15b). The proximal phalange bends less than its reference: it presses the cap where the goal only touches it.");
}

void finger_table(const GraspModel& m, const GraspFrame& fr) {
  if (!ImGui::BeginTable("fingers", 6, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) return;
  for (const char* h : {"finger", "L (mm)", "pressures (kPa)", "FSR (N)", "conformity (mm)", "reachable"}) ImGui::TableSetupColumn(h);
  ImGui::TableHeadersRow();
  for (std::size_t i = 0; i < m.sim.result.fingers.size(); ++i) {
    const gripper::FingerResult& f = m.sim.result.fingers[i];
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(finger_colour(i)), "%s", f.name.c_str());
    ImGui::TableNextColumn();
    ImGui::Text("%.0f", 1e3 * f.length);
    ImGui::TableNextColumn();
    std::string p;
    const std::vector<double>& pr = fr.approaching || fr.pressures[i].empty() ? std::vector<double>{} : fr.pressures[i];
    if (pr.empty())
      for (const SegmentInverse& s : f.goal.pressures.segments) p += (p.empty() ? "" : ", ") + fmt(1e-3 * (s.pressures.empty() ? 0.0 : s.pressures[0]), "%.1f");
    else
      for (double x : pr) p += (p.empty() ? "" : ", ") + fmt(1e-3 * x, "%.1f");
    ImGui::TextUnformatted(p.c_str());
    ImGui::TableNextColumn();
    ImGui::Text("%.3f", i < fr.fsr.size() ? fr.fsr[i] : 0.0);
    ImGui::TableNextColumn();
    ImGui::Text("%.2f (%.1f %%)", 1e3 * f.goal.conformity_max, 100 * f.goal.conformity_max / f.length);
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(f.reachable ? "yes" : "no");
  }
  ImGui::EndTable();
}

void toolbar(StudioApp& app) {
  GraspUi& ui = app.grasp;
  GraspModel& m = ui.model;
  if (ImGui::Button(m.playing ? "Pause" : "Play")) m.playing = !m.playing;
  ImGui::SameLine();
  if (ImGui::Button("Restart")) m.time = 0.0, m.playing = true;
  ImGui::SameLine();
  ImGui::SetNextItemWidth(220);
  float t = static_cast<float>(m.time);
  if (ImGui::SliderFloat("##time", &t, 0.0f, static_cast<float>(m.end_time()), "t = %.2f s")) {
    m.playing = false;
    grasp_seek(m, t);
  }
  tip("The clock: the approach, then the regulation.");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::SliderFloat("N##push", &ui.push_force, 0.1f, 3.0f, "%.1f");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::SliderFloat("deg##push", &ui.push_azimuth, -180.0f, 180.0f, "%.0f");
  ImGui::SameLine();
  if (ImGui::Button("Push")) {
    const double a = ui.push_azimuth * kPi / 180;
    const std::string why = grasp_push(m, Vec3(ui.push_force * std::cos(a), ui.push_force * std::sin(a), 0));
    app.host.message = why.empty() ? "pushed the cap" : why;
  }
  tip("Push the cap for 1 s with this force, in this direction (degrees about z from the thumb; 180: away from it), from the clock's time in the regulation.");
}

}  // namespace

std::string open_grasp(StudioApp& app, const std::string& path) {
  const std::string why = grasp_open(app.grasp.model, path);
  if (!why.empty()) return path + ": " + why;
  app.grasp.open = true;
  return "opened " + path;
}

void gripper_window(StudioApp& app) {
  GraspUi& ui = app.grasp;
  grasp_tick(ui.model, ImGui::GetIO().DeltaTime);
  if (!ui.open) return;
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.08f, io.DisplaySize.y * 0.06f), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x * 0.84f, io.DisplaySize.y * 0.86f), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(1.0f);
  if (!ImGui::Begin("Gripper", &ui.open)) {
    ImGui::End();
    return;
  }
  ImGui::SetNextItemWidth(240);
  if (ImGui::BeginCombo("##grasp", ui.model.loaded ? ui.model.sim.scene.name.c_str() : "choose a grasp scene")) {
    for (const std::string& p : app.host.grasp_presets)
      if (ImGui::Selectable(p.substr(p.find_last_of('/') + 1).c_str())) app.host.message = open_grasp(app, p);
    ImGui::EndCombo();
  }
  if (!ui.model.loaded) {
    ImGui::TextWrapped("A three-finger soft gripper grasping a mushroom cap (thesis chapter 5): choose a grasp scene above, or open one "
                       "with File > Open (a scene with \"kind\": \"grasp\"; docs/gripper.md).");
    ImGui::End();
    return;
  }
  ImGui::SameLine();
  toolbar(app);
  const GraspFrame fr = grasp_frame(ui.model);
  const gripper::GraspResult& r = ui.model.sim.result;
  if (r.samples.empty() || r.samples.back().t < r.settle_from)
    ImGui::TextDisabled("the hold is judged from t = %.1f s of the regulation", r.settle_from);
  else
    ImGui::TextColored(r.holds ? ImVec4(0.4f, 0.9f, 0.5f, 1) : ImVec4(1, 0.45f, 0.4f, 1), "%s", r.holds ? "holds: every FSR within 10 % of the set point after the push" : "does not hold");
  ImGui::SameLine();
  ImGui::TextDisabled("| %s, t = %.2f s%s", fr.approaching ? "approach (APF [5.18])" : "regulation (5.5.2)", fr.approaching ? ui.model.time : fr.t_regulation,
                      ui.model.pushed ? ", pushed" : "");
  for (const std::string& msg : r.messages) ImGui::TextColored(ImVec4(1, 0.7f, 0.4f, 1), "%s", msg.c_str());
  const float w = ImGui::GetContentRegionAvail().x, h = ImGui::GetContentRegionAvail().y;
  const float side = std::max(200.0f, std::min(w * 0.55f, h - 180.0f));
  gripper_view(ui, fr, ImVec2(side, side));
  ImGui::SameLine();
  ImGui::BeginGroup();
  finger_table(ui.model, fr);
  ImGui::Text("cap shift %.2f, %.2f mm; set point %.2f N", 1e3 * fr.cap_shift.x(), 1e3 * fr.cap_shift.y(), ui.model.sim.scene.control.force_setpoint);
  ImGui::SetNextItemWidth(160);
  if (ImGui::BeginCombo("curvature plot", r.fingers[std::min<std::size_t>(ui.finger, r.fingers.size() - 1)].name.c_str())) {
    for (std::size_t i = 0; i < r.fingers.size(); ++i)
      if (ImGui::Selectable(r.fingers[i].name.c_str(), static_cast<int>(i) == ui.finger)) ui.finger = static_cast<int>(i);
    ImGui::EndCombo();
  }
  ImGui::EndGroup();
  plots(ui, fr, w);
  ImGui::End();
}

}  // namespace ph::ui
