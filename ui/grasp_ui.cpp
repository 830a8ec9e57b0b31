// The Gripper window (thesis chapter 5): the three-finger gripper and the cap in 3D, drawn with ImGui's
// draw lists; the desired (dashed) and achieved (solid) fingers, the FSR pads coloured by their force;
// the curvature tracking (Fig. 5.14a, 5.15b) and force (Fig. 5.14b, 5.16b) plots; the push button;
// the envelope: a sweep of caps computed in the background, drawn as a map (holds / fails by cause).
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "ui/plot.hpp"
#include "ui/studio_ui.hpp"

namespace ph::ui {
namespace {

constexpr double kPi = 3.14159265358979323846;
const ImU32 kFingerColour[] = {IM_COL32(240, 150, 60, 255), IM_COL32(70, 200, 190, 255), IM_COL32(170, 120, 240, 255), IM_COL32(220, 220, 90, 255)};
ImU32 finger_colour(std::size_t i) { return kFingerColour[i % 4]; }

void tip(const char* text) { item_tip(text); }  // beside the item, wrapped (ui/plot.hpp)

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
  std::vector<std::vector<double>> fsr(nf), set(nf);
  std::vector<std::string> set_names(nf);
  for (std::size_t i = 0; i < nf; ++i) {
    for (std::size_t n = 0; n <= now; ++n) fsr[i].push_back(m.sim.result.samples[n].fingers[i].fsr), set[i].push_back(m.sim.result.samples[n].fingers[i].setpoint);
    set_names[i] = m.sim.result.fingers[i].name + " set point";
  }
  std::vector<Series> fs;
  for (std::size_t i = 0; i < nf; ++i) {
    fs.push_back({&fsr[i], finger_colour(i), m.sim.result.fingers[i].name.c_str()});
    fs.push_back({&set[i], (finger_colour(i) & 0x00FFFFFF) | 0x90000000, set_names[i].c_str()});
  }
  plot("force", t, fs, "t (s)", "FSR (N)", ImVec2(width * 0.5f - 6, 150), std::nullopt, 0.05);
  tip("Each finger's FSR during the regulation (Fig. 5.14b, 5.16b) and, fainter, its set point. In optimal mode the set points are chosen with the pressures (their mean the scene's force_setpoint) and move slowly with the flesh's give; a push on the cap moves it and the forces, and the regulation raises the proximal pressure while a force decays.");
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

void finger_table(const GraspModel& m, const GraspFrame& fr, PressureUnit u) {
  if (!ImGui::BeginTable("fingers", 6, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) return;
  const std::string pressures = std::string("pressures (") + pressure_unit_name(u) + ")";
  for (const char* h : {"finger", "L (mm)", pressures.c_str(), "FSR / set point (N)", "conformity (mm)", "reachable"}) ImGui::TableSetupColumn(h);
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
    const char* pf = u == PressureUnit::kPa ? "%.1f" : "%.3f";
    if (pr.empty())
      for (const SegmentInverse& s : f.goal.pressures.segments) p += (p.empty() ? "" : ", ") + fmt(pressure_in(s.pressures.empty() ? 0.0 : s.pressures[0], u), pf);
    else
      for (double x : pr) p += (p.empty() ? "" : ", ") + fmt(pressure_in(x, u), pf);
    ImGui::TextUnformatted(p.c_str());
    ImGui::TableNextColumn();
    ImGui::Text("%.3f / %.3f", i < fr.fsr.size() ? fr.fsr[i] : 0.0, i < fr.setpoint.size() ? fr.setpoint[i] : 0.0);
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
  double t = m.time;
  const double t0 = 0.0, t1 = m.end_time();
  if (ImGui::SliderScalar("##time", ImGuiDataType_Double, &t, &t0, &t1, "t = %.2f s")) {
    m.playing = false;
    grasp_seek(m, t);
  }
  tip("The clock (s): the approach, then the regulation.");
  ImGui::SameLine();
  std::string error;
  double f = ui.push_force, a = ui.push_azimuth;
  if (number_field("N##push", f, 0, 70, error)) {
    if (f >= 0.0 && f <= 100.0) ui.push_force = f;
    else error = "push: " + decimal_text(f) + " N is outside 0 to 100 N";
  }
  tip("The push's force (N)");
  ImGui::SameLine();
  if (number_field("deg##push", a, 0, 70, error)) {
    if (a >= -360.0 && a <= 360.0) ui.push_azimuth = a;
    else error = "push: " + decimal_text(a) + " deg is outside -360 to 360 deg";
  }
  tip("The push's direction (deg about z from the thumb; 180: away from it)");
  if (!error.empty()) notify(app, error, Severity::error);
  ImGui::SameLine();
  if (ImGui::Button("Push")) {
    const double a = ui.push_azimuth * kPi / 180;
    const std::string why = grasp_push(m, Vec3(ui.push_force * std::cos(a), ui.push_force * std::sin(a), 0));
    notify(app, why.empty() ? "pushed the cap" : why);
  }
  tip("Push the cap for 1 s with this force, in this direction (degrees about z from the thumb; 180: away from it), from the clock's time in the regulation.");
}

// ---- the envelope: the sweep, its progress, the map ------------------------------------------------

// A fixed colour per verdict: holds green, pending grey, each cause its own.
ImU32 verdict_colour(const std::string& v) {
  static const std::map<std::string, ImU32> colours = {
      {"holds", IM_COL32(70, 185, 95, 255)},          {"pending", IM_COL32(78, 80, 88, 255)},
      {"shape_bound", IM_COL32(230, 185, 60, 255)},   {"force_band", IM_COL32(240, 120, 45, 255)},
      {"pressure_limit", IM_COL32(215, 55, 55, 255)}, {"through_flesh", IM_COL32(205, 70, 175, 255)},
      {"left_grasp", IM_COL32(135, 95, 230, 255)},    {"finger_too_short", IM_COL32(55, 115, 225, 255)},
      {"slide_stop", IM_COL32(40, 175, 195, 255)},    {"cap_above_palm", IM_COL32(140, 190, 245, 255)},
      {"approach_cut", IM_COL32(150, 100, 60, 255)},  {"approach_stalled", IM_COL32(160, 160, 60, 255)},
      {"incomplete", IM_COL32(115, 115, 150, 255)},   {"refused", IM_COL32(135, 40, 45, 255)}};
  const auto it = colours.find(v);
  return it == colours.end() ? IM_COL32(200, 200, 200, 255) : it->second;
}

// from / to / count of one axis, shown in units 10^-k of the spec's (k = 3: metres in mm): typed digits
// stored exactly (number_field).
bool sweep_inputs(const char* label, gripper::Sweep& w, int k, std::string& error) {
  ImGui::PushID(label);
  bool changed = false;
  changed |= number_field("##from", w.from, k, 70, error);
  ImGui::SameLine();
  changed |= number_field("##to", w.to, k, 70, error);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(80);
  if (ImGui::InputInt("##count", &w.count)) w.count = std::clamp(w.count, 1, 50), changed = true;
  ImGui::SameLine();
  ImGui::TextUnformatted(label);
  ImGui::PopID();
  return changed;
}

std::string cap_words(const gripper::CapSpec& c) {
  std::string s = std::string(gripper::cap_shape_name(c.shape)) + ", diameter " + fmt(1e3 * c.diameter, "%.1f") + " mm";
  if (c.shape == gripper::CapShape::ellipsoid) s += " (height " + fmt(1e3 * c.height, "%.1f") + " mm)";
  return s + ", depth " + fmt(1e3 * c.depth, "%.1f") + " mm, rim " + fmt(c.rim_angle * 180 / kPi, "%.0f") + " deg";
}

std::string map_name(const gripper::EnvelopeSpec& spec, int map) {
  const std::vector<double> rims = spec.rims.values();
  return std::string(gripper::cap_shape_name(spec.shapes[static_cast<std::size_t>(map / spec.rims.count)])) + ", rim " +
         fmt(rims[static_cast<std::size_t>(map % spec.rims.count)], "%.0f") + " deg";
}

void cell_tooltip(const GraspModel& m, std::size_t k) {
  const GraspEnvelope& e = m.envelope;
  const std::string v = envelope_verdict(e, k);
  ImGui::BeginTooltip();
  ImGui::TextUnformatted(cap_words(e.caps[k].cap).c_str());
  ImGui::PushTextWrapPos(ImGui::GetFontSize() * 44);
  if (v == "pending") {
    ImGui::TextDisabled(e.cancelled ? "pending: cancelled before it ran" : "pending: not computed yet");
  } else {
    const gripper::EnvelopeRow& r = e.rows[k];
    const ImVec4 c = ImGui::ColorConvertU32ToFloat4(verdict_colour(v));
    if (r.holds) {
      ImGui::TextColored(c, "holds");
    } else {
      std::vector<std::pair<std::string, int>> seen;  // each cause once, in order, with how many fingers gave it
      for (const std::string& x : r.causes) {
        const auto it = std::find_if(seen.begin(), seen.end(), [&](const auto& p) { return p.first == x; });
        if (it == seen.end()) seen.push_back({x, 1});
        else ++it->second;
      }
      std::string causes;
      for (const auto& [x, n] : seen) causes += (causes.empty() ? "" : ", ") + std::string(envelope_cause_words(x)) + (n > 1 ? " (x" + std::to_string(n) + ")" : "");
      ImGui::TextColored(c, "%s: %s", r.refused ? "refused" : "fails", causes.empty() ? "no cause given" : causes.c_str());
    }
    for (const std::string& msg : r.messages) {
      ImGui::Bullet();
      ImGui::TextWrapped("%s", msg.c_str());
    }
    if (!r.refused) {
      ImGui::Text("worst shape error %.1f %% of L (bound %.0f %%)", 100 * r.worst_shape, 100 * m.opened.control.shape_bound);
      ImGui::Text("worst force deviation %.1f %% (band %.0f %%)", 100 * r.worst_force, 100 * m.opened.control.force_band);
      const auto least = std::min_element(r.rated_load.begin(), r.rated_load.end(), [](const gripper::RatedLoad& a, const gripper::RatedLoad& b) { return a.load < b.load; });
      if (least != r.rated_load.end())
        ImGui::Text("least rated load %.2f N at %.0f deg (%s)", least->load, least->angle * 180 / kPi, least->limit.c_str());
    }
  }
  ImGui::PopTextWrapPos();
  ImGui::TextDisabled("click: open this cap in the window");
  ImGui::EndTooltip();
}

// The map of e.map: x the diameter, y the depth (deeper lower), each cell its verdict's colour; the
// current cap outlined; hover for the cell's numbers, click to open it.
void envelope_map(StudioApp& app) {
  GraspModel& m = app.grasp.model;
  GraspEnvelope& e = m.envelope;
  const gripper::EnvelopeSpec& c = e.computed;
  const int nd = c.diameters.count, nz = c.depths.count;
  const std::vector<double> d = c.diameters.values(), z = c.depths.values();
  const float line = ImGui::GetTextLineHeight(), left = ImGui::CalcTextSize("000.0").x + 12;
  const float cw = std::clamp((ImGui::GetContentRegionAvail().x - left - 8) / nd, 16.0f, 90.0f), ch = std::clamp(cw * 0.55f, 16.0f, 34.0f);
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const ImVec2 g0(p0.x + left, p0.y + 1.3f * line);  // the grid's top-left, below the depth axis's title
  const ImVec2 size(left + nd * cw, 1.3f * line + nz * ch + 2.4f * line);
  ImGui::InvisibleButton("envelope_map", size);
  const bool hovered = ImGui::IsItemHovered(), clicked = ImGui::IsItemClicked(ImGuiMouseButton_Left);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const std::optional<std::size_t> here = envelope_marker(c, m.sim.scene.cap);
  std::optional<std::size_t> under;
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  for (int i = 0; i < nd; ++i)
    for (int j = 0; j < nz; ++j) {
      const std::size_t k = envelope_cell(c, e.map, i, j);
      const ImVec2 a(g0.x + i * cw, g0.y + j * ch), b(a.x + cw, a.y + ch);
      dl->AddRectFilled(ImVec2(a.x + 1, a.y + 1), ImVec2(b.x - 1, b.y - 1), verdict_colour(envelope_verdict(e, k)), 2.0f);
      if (hovered && mouse.x >= a.x && mouse.x < b.x && mouse.y >= a.y && mouse.y < b.y) {
        under = k;
        dl->AddRect(a, b, IM_COL32(230, 230, 235, 200), 2.0f, 0, 1.5f);
      }
    }
  if (here && envelope_map_of(c, *here) == e.map) {  // the current cap: its nearest cell, outlined
    const std::size_t per_d = static_cast<std::size_t>(nz) * c.rims.count, per_s = per_d * nd;
    const int i = static_cast<int>((*here % per_s) / per_d), j = static_cast<int>((*here % per_d) / c.rims.count);
    const ImVec2 a(g0.x + i * cw, g0.y + j * ch);
    dl->AddRect(ImVec2(a.x - 1, a.y - 1), ImVec2(a.x + cw + 1, a.y + ch + 1), IM_COL32(0, 0, 0, 255), 3.0f, 0, 5.0f);
    dl->AddRect(ImVec2(a.x - 1, a.y - 1), ImVec2(a.x + cw + 1, a.y + ch + 1), IM_COL32(255, 255, 255, 255), 3.0f, 0, 2.5f);
  }
  const ImU32 text = IM_COL32(200, 202, 210, 255);
  for (int j = 0; j < nz; ++j) {  // the depths, right-aligned left of their rows
    const std::string s = fmt(1e3 * z[j], "%.1f");
    dl->AddText(ImVec2(g0.x - 6 - ImGui::CalcTextSize(s.c_str()).x, g0.y + j * ch + 0.5f * (ch - line)), text, s.c_str());
  }
  const int every = std::max(1, static_cast<int>(std::ceil((ImGui::CalcTextSize("000.0").x + 6) / cw)));
  for (int i = 0; i < nd; i += every) {  // the diameters, under their columns
    const std::string s = fmt(1e3 * d[i], "%.1f");
    dl->AddText(ImVec2(g0.x + (i + 0.5f) * cw - 0.5f * ImGui::CalcTextSize(s.c_str()).x, g0.y + nz * ch + 3), text, s.c_str());
  }
  dl->AddText(ImVec2(g0.x + 0.5f * nd * cw - 0.5f * ImGui::CalcTextSize("diameter (mm)").x, g0.y + nz * ch + 3 + 1.2f * line), text, "diameter (mm)");
  dl->AddText(p0, text, "depth below the palm (mm)");
  if (under) {
    cell_tooltip(m, *under);
    if (clicked) app.grasp.open_cell = static_cast<int>(*under);  // opened at the next frame's start, not under this frame's drawing
  }
  if (here && envelope_map_of(c, *here) != e.map) ImGui::TextDisabled("the current cap is on the map %s", map_name(c, envelope_map_of(c, *here)).c_str());
  else if (!here) ImGui::TextDisabled("the current cap (%s) is off this grid", cap_words(m.sim.scene.cap).c_str());
}

// Each verdict on the grid, its colour and its count (over every map).
void envelope_legend(const GraspEnvelope& e) {
  std::map<std::string, int> count;
  for (std::size_t k = 0; k < e.caps.size(); ++k) ++count[envelope_verdict(e, k)];
  std::vector<std::string> order = {"holds"};
  for (const std::string& c : envelope_causes()) order.push_back(c);
  for (const auto& [v, n] : count)
    if (std::find(order.begin(), order.end(), v) == order.end()) order.push_back(v);
  order.push_back("pending");
  const float box = ImGui::GetTextLineHeight() * 0.8f, right = ImGui::GetCursorScreenPos().x + ImGui::GetContentRegionAvail().x;
  bool first = true;
  for (const std::string& v : order) {
    if (!count.count(v) && v != "holds") continue;
    const std::string label = std::string(envelope_cause_words(v)) + " (" + std::to_string(count[v]) + ")";
    const float w = box + 6 + ImGui::CalcTextSize(label.c_str()).x;
    if (!first) {
      ImGui::SameLine(0, 14);
      if (ImGui::GetCursorScreenPos().x + w > right) ImGui::NewLine();
    }
    first = false;
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const float y = p.y + 0.5f * (ImGui::GetTextLineHeight() - box);
    ImGui::GetWindowDrawList()->AddRectFilled(ImVec2(p.x, y), ImVec2(p.x + box, y + box), verdict_colour(v), 2.0f);
    ImGui::Dummy(ImVec2(box + 2, ImGui::GetTextLineHeight()));
    ImGui::SameLine(0, 4);
    ImGui::TextUnformatted(label.c_str());
  }
}

void envelope_panel(StudioApp& app) {
  GraspModel& m = app.grasp.model;
  GraspEnvelope& e = m.envelope;
  ImGui::TextDisabled("from, to, count");
  std::string sweep_error;
  sweep_inputs("diameter (mm)", e.spec.diameters, 3, sweep_error);
  tip("The caps' diameters at their widest point (mm): from, to, and how many (1 to 50).");
  sweep_inputs("depth (mm)", e.spec.depths, 3, sweep_error);
  tip("The widest point's depth below the palm (mm): where the arm holds the gripper over the cap.");
  sweep_inputs("rim (deg)", e.spec.rims, 0, sweep_error);
  if (!sweep_error.empty()) notify(app, sweep_error, Severity::error);
  tip("The rim angle from the top (deg): past 90 the rim curls under the widest point. Each rim angle gets its own map.");
  bool sphere = std::count(e.spec.shapes.begin(), e.spec.shapes.end(), gripper::CapShape::sphere) > 0;
  bool ellipsoid = std::count(e.spec.shapes.begin(), e.spec.shapes.end(), gripper::CapShape::ellipsoid) > 0;
  const bool a = ImGui::Checkbox("sphere", &sphere);
  ImGui::SameLine();
  const bool b = ImGui::Checkbox("ellipsoid", &ellipsoid);
  tip("An ellipsoid's height is the ratio below times its radius (the flat preset's 0.6 by default). Each shape gets its own map.");
  if (a || b) {
    e.spec.shapes.clear();
    if (sphere) e.spec.shapes.push_back(gripper::CapShape::sphere);
    if (ellipsoid) e.spec.shapes.push_back(gripper::CapShape::ellipsoid);
  }
  if (ellipsoid) {
    ImGui::SameLine();
    std::string error;
    number_field("height ratio (1)", e.spec.ellipsoid_ratio, 0, 70, error);
    if (!error.empty()) notify(app, error, Severity::error);
  }
  ImGui::SetNextItemWidth(70);
  std::string error;
  number_field("push (N)", e.spec.push, 0, 70, error);
  ImGui::SameLine();
  number_field("from (deg)", e.spec.push_direction, 0, 70, error);
  if (!error.empty()) notify(app, error, Severity::error);
  tip("Each cap's push: this force for 1 s from t = 3 s of the regulation, from this direction (deg about z from +x; 180: away from the thumb); 0: none. The rated load is measured in 8 directions either way.");
  const std::string why = envelope_check(e.spec);
  const std::size_t n = e.spec.shapes.size() * static_cast<std::size_t>(std::max(0, e.spec.diameters.count) * std::max(0, e.spec.depths.count) * std::max(0, e.spec.rims.count));
  ImGui::BeginDisabled(!why.empty() || e.running());
  const std::string compute = "Compute " + std::to_string(n) + " caps";
  if (ImGui::Button(compute.c_str())) {
    const std::string w = envelope_start(m);
    notify(app, w.empty() ? "computing the envelope: " + std::to_string(n) + " caps" : "envelope: " + w);
  }
  ImGui::EndDisabled();
#ifdef __EMSCRIPTEN__
  tip("Runs the grasp on every cap of the grid, a copy of this scene's gripper, control and flesh. In the page there are no threads: it computes a cap a frame, which pauses the page a second or so each.");
#else
  tip("Runs the grasp on every cap of the grid, on a copy of this scene's gripper, control and flesh, in background threads (one a core): the window stays live; the map fills in as caps finish.");
#endif
  ImGui::SameLine();
  if (ImGui::Button("Around this cap")) e.spec = envelope_default(m.sim.scene);
  tip("The sweep back to 5 diameters (+-10 mm) by 3 depths (+-2 mm) at the current cap's rim angle and shape.");
  if (e.job) {
    ImGui::SameLine();
    ImGui::BeginDisabled(e.job && !e.running());
    if (ImGui::Button("Cancel")) envelope_cancel(m), notify(app, "envelope: cancelled (the caps in flight finish)");
    ImGui::EndDisabled();
  }
  if (!why.empty()) ImGui::TextColored(ImVec4(1, 0.6f, 0.4f, 1), "%s", why.c_str());
  if (e.caps.empty()) {
    ImGui::TextWrapped("Compute maps which caps of the grid the gripper holds, and why the others fail (phstudio grasp-envelope is the same from the command line).");
    return;
  }
  const std::size_t done = e.done_count();
  const std::string progress = std::to_string(done) + " / " + std::to_string(e.caps.size()) + " caps" +
                               (e.running() ? "" : e.job ? ", cancelling" : e.cancelled ? ", cancelled" : "");
  ImGui::ProgressBar(e.caps.empty() ? 0.0f : static_cast<float>(done) / static_cast<float>(e.caps.size()), ImVec2(-1, 0), progress.c_str());
  const int maps = envelope_map_count(e.computed);
  if (maps > 1) {
    ImGui::SetNextItemWidth(200);
    if (ImGui::BeginCombo("map", map_name(e.computed, e.map).c_str())) {
      for (int k = 0; k < maps; ++k)
        if (ImGui::Selectable(map_name(e.computed, k).c_str(), k == e.map)) e.map = k;
      ImGui::EndCombo();
    }
  } else {
    ImGui::TextDisabled("%s", map_name(e.computed, 0).c_str());
  }
  envelope_map(app);
  envelope_legend(e);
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
  envelope_poll(ui.model);  // the envelope's rows that have landed, whether or not the window is open
  if (ui.open_cell >= 0) {     // a cell of the map clicked in the last frame
    const std::size_t k = static_cast<std::size_t>(ui.open_cell);
    ui.open_cell = -1;
    const std::string why = envelope_open_cell(ui.model, k);
    notify(app, why.empty() ? "opened the envelope's cap: " + cap_words(ui.model.sim.scene.cap) : "that cap: " + why);
  }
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
      if (ImGui::Selectable(p.substr(p.find_last_of('/') + 1).c_str())) notify(app, open_grasp(app, p));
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
  else if (r.holds)
    ImGui::TextColored(ImVec4(0.4f, 0.9f, 0.5f, 1), "holds: every FSR within %g %% of its set point after the push, every shape within %g %% of its length",
                       100 * ui.model.sim.scene.control.force_band, 100 * ui.model.sim.scene.control.shape_bound);
  else
    ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "does not hold");
  ImGui::SameLine();
  ImGui::TextDisabled("| %s, t = %.2f s%s", fr.approaching ? "approach (APF [5.18])" : "regulation (5.5.2)", fr.approaching ? ui.model.time : fr.t_regulation,
                      ui.model.pushed ? ", pushed" : "");
  ImGui::SameLine();
  ImGui::TextDisabled("| %s", cap_words(ui.model.sim.scene.cap).c_str());
  tip("The cap: a preset's, or the envelope's cell last opened.");
  for (const std::string& msg : r.messages) ImGui::TextColored(ImVec4(1, 0.7f, 0.4f, 1), "%s", msg.c_str());
  const float w = ImGui::GetContentRegionAvail().x, h = ImGui::GetContentRegionAvail().y;
  const float side = std::max(200.0f, std::min(w * 0.55f, h - 180.0f));
  gripper_view(ui, fr, ImVec2(side, side));
  ImGui::SameLine();
  ImGui::BeginChild("side", ImVec2(0, side));
  if (ImGui::BeginTabBar("gripper_tabs")) {
    if (ImGui::BeginTabItem("Fingers")) {
      finger_table(ui.model, fr, app.pressure_unit);
      const gripper::ControlSpec& ctl = ui.model.sim.scene.control;
      const bool chosen = ctl.mode == gripper::ControlMode::optimal && !ctl.equal_setpoints;
      ImGui::Text("cap shift %.2f, %.2f mm; set points %s %.2f N", 1e3 * fr.cap_shift.x(), 1e3 * fr.cap_shift.y(), chosen ? "chosen with the pressures, their mean" : "equal,", ctl.force_setpoint);
      ImGui::SetNextItemWidth(160);
      if (ImGui::BeginCombo("curvature plot", r.fingers[std::min<std::size_t>(ui.finger, r.fingers.size() - 1)].name.c_str())) {
        for (std::size_t i = 0; i < r.fingers.size(); ++i)
          if (ImGui::Selectable(r.fingers[i].name.c_str(), static_cast<int>(i) == ui.finger)) ui.finger = static_cast<int>(i);
        ImGui::EndCombo();
      }
      ImGui::EndTabItem();
    }
    const bool envelope = ImGui::BeginTabItem("Envelope", nullptr, ui.show_envelope ? ImGuiTabItemFlags_SetSelected : 0);
    tip("The grasp over a grid of caps: which the gripper holds, and why the others fail.");
    if (envelope) {
      envelope_panel(app);
      ImGui::EndTabItem();
    }
    ui.show_envelope = false;
    ImGui::EndTabBar();
  }
  ImGui::EndChild();
  plots(ui, fr, w);
  ImGui::End();
}

}  // namespace ph::ui
