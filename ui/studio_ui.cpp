#include "ui/studio_ui.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>

#include "core/json_io.hpp"
#include "core/scene_json.hpp"
#include "core/validation.hpp"
#include "ui/camera_json.hpp"
#include "ui/gl.hpp"
#include "ui/plot.hpp"

#include <backends/imgui_impl_opengl3.h>

namespace ph::ui {

const char* const kPlotNames[] = {"arc", "energy", "tip_error", "clearance", "control_points", "pressures"};

namespace {


void tip(const char* text) { item_tip(text); }  // beside the item, wrapped (ui/plot.hpp)

std::string read_file(const std::string& path, bool& ok) {
  std::ifstream f(path, std::ios::binary);
  ok = static_cast<bool>(f);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void remember(Host& h, const std::string& path) {
  h.recent.erase(std::remove(h.recent.begin(), h.recent.end(), path), h.recent.end());
  h.recent.insert(h.recent.begin(), path);
  if (h.recent.size() > 8) h.recent.resize(8);
}

// ------------------------------------------------------------------ viewport input --------------------

}  // namespace

namespace {
bool laid_out(const ViewState& v) { return v.vw > 1 && v.vh > 1; }
double view_aspect(const ViewState& v) { return laid_out(v) ? double(v.vw) / v.vh : 0.8; }
double shown_time(const Studio& s) { return s.run.last ? s.run.last->t : s.run.planner.step * s.doc.scene.planner.dt; }
// 14 points of a sphere's surface: the 6 axis points and the 8 diagonals.
void add_sphere(std::vector<Vec3>& pts, const Vec3& c, double r) {
  for (int k = 0; k < 3; ++k) pts.push_back(c + r * Vec3::Unit(k)), pts.push_back(c - r * Vec3::Unit(k));
  for (int k = 0; k < 8; ++k) pts.push_back(c + r / std::sqrt(3.0) * Vec3(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1));
}
double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}
}  // namespace

std::vector<Vec3> framing_points(const StudioApp& app, Framing what) {
  const Studio& s = app.studio;
  const Scene& sc = s.doc.scene;
  const ViewState& v = app.view;
  const double L = sc.robot.length;
  std::vector<Vec3> pts = s.derived.points;  // the arm's curve, from its base
  if (pts.empty()) pts = s.doc.shape.polygon;
  if (what != Framing::arm && !pts.empty()) {  // its tube and handles (0.04 L and a little more)
    const std::size_t n = pts.size();
    for (std::size_t i = 0; i < n; i += std::max<std::size_t>(1, n / 8)) add_sphere(pts, pts[i], 0.06 * L);
    add_sphere(pts, pts[n - 1], 0.06 * L);
  }
  const PotentialField field = field_at(sc, shown_time(s));
  if (what == Framing::selection) {
    std::vector<Vec3> sel;
    if (v.selected_obstacle && *v.selected_obstacle < static_cast<int>(field.obstacles.size())) {
      const Obstacle& o = field.obstacles[*v.selected_obstacle];
      add_sphere(sel, o.center, o.radius + o.influence);
    } else if (v.selected_point && *v.selected_point < static_cast<int>(s.doc.shape.polygon.size())) {
      add_sphere(sel, s.doc.shape.polygon[*v.selected_point], 0.25 * L);
    } else if (v.target_selected) {
      add_sphere(sel, field.target, 0.25 * L);
    }
    return sel.empty() ? pts : sel;
  }
  if (what == Framing::arm) return pts;
  const Vec3 base = s.run.last ? s.run.last->base : s.run.planner.base;
  if (sc.robot.kind == RobotKind::mobile) {  // the base's box (ui/renderer.cpp): its 8 corners
    const double h = std::max(base.z() - 0.02, 0.02), heading = s.run.last ? s.run.last->heading : s.run.planner.heading;
    const double c = std::cos(heading), sn = std::sin(heading);
    for (int k = 0; k < 8; ++k) {
      const double x = k & 1 ? 0.18 : -0.18, y = k & 2 ? 0.15 : -0.15;
      pts.push_back(Vec3(base.x() + c * x - sn * y, base.y() + sn * x + c * y, k & 4 ? h : 0.0));
    }
  } else {  // the fixed base's plate
    add_sphere(pts, base, 0.18 * L);  // its corners: 0.12 L square, 0.04 L thick
  }
  pts.push_back(field.target);
  for (const Obstacle& o : field.obstacles)
    if (what == Framing::scene || segment_distance(o.center, base, field.target) <= L + o.radius) add_sphere(pts, o.center, o.radius + o.influence);
  return pts;
}

ZoomLimits zoom_limits(const StudioApp& app) {
  const Studio& s = app.studio;
  ZoomLimits lim;
  const double L = s.doc.scene.robot.length;
  Eigen::AlignedBox3d box;
  for (const Vec3& p : framing_points(app, Framing::scene)) box.extend(p);
  lim.min_distance = 0.1 * L;
  lim.max_distance = 50.0 * std::max(box.isEmpty() ? L : box.diagonal().norm(), L);
  for (const Obstacle& o : field_at(s.doc.scene, shown_time(s)).obstacles) lim.solids.push_back({o.center, o.radius});
  return lim;
}

void frame_view(StudioApp& app, Framing what) {
  const double L = app.studio.doc.scene.robot.length;
  app.view.camera = fit_points(framing_points(app, what), app.view.camera, view_aspect(app.view), 0.08, 0.1 * L);
}

void set_view(StudioApp& app, PresetView v) {
  if (!laid_out(app.view)) app.pending_view = v;  // framed again once the viewport has its size
  const double aspect = view_aspect(app.view), L = app.studio.doc.scene.robot.length;
  const std::vector<Vec3> pts = framing_points(app, Framing::opening);
  if (v == PresetView::iso) {  // preferred: three-quarter from behind the base, 55 deg to the -y side
    const Studio& s = app.studio;
    const Vec3 base = s.derived.points.empty() ? Vec3::Zero() : s.derived.points.front(), tip = s.derived.points.empty() ? base : s.derived.points.back();
    Vec3 ahead = field_at(s.doc.scene, shown_time(s)).target - base;
    if (std::hypot(ahead.x(), ahead.y()) < 0.05 * L) ahead = tip - base;
    const double yaw = std::hypot(ahead.x(), ahead.y()) < 0.05 * L ? -0.6 : std::atan2(-ahead.y(), -ahead.x()) + 0.96;
    app.view.camera = opening_camera(pts, framing_points(app, Framing::arm), aspect, 0.08, 0.1 * L, yaw, 0.45);
  } else {
    Eigen::AlignedBox3d box;
    for (const Vec3& p : pts) box.extend(p);
    app.view.camera = fit_points(pts, preset_camera(v, box.center(), 0.5 * box.diagonal().norm()), aspect, 0.08, 0.1 * L);
  }
  app.followed_base.reset();
}

void follow_arm(StudioApp& app) {
  const Studio& s = app.studio;
  if (!app.follow_arm) {
    app.followed_base.reset();
    return;
  }
  const Vec3 base = s.run.last ? s.run.last->base : s.run.planner.base;  // the base shown
  if (app.followed_base) app.view.camera.target += base - *app.followed_base;
  app.followed_base = base;
}

OrderedJson camera_json(const Camera& c) { return camera_to_json(c); }

std::string copy_camera(StudioApp& app) {
  const std::string text = camera_to_text(app.view.camera);
  ImGui::SetClipboardText(text.c_str());  // GLFW's clipboard on the desktop, the page's in a browser, ImGui's own headless
  notify(app, "copied the camera: " + text, Severity::info);
  return text;
}

std::string paste_camera(StudioApp& app, const std::string& text) {
  Result<Camera> c = camera_from_text(text, "the pasted camera");
  if (!c) {
    const std::string why = "Paste camera: " + c.error().message() + " (the camera is unchanged)";
    notify(app, why, Severity::error);
    return why;
  }
  app.view.camera = *c;
  app.pending_view.reset();  // not framed again by the first frame
  app.followed_base.reset();
  notify(app, "pasted the camera", Severity::info);
  return "";
}

namespace {

Vec2 viewport_size(int w, int h) { return Vec2(std::max(w, 1), std::max(h, 1)); }

int axis_lock_from_keys() {
  if (ImGui::IsKeyDown('X')) return 0;
  if (ImGui::IsKeyDown('Y')) return 1;
  if (ImGui::IsKeyDown('Z')) return 2;
  return -1;
}

// The obstacle under the cursor: its centre within 18 px, or the cursor inside its projected disc.
std::optional<int> pick_obstacle(const Camera& c, const std::vector<Obstacle>& obstacles, const Vec2& mouse, const Vec2& vp) {
  std::optional<int> best;
  double best_d = 1e300;
  const Ray r = pixel_ray(c, mouse, vp);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Vec3 w = obstacles[i].center - r.origin;
    const double along = w.dot(r.direction), miss = (w - along * r.direction).norm();  // ray-sphere
    if (along > 0 && miss <= obstacles[i].radius && along < best_d) best_d = along, best = static_cast<int>(i);
  }
  if (best) return best;
  std::vector<Vec3> centers;
  for (const Obstacle& o : obstacles) centers.push_back(o.center);
  return pick_point(c, centers, mouse, vp, 18.0 * ImGui::GetIO().DisplayFramebufferScale.x);
}

// The ghost branch whose curve passes within 8 px of the cursor (the Other branches overlay).
std::optional<int> pick_ghost(const Studio& s, const ViewState& v, const Vec2& mouse, const Vec2& vp) {
  if (!v.overlays.ghosts) return std::nullopt;
  for (std::size_t b = 0; b < s.derived.branches.size(); ++b) {
    if (static_cast<int>(b) == s.derived.branch) continue;
    std::vector<Vec3> pts;
    for (int i = 0; i <= 64; ++i) pts.push_back(point(s.derived.branches[b].curve, i / 64.0));
    if (pick_point(v.camera, pts, mouse, vp, 8.0 * ImGui::GetIO().DisplayFramebufferScale.x)) return static_cast<int>(b);
  }
  return std::nullopt;
}

}  // namespace

std::vector<int> handles_under(const Camera& c, const std::vector<Vec3>& polygon, const Vec2& pixel, const Vec2& vp, double radius_px) {
  struct Hit {
    int k;
    double px, depth;
  };
  std::vector<Hit> hits;
  for (int k = 1; k < static_cast<int>(polygon.size()); ++k)
    if (std::optional<Vec2> q = project(c, polygon[k], vp); q && (*q - pixel).norm() <= radius_px)
      hits.push_back({k, (*q - pixel).norm(), (polygon[k] - eye(c)).norm()});
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.px < b.px; });
  // within 2 px of the nearest on screen: overlapping, ordered by depth (nearest the camera first)
  std::size_t close = 0;
  while (close < hits.size() && hits[close].px <= (hits.empty() ? 0.0 : hits[0].px) + 2.0) ++close;
  std::sort(hits.begin(), hits.begin() + close, [](const Hit& a, const Hit& b) { return a.depth < b.depth; });
  std::vector<int> out;
  for (const Hit& h : hits) out.push_back(h.k);
  return out;
}

std::optional<int> pick_handle(PickCycle& cycle, const std::vector<int>& candidates, const Vec2& pixel) {
  if (candidates.empty()) {
    cycle = PickCycle{};
    return std::nullopt;
  }
  std::vector<int> a = candidates, b = cycle.candidates;
  std::sort(a.begin(), a.end()), std::sort(b.begin(), b.end());
  const bool again = (pixel - cycle.last).norm() <= 3.0 && a == b;
  cycle.index = again ? (cycle.index + 1) % static_cast<int>(candidates.size()) : 0;
  if (!again) cycle.candidates = candidates;
  cycle.last = pixel;
  return cycle.candidates[cycle.index];
}

namespace {

// The handles' 2D overlay (issue 20): the tip direction handle (a line from the tip and a ring), the index
// of every GL point that lies within 8 px of another on screen (coincident handles told apart; a repeated
// click cycles through them), the reason a dragged handle is not under the cursor, written next to it,
// and a planar actuator's label.
void handle_overlays(const StudioApp& app) {
  const Studio& s = app.studio;
  const ViewState& v = app.view;
  if (!v.overlays.gl_polygon || s.doc.shape.polygon.size() < 6) return;
  const ImGuiIO& io = ImGui::GetIO();
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const Vec2 vp = viewport_size(v.vw, v.vh);
  const auto screen = [&](const Vec2& q) {
    return ImVec2(float((q.x() + v.vx) / io.DisplayFramebufferScale.x), float((q.y() + v.vy) / io.DisplayFramebufferScale.y));
  };
  const std::optional<Vec2> tip = project(v.camera, s.derived.tip, vp), dir = project(v.camera, tip_direction_handle(s), vp);
  if (tip && dir) {
    const bool hot = v.hovered_point == 6 || app.dragging == StudioApp::Dragging::tip_direction;
    const ImU32 c = hot ? IM_COL32(255, 200, 80, 255) : IM_COL32(255, 150, 40, 220);
    dl->AddLine(screen(*tip), screen(*dir), c, 2.0f);
    dl->AddCircle(screen(*dir), 7.0f, c, 16, 2.5f);
    if (hot) dl->AddText(ImVec2(screen(*dir).x + 10, screen(*dir).y - 7), c, "tip direction: drag to turn");
  }
  std::vector<std::optional<Vec2>> q;
  for (const Vec3& p : s.doc.shape.polygon) q.push_back(project(v.camera, p, vp));
  for (int k = 0; k < static_cast<int>(q.size()); ++k) {
    if (!q[k]) continue;
    int rank = 0;  // the k-th of a cluster: labels stacked so each index is readable
    bool close = false;
    for (int j = 0; j < static_cast<int>(q.size()); ++j)
      if (j != k && q[j] && (*q[j] - *q[k]).norm() < 8.0 * io.DisplayFramebufferScale.x) close = true, rank += j < k;
    if (close) dl->AddText(ImVec2(screen(*q[k]).x + 9, screen(*q[k]).y - 18 + 13.0f * rank), IM_COL32(255, 235, 120, 255), ("r" + std::to_string(k)).c_str());
  }
  if (!s.drag_reason.empty() && s.drag_handle >= 1) {
    const Vec3 at = s.drag_handle == 6 ? tip_direction_handle(s) : s.doc.shape.polygon[std::min(s.drag_handle, 5)];
    if (std::optional<Vec2> h = project(v.camera, at, vp)) {
      const ImVec2 p(screen(*h).x + 14, screen(*h).y + 6);
      const ImVec2 size = ImGui::CalcTextSize(s.drag_reason.c_str(), nullptr, false, 360.0f);
      dl->AddRectFilled(ImVec2(p.x - 4, p.y - 2), ImVec2(p.x + size.x + 4, p.y + size.y + 2), IM_COL32(40, 20, 20, 210), 3.0f);
      dl->AddText(ImGui::GetFont(), ImGui::GetFontSize(), p, s.at_boundary ? IM_COL32(255, 120, 100, 255) : IM_COL32(255, 220, 150, 255), s.drag_reason.c_str(), nullptr, 360.0f);
    }
  }
  if (s.derived.bending_plane) {
    const char* label = s.derived.planar_curve ? "planar actuator: planar curve" : "planar actuator: the curve leaves the bending plane";
    dl->AddText(ImVec2(float(v.vx / io.DisplayFramebufferScale.x + 10), float(v.vy / io.DisplayFramebufferScale.y + 8)),
                s.derived.planar_curve ? IM_COL32(140, 230, 140, 255) : IM_COL32(255, 120, 100, 255), label);
  }
}

void viewport_input(StudioApp& app, int w, int h) {
  ImGuiIO& io = ImGui::GetIO();
  Studio& s = app.studio;
  ViewState& v = app.view;
  // mouse position in viewport pixels (framebuffer pixels, the platform sets the scale)
  (void)w, (void)h;
  const Vec2 vp = viewport_size(v.vw, v.vh);
  const Vec2 mouse(io.MousePos.x * io.DisplayFramebufferScale.x - v.vx, io.MousePos.y * io.DisplayFramebufferScale.y - v.vy);
  const bool over_ui = io.WantCaptureMouse;
  const double px = io.DisplayFramebufferScale.x * app.host.ui_scale;  // pick radii: 14 (24) display pixels at any pixel ratio
  v.hovered_point.reset();
  v.osculating_sample.reset();
  if (!over_ui && app.dragging == StudioApp::Dragging::none && std::isfinite(mouse.x())) {
    if (v.overlays.gl_polygon) {  // the nearest GL point (a repeated click cycles), or the tip direction handle (6) if nearer
      const std::vector<int> under = handles_under(v.camera, s.doc.shape.polygon, mouse, vp, 14.0 * px);
      if (!under.empty()) v.hovered_point = under.front();
      const std::optional<Vec2> ring = project(v.camera, tip_direction_handle(s), vp);
      const std::optional<Vec2> nearest = under.empty() ? std::nullopt : project(v.camera, s.doc.shape.polygon[under.front()], vp);
      if (ring && (*ring - mouse).norm() <= 14.0 * px && (!nearest || (*ring - mouse).norm() < (*nearest - mouse).norm())) v.hovered_point = 6;
    }
    if (std::optional<int> i = pick_point(v.camera, s.derived.points, mouse, vp, 24.0 * px)) v.osculating_sample = i;
  }
  if (!over_ui && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    v.selected_point.reset(), v.target_selected = false;
    if (v.hovered_point == 6) {
      app.dragging = StudioApp::Dragging::tip_direction;
      app.pick_cycle = PickCycle{};
      begin_edit(s);
    } else if (v.hovered_point) {
      v.selected_point = pick_handle(app.pick_cycle, handles_under(v.camera, s.doc.shape.polygon, mouse, vp, 14.0 * px), mouse);
      if (!v.selected_point) v.selected_point = v.hovered_point;
      app.dragging = StudioApp::Dragging::point;
      begin_edit(s);
    } else if (pick_point(v.camera, {field_at(s.doc.scene, s.run.planner.step * s.doc.scene.planner.dt).target}, mouse, vp, 14.0 * px)) {
      v.target_selected = true, v.selected_obstacle.reset();
      app.dragging = StudioApp::Dragging::target;
      begin_edit(s);
    } else if (std::optional<int> o = pick_obstacle(v.camera, field_at(s.doc.scene, s.run.planner.step * s.doc.scene.planner.dt).obstacles, mouse, vp)) {
      v.selected_obstacle = o;
      app.dragging = StudioApp::Dragging::obstacle;
      begin_edit(s);
    } else if (std::optional<int> b = pick_ghost(s, v, mouse, vp)) {
      notify(app, select_branch(s, *b), Severity::info);  // a click on a ghost curve switches the arm to it, said in the log
    } else {
      v.selected_obstacle.reset();
      app.dragging = StudioApp::Dragging::orbit;
      app.press_px = app.last_px = mouse, app.press_moved = false;  // the orbit starts at the press
    }
  }
  if (!over_ui && (ImGui::IsMouseClicked(ImGuiMouseButton_Right) || ImGui::IsMouseClicked(ImGuiMouseButton_Middle))) {
    app.dragging = StudioApp::Dragging::pan;
    app.press_px = app.last_px = mouse, app.press_moved = false;
  }
  const bool down = ImGui::IsMouseDown(ImGuiMouseButton_Left) || ImGui::IsMouseDown(ImGuiMouseButton_Right) || ImGui::IsMouseDown(ImGuiMouseButton_Middle);
  if (!down) {
    app.dragging = StudioApp::Dragging::none;
    v.boundary_flash = false;
  }
  const Vec2 delta(io.MouseDelta.x * io.DisplayFramebufferScale.x, io.MouseDelta.y * io.DisplayFramebufferScale.y);
  const int lock = axis_lock_from_keys();
  if ((app.dragging == StudioApp::Dragging::orbit || app.dragging == StudioApp::Dragging::pan) && ImGui::IsMousePosValid()) {
    // from the press point, once the pointer has left the dead zone: a click or a tap never moves the
    // camera, and the pointer's jump to where it was pressed is not a motion
    if (!app.press_moved && (mouse - app.press_px).norm() > kDragDeadZonePx * px) app.press_moved = true;
    if (app.press_moved) {
      const Vec2 d = mouse - app.last_px;
      if (app.dragging == StudioApp::Dragging::orbit) orbit(v.camera, d.x(), d.y());
      else pan(v.camera, d.x(), d.y(), vp.y());
      app.last_px = mouse;
    }
  }
  switch (app.dragging) {
    case StudioApp::Dragging::orbit:
    case StudioApp::Dragging::pan: break;
    case StudioApp::Dragging::tip_direction:  // the handle 0.25 L ahead of the tip turns the tip tangent
      if (delta.norm() > 0) {
        if (std::optional<Vec3> to = drag_target(v.camera, tip_direction_handle(s), mouse, vp, lock)) {
          const std::string msg = turn_tip_toward(s, *to);  // ignored within 0.05 L of the tip (the direction would flip)
          if (!msg.empty()) app.host.message = msg;
        }
      }
      break;
    case StudioApp::Dragging::point:
      if (delta.norm() > 0 && v.selected_point) {
        std::optional<Vec3> to = drag_target(v.camera, s.doc.shape.polygon[*v.selected_point], mouse, vp, lock);
        if (s.derived.bending_plane && lock < 0) {  // a planar actuator: where the cursor's ray meets the bending plane (ahead, not grazing)
          if (std::optional<Vec3> on = ray_plane_point(pixel_ray(v.camera, mouse, vp), s.doc.shape.polygon[0], *s.derived.bending_plane)) to = on;
        }
        if (to) {
          const bool inext = app.inextensible != io.KeyCtrl;
          const double t0 = app.host.clock_us ? app.host.clock_us() : 0.0;
          const std::string msg = drag_point(s, *v.selected_point, *to, inext ? DragKind::inextensible : DragKind::free);
          if (app.host.clock_us) s.derived.solve_us = app.host.clock_us() - t0;
          if (!msg.empty()) app.host.message = msg;
          v.boundary_flash = s.at_boundary;
        }
      }
      break;
    case StudioApp::Dragging::obstacle:  // moved where it is now (t); its t = 0 centre follows
      if (delta.norm() > 0 && v.selected_obstacle && *v.selected_obstacle < static_cast<int>(s.doc.scene.obstacles.size())) {
        Obstacle o = s.doc.scene.obstacles[*v.selected_obstacle];
        const double t = s.run.planner.step * s.doc.scene.planner.dt;
        if (std::optional<Vec3> to = drag_target(v.camera, o.center_at(t), mouse, vp, lock)) o.center = *to - t * o.velocity, set_obstacle(s, *v.selected_obstacle, o);
      }
      break;
    case StudioApp::Dragging::target:
      if (delta.norm() > 0) {
        const double t = s.run.planner.step * s.doc.scene.planner.dt;
        const Vec3 now = s.doc.scene.target.point + t * s.doc.scene.target.velocity;
        if (std::optional<Vec3> to = drag_target(v.camera, now, mouse, vp, lock)) set_target(s, *to - t * s.doc.scene.target.velocity);
      }
      break;
    case StudioApp::Dragging::none: break;
  }
  if (!over_ui && io.MouseWheel != 0.0f) {
    if (io.KeyShift && v.selected_obstacle && *v.selected_obstacle < static_cast<int>(s.doc.scene.obstacles.size())) {
      Obstacle o = s.doc.scene.obstacles[*v.selected_obstacle];  // Shift + wheel resizes the selected obstacle
      begin_edit(s);
      o.radius = std::clamp(o.radius * std::pow(1.1, std::clamp(double(io.MouseWheel), -kMaxNotchesPerEvent, kMaxNotchesPerEvent)), 1e-4, 100.0);
      set_obstacle(s, *v.selected_obstacle, o);
    } else {  // towards the cursor, a bounded factor a notch (camera.hpp), never past L / 10 nor into an obstacle
      const double nan = std::numeric_limits<double>::quiet_NaN();
      zoom_at(v.camera, io.MouseWheel, ImGui::IsMousePosValid() ? mouse : Vec2(nan, nan), vp, zoom_limits(app));
    }
  }
}

// Ctrl+S: the scene's own file, except a shipped preset (then a copy in the working directory).
std::string save_target(const StudioApp& app) {
  const std::string& p = app.studio.scene_path;
  for (const std::string& preset : app.host.presets)
    if (p == preset) return p.substr(p.find_last_of('/') + 1);
  if (p.find("assets/scenes/") != std::string::npos) return p.substr(p.find_last_of('/') + 1);
  return p.empty() ? "scene.json" : p;
}

// The file name a browser download of the scene gets: the scene's own file name, or scene.json.
std::string download_name(const StudioApp& app) {
  const std::string& p = app.studio.scene_path;
  const std::string base = p.substr(p.find_last_of('/') + 1);
  return base.size() > 5 && base.substr(base.size() - 5) == ".json" ? base : "scene.json";
}

void keyboard(StudioApp& app) {
  ImGuiIO& io = ImGui::GetIO();
  Studio& s = app.studio;
  if (app.host.key_f1 >= 0 && ImGui::IsKeyPressed(app.host.key_f1, false)) app.show_help = !app.show_help;
  // the e-stop: before anything that a text field could swallow
  if (app.host.key_estop >= 0 && ImGui::IsKeyPressed(app.host.key_estop, false) && app.host.bridge) app.host.bridge->request(bridge::Request::estop);
  if (io.WantTextInput) return;
  if (io.KeyCtrl && ImGui::IsKeyPressed('Z', false)) io.KeyShift ? redo(s) : undo(s);
  if (io.KeyCtrl && ImGui::IsKeyPressed('Y', false)) redo(s);
  if (io.KeyCtrl && io.KeyShift && ImGui::IsKeyPressed('C', false)) copy_camera(app);  // File > Copy camera
  if (io.KeyCtrl && io.KeyShift && ImGui::IsKeyPressed('V', false)) {                 // File > Paste camera
    const char* text = ImGui::GetClipboardText();
    paste_camera(app, text ? text : "");
  }
  if (io.KeyCtrl && ImGui::IsKeyPressed('S', false) && app.host.files) notify(app, save_scene(app, save_target(app)));
  if (io.KeyCtrl && ImGui::IsKeyPressed('S', false) && !app.host.files && app.host.download)
    app.host.download(download_name(app), dump_pretty(scene_to_json(s.doc.scene)) + "\n");
  if (io.KeyCtrl) return;
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space), false)) s.run.playing = !s.run.playing;
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow))) s.run.playing = false, planner_step_back(s);  // the timeline, one step
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow))) s.run.playing = false, planner_step(s);
  if (ImGui::IsKeyPressed('N', false)) planner_step(s);
  if (ImGui::IsKeyPressed('R', false)) planner_reset(s);
  if (ImGui::IsKeyPressed('P', false)) app.side_panels = !app.side_panels;
  if (ImGui::IsKeyPressed('G', false)) app.grasp.open = !app.grasp.open;
  if (ImGui::IsKeyPressed('1', false)) set_view(app, PresetView::front);
  if (ImGui::IsKeyPressed('2', false)) set_view(app, PresetView::side);
  if (ImGui::IsKeyPressed('3', false)) set_view(app, PresetView::top);
  if (ImGui::IsKeyPressed('4', false)) set_view(app, PresetView::iso);
  if (ImGui::IsKeyPressed('F', false)) frame_view(app, Framing::selection);
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Home), false)) frame_view(app, Framing::scene);
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Delete)) && app.view.selected_obstacle) {
    begin_edit(s);
    delete_obstacle(s, *app.view.selected_obstacle);
    app.view.selected_obstacle.reset();
  }
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) app.view.selected_obstacle.reset(), app.view.selected_point.reset(), app.view.target_selected = false;
  if (app.host.key_f12 >= 0 && ImGui::IsKeyPressed(app.host.key_f12, false) && (app.host.files || app.host.screenshot_download))
    app.host.screenshot_path = "phstudio.png";
}

double wall_clock_s() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

// A log entry's time: the time of day (local), or seconds for a clock that is not the wall's (tests).
std::string log_time(double t) {
  if (t < 1e9) return fmt(t, "%.1f s");
  const std::time_t tt = static_cast<std::time_t>(t);
  std::tm tm{};
#ifdef _WIN32
  localtime_s(&tm, &tt);
#else
  localtime_r(&tt, &tm);
#endif
  char b[16];
  std::strftime(b, sizeof b, "%H:%M:%S", &tm);
  return b;
}

ImVec4 severity_colour(Severity v) {
  return v == Severity::error ? ImVec4(1.0f, 0.45f, 0.4f, 1) : v == Severity::warning ? ImVec4(1.0f, 0.72f, 0.25f, 1) : ImVec4(0.6f, 0.8f, 1.0f, 1);
}

Severity notice_severity(const std::string& m) {
  for (const char* w : {"cannot", "invalid", "error", "refused", "failed", "is not a number", "is outside", "must be", "unknown", "no such"})
    if (m.find(w) != std::string::npos) return Severity::error;
  return Severity::info;
}

// ------------------------------------------------------------------ panels ----------------------------

// A narrow display (a phone, under 720 display pixels): the side panels are one drawer over the view
// (the Scene and Shape panels as its tabs), not two squeezed columns beside it.
bool drawer_mode(const StudioApp& app) { return ImGui::GetIO().DisplaySize.x < 720.0f * app.host.ui_scale; }

// The side panels' width: 340 display pixels, at most 28 % of the frame; none when they are hidden or
// drawn as a drawer over the view.
float side_width(const StudioApp& app) {
  return app.side_panels && !drawer_mode(app) ? std::min(340.0f * app.host.ui_scale, ImGui::GetIO().DisplaySize.x * 0.28f) : 0.0f;
}

// The run's per-step log for the whole timeline (phstudio plan's contract): `file` ends in .csv or
// .jsonl; written beside the studio, or downloaded in a browser. Returns the status bar's message.
std::string export_run_log(StudioApp& app, const std::string& file) {
  const bool csv = file.size() > 4 && file.compare(file.size() - 4, 4, ".csv") == 0;
  if (timeline_size(app.studio) == 0) return "export: the run has no steps yet (play first)";
  const std::string text = csv ? run_log_csv(app.studio) : run_log_jsonl(app.studio);
  const std::string what = " (" + std::to_string(timeline_size(app.studio)) + " steps)";
  if (!app.host.files) {
    if (!app.host.download) return "export: no files and no downloads here";
    app.host.download(file, text);
    return "downloaded " + file + what;
  }
  std::ofstream f(file, std::ios::binary);
  f << text;
  return f ? "wrote " + file + what : "cannot write " + file;
}

void menu_bar(StudioApp& app) {
  Studio& s = app.studio;
  if (!ImGui::BeginMainMenuBar()) return;
  const bool file_menu = ImGui::BeginMenu("File");
  record_item_rect("File");
  if (file_menu) {
    if (app.host.files) {
      ImGui::SetNextItemWidth(260);
      static char open_buf[512] = "";
      ImGui::InputTextWithHint("##open", "path/to/scene.json", open_buf, sizeof open_buf);
      ImGui::SameLine();
      if (ImGui::Button("Open")) notify(app, open_scene(app, open_buf));
      tip("Open a scene file (format v1, docs/scene-format.md)");
      static char save_buf[512] = "scene.json";
      ImGui::SetNextItemWidth(260);
      ImGui::InputText("##save", save_buf, sizeof save_buf);
      ImGui::SameLine();
      if (ImGui::Button("Save as")) notify(app, save_scene(app, save_buf));
      tip("Write the scene (robot, target, obstacles, planner, actuator) as JSON; Ctrl+S saves to the current file");
      if (ImGui::BeginMenu("Recent", !app.host.recent.empty())) {
        for (const std::string& r : app.host.recent)
          if (ImGui::MenuItem(r.c_str())) notify(app, open_scene(app, r));
        ImGui::EndMenu();
      }
      if (ImGui::MenuItem("Screenshot", "F12")) app.host.screenshot_path = "phstudio.png";
      tip("Write the current frame to phstudio.png");
      if (ImGui::BeginMenu("Export CSV")) {
        for (const char* name : kPlotNames)
          if (ImGui::MenuItem(name)) {
            std::ofstream f(std::string("phstudio_") + name + ".csv");
            f << plot_csv(s, name);
            notify(app, f ? std::string("wrote phstudio_") + name + ".csv" : std::string("cannot write phstudio_") + name + ".csv");
          }
        ImGui::EndMenu();
      }
    }
    if (ImGui::BeginMenu("Export run log", timeline_size(s) > 0)) {  // desktop: a file; browser: a download
      if (ImGui::MenuItem("CSV (phstudio_run.csv)")) notify(app, export_run_log(app, "phstudio_run.csv"));
      tip("Every step of the timeline as phstudio plan --format csv writes it: one row a step, the units in the header");
      if (ImGui::MenuItem("JSON Lines (phstudio_run.jsonl)")) notify(app, export_run_log(app, "phstudio_run.jsonl"));
      tip("Every step of the timeline as phstudio plan writes it: one object a step (SI units), then the summary");
      ImGui::EndMenu();
    }
    if (app.host.open_video && app.host.draw_video_frame) {  // the desktop: ffmpeg (ui/video_ui.cpp)
      if (ImGui::MenuItem("Export video...", nullptr, false, timeline_size(s) > 0)) app.video.open = true;
      record_item_rect("Export video...");
      tip("The run's timeline as a video by ffmpeg (.mp4, .mov or .mkv; H.264, or MPEG-4 part 2 where ffmpeg has no libx264): the 3D view as shown, frame k at t = from + k / fps of simulated time, "
          "a progress bar and Cancel; the studio goes on meanwhile");
    }
    if (app.host.record_webm) {  // a browser: its own encoder (desktop: the FFmpeg export)
      const bool recording = app.host.recording_webm && app.host.recording_webm();
      if (ImGui::MenuItem(recording ? "Stop recording (download phstudio.webm)" : "Export video (WebM): record")) {
        app.host.record_webm(!recording);
        // the run plays while it is recorded: only where the recording started (no MediaRecorder: the
        // page says why in the status bar and the run stays as it was)
        if (!recording && app.host.recording_webm && app.host.recording_webm()) s.run.playing = true;
      }
      tip("The canvas as it is drawn, recorded as WebM by the browser's MediaRecorder (30 fps) while the run plays; choose Stop recording "
          "to download it as phstudio.webm");
    }
    if (!app.host.files && app.host.upload && ImGui::MenuItem("Open scene file...")) app.host.upload();
    if (!app.host.files && app.host.upload) tip("Load a scene JSON file from this computer (format v1); dropping a file on the page works too");
    if (!app.host.files && app.host.download) {
      if (ImGui::MenuItem("Download scene (JSON)", "Ctrl+S")) app.host.download(download_name(app), dump_pretty(scene_to_json(s.doc.scene)) + "\n");
      tip("Save the scene (robot, target, obstacles, planner, actuator) as a JSON file");
      if (ImGui::BeginMenu("Download CSV")) {
        for (const char* name : kPlotNames)
          if (ImGui::MenuItem(name)) app.host.download(std::string("phstudio_") + name + ".csv", plot_csv(s, name));
        ImGui::EndMenu();
      }
    }
    if (ImGui::MenuItem("Copy camera", "Ctrl+Shift+C")) copy_camera(app);
    tip("The view's camera as JSON on the clipboard: {\"target\": [x, y, z], \"distance\": d, \"yaw\": a, \"pitch\": b, \"fov\": f} (m, rad); "
        "phstudio render --camera FILE and Paste camera take it back");
    if (ImGui::MenuItem("Paste camera", "Ctrl+Shift+V")) {
      const char* text = ImGui::GetClipboardText();
      paste_camera(app, text ? text : "");
    }
    tip("The camera of the JSON on the clipboard (as Copy camera writes it); a bad one is named in the status bar and changes nothing");
    if (!app.host.files && app.host.screenshot_download && ImGui::MenuItem("Download screenshot (PNG)", "F12")) app.host.screenshot_path = "phstudio.png";
    if (!app.host.files && app.host.screenshot_download) tip("The frame drawn again at 1, 2 or 4 times its pixels (View > Screenshot), downloaded as phstudio.png");
    if (ImGui::BeginMenu("Presets")) {
      for (const std::string& p : app.host.presets)
        if (ImGui::MenuItem(p.substr(p.find_last_of('/') + 1).c_str())) notify(app, open_scene(app, p));
      ImGui::EndMenu();
    }
    if (app.host.can_quit && ImGui::MenuItem("Quit")) app.host.quit = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    if (ImGui::MenuItem("Undo", "Ctrl+Z", false, !s.history.undo.empty())) undo(s);
    if (ImGui::MenuItem("Redo", "Ctrl+Y", false, !s.history.redo.empty())) redo(s);
    ImGui::MenuItem("Inextensible drags", nullptr, &app.inextensible);
    tip("On: a dragged GL point keeps the length exactly L (Ctrl while dragging: the other mode)");
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    if (ImGui::MenuItem("Front", "1")) set_view(app, PresetView::front);
    if (ImGui::MenuItem("Side", "2")) set_view(app, PresetView::side);
    if (ImGui::MenuItem("Top (plane view of planar fingers)", "3")) set_view(app, PresetView::top);
    if (ImGui::MenuItem("Perspective", "4")) set_view(app, PresetView::iso);
    tip("The opening view: the arm as large as it can be with its target and the obstacles on the way in view");
    if (ImGui::MenuItem("Frame selection", "F")) frame_view(app, Framing::selection);
    tip("Fit the view to the selected obstacle, GL point or target (the whole arm when nothing is selected), keeping its direction");
    if (ImGui::MenuItem("Frame scene", "Home")) frame_view(app, Framing::scene);
    tip("Fit the view to the arm, its base, the target and every obstacle, keeping its direction");
    ImGui::MenuItem("Follow the arm", nullptr, &app.follow_arm);
    tip("During a run the view moves with the mobile base");
    ImGui::Separator();
    ImGui::MenuItem("Side panels", "P", &app.side_panels);
    tip("The Scene and Shape panels; hidden, the 3D view takes the whole width (narrow screens start so; there they open as a drawer over the view)");
    ImGui::MenuItem("Message log", nullptr, &app.show_log);
    tip("The last 50 messages with their times and severities (a click on the status bar opens it too)");
    if (ImGui::BeginMenu("Pressure unit")) {
      for (PressureUnit u : {PressureUnit::bar, PressureUnit::kPa})
        if (ImGui::MenuItem(pressure_unit_name(u), nullptr, app.pressure_unit == u)) app.pressure_unit = u;
      ImGui::EndMenu();
    }
    tip("One unit for every pressure: the Pressures panel, the plots, the actuator's limit, the Bridge panel and the Gripper window");
    if ((app.host.files || app.host.screenshot_download) && ImGui::BeginMenu("Screenshot (F12)")) {
      for (int k : {1, 2, 4})
        if (ImGui::MenuItem((std::to_string(k) + "x size").c_str(), nullptr, app.screenshot_scale == k)) app.screenshot_scale = k;
      tip("F12 writes the frame at 1, 2 or 4 times its pixels (the 3D view and the panels drawn again at that size)");
      ImGui::MenuItem("Transparent background", nullptr, &app.screenshot_transparent);
      tip("Off (the default): an opaque PNG, every pixel's alpha 255. On: the 3D view's background is transparent, the shells translucent");
      ImGui::EndMenu();
    }
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Planner")) {
    if (ImGui::MenuItem(s.run.playing ? "Pause" : "Play", "Space")) s.run.playing = !s.run.playing;
    if (ImGui::MenuItem("Step", "N")) planner_step(s);
    if (ImGui::MenuItem("Reset", "R")) planner_reset(s);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Gripper")) {
    ImGui::MenuItem("Gripper window", "G", &app.grasp.open);
    for (const std::string& p : app.host.grasp_presets)
      if (ImGui::MenuItem(p.substr(p.find_last_of('/') + 1).c_str())) notify(app, open_grasp(app, p));
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::MenuItem("Shortcuts and help", "F1", &app.show_help);
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

void overlays_panel(StudioApp& app) {
  Overlays& o = app.view.overlays;
  ImGui::Checkbox("Ground grid", &o.grid), tip("The ground plane z = 0, 10 cm or 5 cm squares by scene size");
  ImGui::SameLine();
  ImGui::Checkbox("Axes", &o.axes), tip("World axes x (red), y (green), z (blue, up)");
  ImGui::Checkbox("Influence shells", &o.influence), tip("Each obstacle's influence range rho0: the repulsion [3.47] acts inside it");
  ImGui::Checkbox("GL polygon", &o.gl_polygon), tip("The Gauss-Lobatto polygon r_0..r_5 [3.32]: its edges are (w_k/2) L T(s_k); drag its points");
  ImGui::Checkbox("GL nodes", &o.gl_nodes), tip("The curve at the Gauss-Lobatto nodes t_k, where the polygon's edges are tangent [3.31]");
  ImGui::Checkbox("Bezier polygon", &o.bezier_polygon), tip("The septic's 8 Bezier control points p_0..p_7 [3.26]");
  ImGui::Checkbox("Hodograph", &o.hodograph), tip("p'(xi) = A(xi) i A*(xi) [3.4], scaled by 1/7 and drawn from the base");
  ImGui::Checkbox("Curvature comb", &o.curvature_comb), tip("-kappa(s) N(s) at the samples [3.29]: longer teeth, tighter bending");
  ImGui::Checkbox("Osculating circle", &o.osculating_circle), tip("The circle of radius 1/kappa at the curve point under the cursor");
  ImGui::Checkbox("Sliding-mode backbone", &o.backbone), tip("The planner's backbone [3.52-3.54] (red) next to its PH reduced model (the tube)");
  ImGui::Checkbox("Base route", &o.route), tip("The guided planner's route for the base on the ground (cyan; dashed grey: no route to the target, the way to the nearest it can get)");
  ImGui::Checkbox("Other branches", &o.ghosts), tip("Every other septic with the same GL polygon [3.3], as ghost curves; pick one in the Shape panel");
  ImGui::Checkbox("Trail", &o.trail), tip("The run's path up to the time shown: the base (grey) and the tip, green within the tolerance, yellow at 10x, red from 100x");
  ImGui::Checkbox("Ghost arms", &o.ghost_arms), tip("The arm every N seconds of the run up to the time shown (the thesis's Fig. 3.7/3.12)");
  if (o.ghost_arms) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(90);
    double every = o.ghost_every;
    if (ImGui::InputDouble("every (s)", &every, 0.0, 0.0, "%.2f", ImGuiInputTextFlags_EnterReturnsTrue) && std::isfinite(every))
      o.ghost_every = std::clamp(every, std::max(0.05, app.studio.doc.scene.planner.dt), 3600.0);
  }
}

void shape_panel(StudioApp& app) {
  Studio& s = app.studio;
  const Derived& d = s.derived;
  ImGui::Text("length %.4f m of L = %.4f m", d.length, d.prescribed_length), tip("Achieved arc length (exact for a PH curve [3.9]) against the prescribed L");
  ImGui::Text("bending energy %.4g 1/m", d.energy), tip("E = 1/2 int kappa^2 ds [3.45]");
  ImGui::Text("max curvature %.4g 1/m (kappa_max %.4g)", d.max_kappa, s.doc.scene.robot.kappa_max), tip("The bound of the sliding mode [3.46]");
  ImGui::Text("tip error %.2f mm", 1e3 * d.tip_error), tip("|p(L) - p_d|: the curve's end to the target where it is now");
  if (s.doc.shape.from_planner && s.run.last && std::abs(s.run.last->tip_error - d.tip_error) > 1e-4)
    ImGui::TextWrapped("planner's tip error %.2f mm (the GL polygon's end; the fitted ROM curve ends %.2f mm from it)", 1e3 * s.run.last->tip_error,
                       1e3 * (s.run.last->tip - d.tip).norm()),
        tip("The planner measures the backbone's GL polygon end [3.32]; when the septic is fitted (docs/planner.md), the curve ends elsewhere");
  if (d.clearance) ImGui::Text("clearance %.1f mm", 1e3 * *d.clearance), tip("Smallest distance from the arm to an obstacle's surface");
  if (!d.branches.empty()) {
    ImGui::Separator();
    ImGui::Text("septics with this GL polygon: %zu", d.branches.size()), tip("The exact inverse of [3.32]: up to 6 curves share a polygon (docs/gl.md)");
    for (std::size_t i = 0; i < d.branches.size(); ++i) {
      ImGui::PushID(static_cast<int>(i));
      const std::string label = (static_cast<int>(i) == d.branch ? "* " : "  ") + std::string("branch ") + std::to_string(i + 1) + ": E = " + fmt(d.branches[i].energy);
      if (ImGui::Selectable(label.c_str(), static_cast<int>(i) == d.branch)) notify(app, select_branch(s, static_cast<int>(i)), Severity::info);
      tip("Switch the arm to this curve (same GL polygon, same length, another energy)");
      ImGui::PopID();
    }
  }
}

// Playback speed in simulated seconds per wall second (the frame rate does not change it).
void speed_combo(Studio& s) {
  const auto name = [](double v) { return v == kSpeedMax ? std::string("max") : fmt(v, "%gx"); };
  ImGui::SetNextItemWidth(70);
  if (ImGui::BeginCombo("speed", name(s.run.speed).c_str())) {
    for (double v : kPlaybackSpeeds)
      if (ImGui::Selectable(name(v).c_str(), v == s.run.speed)) s.run.speed = v, drop_carry(s.run);
    ImGui::EndCombo();
  }
  tip("Playback in simulated seconds per wall second, whatever the frame rate; max: as many steps as a frame can compute");
}

// The timeline's scrubber: the run's time in s; dragging it shows that step (the playback pauses).
void timeline_scrubber(Studio& s, float width) {
  const int n = timeline_size(s);
  int v = s.run.playhead + 1;  // over the steps: 0 the start (playhead -1), k the timeline's step k - 1
  std::string label = timeline_label(s);
  for (std::size_t i = label.find('%'); i != std::string::npos; i = label.find('%', i + 2)) label.insert(i, "%");  // a format
  ImGui::SetNextItemWidth(width);
  ImGui::BeginDisabled(n == 0);
  if (ImGui::SliderInt("##timeline", &v, 0, std::max(n, 1), label.c_str(), ImGuiSliderFlags_AlwaysClamp)) {
    s.run.playing = false;
    if (v - 1 != s.run.playhead) scrub_to(s, v - 1);
  }
  ImGui::EndDisabled();
  tip("The run's timeline, a step a notch from the start (no step taken) to the last step computed: every step is kept; drag to show the arm, the base, the obstacles and every panel at that step");
}

void planner_panel(StudioApp& app) {
  Studio& s = app.studio;
  if (ImGui::Button(s.run.playing ? "Pause" : "Play")) {
    if (!s.run.playing && !s.doc.shape.from_planner) begin_edit(s);  // the run replaces an edited shape: undoable
    s.run.playing = !s.run.playing;
  }
  tip("Run the planner: the base law chosen in Robot (guided or the thesis's [3.50]), the sliding-mode arm [3.52-3.54] (Space)");
  ImGui::SameLine();
  if (ImGui::Button("Step")) planner_step(s);
  tip("One planner step of dt (N)");
  ImGui::SameLine();
  if (ImGui::Button("Reset")) planner_reset(s);
  tip("Back to the scene's start: base, heading, time 0 (R)");
  ImGui::SameLine();
  speed_combo(s);
  timeline_scrubber(s, -1.0f);
  if (s.run.full) ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.2f, 1), "timeline full (%zu MiB): Reset or export the logs", s.run.cap_bytes >> 20);
  const PlannerState& p = s.run.planner;
  ImGui::Text("t = %.2f s, step %d of %d", shown_time(s), s.run.playhead + 1, timeline_size(s));
  tip("The step shown and the steps the run has computed (Left/Right: one step back/forward; an edit of the scene here restarts the run from this step, Ctrl+Z gives the rest back)");
  if (s.doc.scene.robot.kind == RobotKind::mobile) {
    ImGui::Text("base law: %s%s", mode_name(s.doc.scene.planner.mode),
                s.doc.scene.planner.mode == PlannerMode::guided && p.route_step >= 0
                    ? (p.route.found ? ", route found" : p.route.waits_on_moving ? ", waiting for a moving obstacle to pass" : ", no route to the target")
                    : "");
    tip("guided: the route the base follows, searched over the ground around obstacles where they will be (core/guide.hpp)");
  }
  if (p.reached) ImGui::TextColored(ImVec4(0.3f, 0.9f, 0.3f, 1), "target reached (within %.1f mm for %.1f s)", 1e3 * s.doc.scene.planner.tolerance, s.doc.scene.planner.settle_time);
  if (p.stalled) {
    ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.2f, 1), "STALL: no progress for %.1f s", s.doc.scene.planner.stall_time);
    tip("The planner stops and says why: the cause below, from the arm shown and the field at its time");
    if (s.derived.stall) {  // why, and what to try (core/planner: explain_stall, derived once a frame)
      const StallReport& why = *s.derived.stall;
      ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + 360.0f);
      ImGui::TextWrapped("%s", why.reason.c_str());
      ImGui::TextColored(ImVec4(0.8f, 0.8f, 0.5f, 1), "Try: %s", why.suggestion.c_str());
      ImGui::PopTextWrapPos();
    }
  }
  if (p.collided) ImGui::TextColored(ImVec4(1.0f, 0.3f, 0.3f, 1), "the arm touched an obstacle");
}

// A number of the scene (a double, stored in SI, shown in units 10^-k of it: ui/plot.hpp number_field):
// taken when the field is left after an edit; outside [lo, hi] it is refused with a message naming the
// field, the value and the range, and the field shows the old value again.
bool edit_double(StudioApp& app, const char* label, double& v, double lo, double hi, const char* help, int k = 0) {
  std::string error;
  double x = v;
  const bool changed = number_field(label, x, k, 120.0f * app.host.ui_scale, error);
  std::string name = label;
  name = name.substr(0, name.find("##"));
  tip((std::string(help) + "\n\n" + name + ": " + decimal_text(v, k)).c_str());  // every digit, however narrow the field
  if (!error.empty()) notify(app, error, Severity::error);
  if (!changed) return false;
  if (!(x >= lo && x <= hi)) {
    notify(app, name + ": " + decimal_text(x, k) + " is outside " + decimal_text(lo, k) + " to " + decimal_text(hi, k), Severity::error);
    return false;
  }
  v = x;
  return true;
}

bool edit_vec(StudioApp& app, const char* label, Vec3& v, const char* help) {
  std::string error;
  double f[3] = {v.x(), v.y(), v.z()};
  const bool changed = vector_field(label, f, 0, 210.0f * app.host.ui_scale, error);
  std::string name = label;
  tip((std::string(help) + "\n\n" + name.substr(0, name.find("##")) + ": " + decimal_text(v.x()) + ", " + decimal_text(v.y()) + ", " + decimal_text(v.z())).c_str());
  if (!error.empty()) notify(app, error, Severity::error);
  if (changed) v = Vec3(f[0], f[1], f[2]);
  return changed;
}

void scene_panel(StudioApp& app) {
  Studio& s = app.studio;
  Scene sc = s.doc.scene;
  bool changed = false;
  if (!sc.name.empty()) ImGui::TextWrapped("%s", sc.name.c_str());
  if (ImGui::CollapsingHeader("Robot", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::Text("%s base", sc.robot.kind == RobotKind::mobile ? "mobile (Robotino-XT)" : "fixed");
    const double L_before = sc.robot.length;
    if (edit_double(app, "L (m)", sc.robot.length, 1e-3, 100.0, "The arm's inextensible length L [3.17]; the PH curve keeps it exactly (the actuator's segments scale with it)")) {
      changed = true;
      if (sc.actuator)
        for (RodSegment& g : sc.actuator->segments) g.length *= sc.robot.length / L_before;
    }
    double k = sc.robot.kappa_max;
    if (edit_double(app, "kappa_max (1/m)", k, 1e-3, 1e4, "The sliding mode's curvature bound [3.46]")) sc.robot.kappa_max = k, sc.robot.kappa_profile.clear(), changed = true;
    if (sc.robot.kind == RobotKind::mobile) {
      changed |= edit_double(app, "base speed (m/s)", sc.robot.base_speed, 1e-6, 100.0, "v_d of the mobile base [3.57]");
      int mode = sc.planner.mode == PlannerMode::thesis ? 1 : 0;
      ImGui::SetNextItemWidth(120);
      if (ImGui::Combo("base law", &mode, "guided\0thesis\0")) {
        sc.planner.mode = mode == 1 ? PlannerMode::thesis : PlannerMode::guided;
        changed = true;
      }
      tip("guided (default): the holonomic base follows a route searched over the ground, judged by the whole arm, and the "
          "arm's repulsion reaches the base; thesis: the base follows -grad Phi at the base [3.50] and can stop in APF's local "
          "minima (docs/planner.md)");
    }
    changed |= edit_double(app, "k_att (J/m^2)", sc.planner.k_att, 1e-9, 1e9, "Attraction gain of Phi_att = 1/2 k_att |p - p_d|^2 [3.60] (Table 3.2: 2). The potential Phi is taken as an energy in J, so its gradient is a force in N");
    changed |= edit_double(app, "k_rep (J m^2)", sc.planner.k_rep, 0.0, 1e9, "Repulsion gain of Phi_rep = 1/2 k_rep (1/rho - 1/rho0)^2 [3.47] (Table 3.2: 2); Phi in J");
    changed |= edit_double(app, "dt (s)", sc.planner.dt, 1e-6, 10.0, "The planner's time step");
  }
  if (ImGui::CollapsingHeader("Target", ImGuiTreeNodeFlags_DefaultOpen)) {
    changed |= edit_vec(app, "point (m)##target", sc.target.point, "p_d, the attractor [3.60]; drag the green sphere in the viewport");
    changed |= edit_vec(app, "velocity (m/s)##target", sc.target.velocity, "A moving target (a disturbance the planner follows)");
  }
  if (ImGui::CollapsingHeader("Obstacles", ImGuiTreeNodeFlags_DefaultOpen)) {
    int remove = -1;
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      ImGui::PushID(static_cast<int>(i));
      Obstacle& o = sc.obstacles[i];
      const bool sel = app.view.selected_obstacle && *app.view.selected_obstacle == static_cast<int>(i);
      if (ImGui::Selectable(("obstacle " + std::to_string(i)).c_str(), sel)) app.view.selected_obstacle = static_cast<int>(i);
      changed |= edit_vec(app, "centre (m)", o.center, "The sphere's centre at t = 0 (a moving one is at centre + t velocity); drag it in the viewport");
      changed |= edit_double(app, "radius (m)", o.radius, 1e-4, 100.0, "The sphere's radius R");
      changed |= edit_double(app, "influence (m)", o.influence, 1e-4, 100.0, "rho0: the repulsion acts within this distance of the surface [3.47]");
      changed |= edit_vec(app, "velocity (m/s)", o.velocity, "The sphere moves at this velocity: centre + t velocity (0: it stands still)");
      if (ImGui::SmallButton("delete")) remove = static_cast<int>(i);
      tip("Remove this obstacle (Delete key on the selected one)");
      ImGui::PopID();
    }
    if (remove >= 0) sc.obstacles.erase(sc.obstacles.begin() + remove), changed = true, app.view.selected_obstacle.reset();
    if (ImGui::Button("Add obstacle")) {
      Obstacle o;
      o.center = 0.5 * (s.derived.tip + sc.target.point) + Vec3(0, 0.1 * sc.robot.length, 0);
      o.radius = 0.1 * sc.robot.length, o.influence = 0.15 * sc.robot.length;
      sc.obstacles.push_back(o), changed = true;
    }
    tip("A new sphere between the tip and the target; move it by dragging");
  }
  if (sc.actuator && ImGui::CollapsingHeader("Actuator")) {
    ImGui::TextWrapped("%s", sc.actuator->name.c_str());
    for (std::size_t i = 0; i < sc.actuator->segments.size(); ++i) {
      RodSegment& g = sc.actuator->segments[i];
      ImGui::PushID(static_cast<int>(i));
      ImGui::Text("segment %zu: %.0f mm, %zu chamber(s)", i, 1e3 * g.length, g.chambers.size());
      changed |= edit_double(app, "E (Pa)", g.E, 1.0, 1e12, "Young's modulus (Yeoh: E = 4 C1 (1 + nu) [5.1-5.3])");
      changed |= edit_double(app, "I (m^4)", g.I, 1e-20, 1.0, "Second moment about the neutral layer (Huygens-Steiner [4.5])");
      if (!g.chambers.empty()) {
        double psi = g.chambers[0].moment_arm;
        if (edit_double(app, "Psi (m^3)", psi, 1e-15, 1.0, "Chamber moment arm: M = Psi p [4.2]; all chambers of the segment")) {
          for (Chamber& c : g.chambers) c.moment_arm = psi;
          changed = true;
        }
      }
      const std::string pmax = std::string("max (") + pressure_unit_name(app.pressure_unit) + ")##pmax";
      changed |= edit_double(app, pmax.c_str(), g.pressure_max, 1e2, 1e8, "The actuator's upper pressure limit (the unit: View > Pressure unit)", pressure_exponent(app.pressure_unit));
      ImGui::PopID();
    }
  }
  if (changed) {
    const History before = s.history;
    begin_edit(s);
    if (std::optional<Error> e = set_scene(s, sc)) {
      s.history = before;  // a refused edit leaves the history as it was
      notify(app, e->message(), Severity::error);
    }
  }
}

void pressures_panel(StudioApp& app) {
  const Studio& s = app.studio;
  const Derived& d = s.derived;
  if (!d.pressures) {
    ImGui::TextWrapped("%s", d.pressure_note.c_str());
    return;
  }
  ImGui::TextWrapped("EB-computed pressures for the current shape (inverse model [4.24], %s)", d.pressures->achievable ? "all reachable" : "NOT all reachable");
  tip("Equivalent curvature per segment (its arc-length mean), then p = (E I kappa - m) / (Psi - I kappa); three chambers: the smallest at the lower limit (docs/mechanics.md)");
  const std::vector<RodSegment>& seg = s.doc.scene.actuator->segments;
  for (std::size_t i = 0; i < d.pressures->segments.size(); ++i) {
    const SegmentInverse& g = d.pressures->segments[i];
    ImGui::Text("segment %zu: kappa_eq %.3g 1/m %s", i, d.pressures->planar ? g.equivalent_curvature.y() : g.equivalent_curvature.norm(), g.reachable ? "" : "(unreachable)");
    const PressureUnit u = app.pressure_unit;
    for (std::size_t j = 0; j < g.pressures.size(); ++j) {
      const double p = pressure_in(g.pressures[j], u), hi = pressure_in(seg[i].pressure_max, u);
      const float frac = static_cast<float>(std::clamp(p / hi, 0.0, 1.0));
      const std::string label = "chamber " + std::to_string(j + 1) + ": " + fmt(p, u == PressureUnit::kPa ? "%.1f" : "%.3f") + " / " +
                                fmt(hi, u == PressureUnit::kPa ? "%.0f" : "%.2f") + " " + pressure_unit_name(u);
      ImGui::PushStyleColor(ImGuiCol_PlotHistogram, g.reachable ? ImVec4(0.3f, 0.7f, 0.4f, 1) : ImVec4(0.9f, 0.3f, 0.3f, 1));
      ImGui::ProgressBar(frac, ImVec2(220, 0), label.c_str());
      ImGui::PopStyleColor();
      tip(g.reachable ? "Commanded pressure against the actuator's limit" : "The shape needs more than the range allows: this is the limit, the curvature is what it achieves");
    }
  }
  for (const std::string& m : d.pressures->messages) ImGui::TextColored(ImVec4(1.0f, 0.5f, 0.4f, 1), "%s", m.c_str());
}

void plots_panel(StudioApp& app) {
  const Studio& s = app.studio;
  const Derived& d = s.derived;
  const float w = std::max(200.0f, ImGui::GetContentRegionAvail().x), h = 120;
  plot("kappa", d.s, {{&d.kappa, IM_COL32(240, 160, 40, 255), "kappa"}}, "s (m)", "kappa (1/m)", ImVec2(w, h), s.doc.scene.robot.kappa_max);
  tip("Curvature along the arc [3.29]; the magenta line is kappa_max [3.46]");
  std::vector<double> tau = d.tau;  // tau is undefined where kappa vanishes (an inflection): not drawn there
  for (std::size_t i = 0; i < tau.size(); ++i)
    if (d.kappa[i] < 1e-2 * s.doc.scene.robot.kappa_max) tau[i] = NAN;
  plot("tau", d.s, {{&tau, IM_COL32(80, 200, 240, 255), "tau"}}, "s (m)", "tau (1/m)", ImVec2(w, h), std::nullopt, 0.2 * s.doc.scene.robot.kappa_max);
  tip("Torsion along the arc [3.29]; undefined (not drawn) where kappa < kappa_max / 100, near inflections");
  if (s.run.last) {
    const Backbone& b = s.run.last->backbone;
    std::vector<double> bs;
    for (std::size_t i = 0; i < b.sigma.size(); ++i) bs.push_back(i * b.ds);
    plot("sigma", bs, {{&b.sigma, IM_COL32(220, 90, 90, 255), "|sigma|"}}, "s (m)", "|sigma| (J/m)", ImVec2(w, h));
    tip("The sliding variable sigma = |grad Phi| T + grad Phi along the backbone [3.53]: 0 when the tangent points down the potential. Phi is taken as an energy in J (k_att in J/m^2), so sigma is in J/m = N");
  }
  const std::span<const TimeSample> hist = run_samples(s);
  // a click on a time plot shows that time (the timeline's step); the playhead is the white line
  const auto time_plot_click = [&](double t0, double t1) {
    const Box area = last_plot_area();  // the plot's axes (ui/plot.cpp's plot_layout)
    const float x0 = area.x0, x1 = area.x1;
    if (t1 > t0 && x1 > x0) {
      const float px = static_cast<float>(x0 + (shown_time(s) - t0) / (t1 - t0) * (x1 - x0));
      ImGui::GetWindowDrawList()->AddLine(ImVec2(px, area.y0), ImVec2(px, area.y1), IM_COL32(255, 255, 255, 140));
    }
    if (ImGui::IsItemClicked() && x1 > x0) {
      app.studio.run.playing = false;
      scrub_to(app.studio, step_at_time(s, t0 + (ImGui::GetIO().MousePos.x - x0) / (x1 - x0) * (t1 - t0)));
    }
  };
  if (hist.size() >= 2) {
    std::vector<double> t, e, err, cl;
    std::vector<std::vector<double>> cp(3);
    std::vector<std::vector<double>> pr;
    const std::size_t stride = (hist.size() + 1999) / 2000;  // at most 2000 points a plot (an hour is 72000 steps)
    for (std::size_t i = 0; i < hist.size(); i += stride) {
      const TimeSample& x = i + stride >= hist.size() ? hist.back() : hist[i];  // the last sample always
      t.push_back(x.t), e.push_back(x.energy), err.push_back(1e3 * x.tip_error), cl.push_back(1e3 * x.clearance);
      if (x.control_points.size() > 4)
        for (int k = 0; k < 3; ++k) cp[k].push_back(x.control_points[4][k]);
      if (pr.size() < x.pressures.size()) pr.resize(x.pressures.size());
      for (std::size_t j = 0; j < x.pressures.size(); ++j) pr[j].push_back(pressure_in(x.pressures[j], app.pressure_unit));
    }
    const double t0 = t.front(), t1 = t.back();
    plot("energy", t, {{&e, IM_COL32(240, 200, 60, 255), "E"}}, "t (s)", "bending energy (1/m)", ImVec2(w, h));
    time_plot_click(t0, t1);
    plot("tip_error", t, {{&err, IM_COL32(120, 220, 120, 255), "error"}}, "t (s)", "tip error (mm)", ImVec2(w, h));
    time_plot_click(t0, t1);
    plot("clearance", t, {{&cl, IM_COL32(220, 120, 80, 255), "clearance"}}, "t (s)", "clearance (mm)", ImVec2(w, h));
    time_plot_click(t0, t1);
    plot("cp", t, {{&cp[0], IM_COL32(230, 80, 80, 255), "x"}, {&cp[1], IM_COL32(80, 220, 80, 255), "y"}, {&cp[2], IM_COL32(90, 120, 240, 255), "z"}}, "t (s)",
         "control point p_4 (m)", ImVec2(w, h));
    time_plot_click(t0, t1);
    tip("A control point's coordinates over time (thesis Fig. 3.13a)");
    if (!pr.empty()) {
      std::vector<Series> ps;
      static const ImU32 colors[6] = {IM_COL32(230, 80, 80, 255), IM_COL32(80, 220, 80, 255), IM_COL32(90, 120, 240, 255),
                                      IM_COL32(230, 200, 80, 255), IM_COL32(200, 90, 220, 255), IM_COL32(80, 210, 210, 255)};
      static const char* names[6] = {"p1", "p2", "p3", "p4", "p5", "p6"};
      for (std::size_t j = 0; j < pr.size() && j < 6; ++j) ps.push_back({&pr[j], colors[j], names[j]});
      const std::string unit = std::string("pressure (") + pressure_unit_name(app.pressure_unit) + ")";
      plot("pressures", t, ps, "t (s)", unit.c_str(), ImVec2(w, h));
      time_plot_click(t0, t1);
    }
  }
}

void status_bar(StudioApp& app, int height_px) {
  const Studio& s = app.studio;
  const Derived& d = s.derived;
  ImGuiIO& io = ImGui::GetIO();
  const float h = ImGui::GetFrameHeight() * 1.4f;
  ImGui::SetNextWindowPos(ImVec2(0, io.DisplaySize.y - h));
  ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x, h));
  (void)height_px;
  ImGui::Begin("##status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing);
  const auto width = [](const std::string& t) { return double(ImGui::CalcTextSize(t.c_str()).x); };
  // the figures first, cut to half the bar on a narrow display; the newest message in the rest
  char stats[200];
  std::snprintf(stats, sizeof stats, "L %.4f / %.4f m | E %.4g 1/m | solve %.0f us | frame %.1f ms | branch %d of %zu", d.length, d.prescribed_length, d.energy,
                d.solve_us, app.host.frame_ms, d.branch + 1, d.branches.size());
  if (s.run.playing && s.run.meter.factor >= 0)  // the playback's achieved real-time factor (issue 21): simulated s per wall s, the last 0.5 s
    std::snprintf(stats + std::strlen(stats), sizeof stats - std::strlen(stats), " | %.2fx real time", s.run.meter.factor);
  const float avail = ImGui::GetContentRegionAvail().x;
  const std::string figures = elide(stats, std::max(0.5 * avail, std::min(width(stats), avail - 24.0 * ImGui::GetFontSize())), width);
  ImGui::TextUnformatted(figures.c_str());
  tip("Achieved / prescribed length, bending energy, the last drag's core solve time, frame time, septic branch. Click the bar: the message log");
  app.status_text = figures;
  int others = 0;
  if (const LogEntry* m = status_message(s, &others)) {
    ImGui::SameLine();
    const std::string more = others > 0 ? " (+" + std::to_string(others) + ")" : "";
    const double room = ImGui::GetContentRegionAvail().x - width("| ") - width(more) - 4;
    const std::string shown = "| " + elide(m->text, std::max(0.0, room), width);
    app.status_text += " " + shown + more;
    ImGui::TextColored(severity_colour(m->severity), "%s", shown.c_str());
    tip((m->text + "\n\n(" + severity_name(m->severity) + ", " + log_time(m->time) + "; click: the message log)").c_str());
    if (!more.empty()) {
      ImGui::SameLine(0, 2);
      ImGui::TextDisabled("%s", more.c_str());
      tip("Other messages of states still on (warnings, the drag's stop): the message log lists them");
    }
  }
  if (ImGui::IsWindowHovered() && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) app.show_log = !app.show_log;
  ImGui::End();
}

// The message log: the last 50 messages, newest first, each with its time and severity; an ended one
// (its state is over: the drag left the boundary, the warning went) greyed.
void log_window(StudioApp& app) {
  if (!app.show_log) return;
  const ImGuiIO& io = ImGui::GetIO();
  const float w = std::min(680.0f * app.host.ui_scale, io.DisplaySize.x - 16), h = std::min(320.0f * app.host.ui_scale, io.DisplaySize.y * 0.6f);
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - w - 8, io.DisplaySize.y - ImGui::GetFrameHeight() * 1.4f - h - 8), ImGuiCond_Appearing);
  ImGui::SetNextWindowSize(ImVec2(w, h), ImGuiCond_Appearing);
  ImGui::SetNextWindowBgAlpha(0.97f);
  if (!ImGui::Begin("Messages", &app.show_log)) {
    ImGui::End();
    return;
  }
  std::vector<LogEntry>& log = app.studio.log.entries;
  ImGui::Text("%zu of the last %zu messages", log.size(), kLogCap);
  ImGui::SameLine();
  if (ImGui::SmallButton("Clear")) log.clear();
  tip("Empty the log (the states still on post their messages again)");
  if (ImGui::BeginTable("log", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingStretchProp)) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("time", ImGuiTableColumnFlags_WidthFixed, ImGui::CalcTextSize("00:00:00").x + 4);
    ImGui::TableSetupColumn("severity", ImGuiTableColumnFlags_WidthFixed, ImGui::CalcTextSize("warning").x + 4);
    ImGui::TableSetupColumn("message", ImGuiTableColumnFlags_WidthStretch);
    ImGui::TableHeadersRow();
    for (auto it = log.rbegin(); it != log.rend(); ++it) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextDisabled("%s", log_time(it->time).c_str());
      ImGui::TableNextColumn();
      ImGui::TextColored(it->ended ? ImVec4(0.5f, 0.5f, 0.55f, 1) : severity_colour(it->severity), "%s", severity_name(it->severity));
      ImGui::TableNextColumn();
      if (it->ended) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.55f, 0.55f, 0.6f, 1));
      ImGui::TextWrapped("%s%s", it->text.c_str(), it->ended ? " (ended)" : "");
      if (it->ended) ImGui::PopStyleColor();
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

// The timeline under the 3D view (issue 21), once the run has steps: play/pause, a step either way,
// the scrubber over the run's time, the speed.
void timeline_bar(StudioApp& app) {
  Studio& s = app.studio;
  if (timeline_size(s) == 0) return;
  const ImGuiIO& io = ImGui::GetIO();
  const float side = side_width(app), bottom = ImGui::GetFrameHeight() * 1.4f, h = ImGui::GetFrameHeightWithSpacing() + 8;
  ImGui::SetNextWindowPos(ImVec2(side, io.DisplaySize.y - bottom - h));
  ImGui::SetNextWindowSize(ImVec2(std::max(200.0f, io.DisplaySize.x - 2 * side), h));
  ImGui::SetNextWindowBgAlpha(0.55f);
  ImGui::Begin("##timeline_bar", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing);
  if (ImGui::Button(s.run.playing ? "Pause##bar" : "Play##bar")) s.run.playing = !s.run.playing;
  tip("Play / pause the run at the speed (Space)");
  ImGui::SameLine();
  if (ImGui::ArrowButton("##back", ImGuiDir_Left)) s.run.playing = false, planner_step_back(s);
  tip("One step back (Left)");
  ImGui::SameLine();
  if (ImGui::ArrowButton("##forward", ImGuiDir_Right)) s.run.playing = false, planner_step(s);
  tip("One step forward, along the timeline or a new step at its end (Right)");
  ImGui::SameLine();
  ImGui::PushID("bar");
  timeline_scrubber(s, ImGui::GetContentRegionAvail().x - 150);
  ImGui::SameLine();
  speed_combo(s);
  ImGui::PopID();
  ImGui::End();
}

void help_window(StudioApp& app) {
  if (!app.show_help) return;
  ImGui::SetNextWindowSize(ImVec2(520, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("Help (F1)", &app.show_help);
  ImGui::TextWrapped(
      "PH Shape Studio: the whole shape of a soft arm from the control points of a length-constrained PH curve "
      "(the thesis, chapters 3-5).\n\n"
      "Mouse or touch: left-drag a yellow GL point to reshape the arm: the curve follows it with its length L and never changes "
      "branch; where it cannot follow, the reason is written next to the handle (point 1 slides along the base ray). A repeated "
      "click on overlapping handles picks the next one. The orange ring ahead of the tip turns the tip's direction. Left-drag the green target or an obstacle to move it. Left-drag "
      "empty space to orbit, right/middle-drag to pan, wheel (or pinch) to zoom towards the cursor; Shift+wheel resizes the selected obstacle. Hold X, Y or Z "
      "while dragging to move along that axis; Ctrl while dragging: free mode (the length changes). With Other branches on, "
      "click a ghost curve to switch the arm to it.\n\n"
      "Keys: Space play/pause (at the speed in the Planner panel), Left/Right one step back/forward along the timeline, N one step, R reset, 1/2/3/4 front/side/top/perspective, "
      "F frame the selection (or the arm), Home frame the scene, P side panels, G the Gripper window, "
      "Delete removes the selected obstacle, Ctrl+Z / Ctrl+Y undo / redo, %s, F1 this help.\n\n"
      "Colours: the tube by curvature against kappa_max (blue low, green half, orange at the bound, magenta beyond).\n\n"
      "The Gripper window (Gripper menu): the three-finger gripper of chapter 5 grasping a mushroom cap. Drag its view to orbit; "
      "dashed is each finger's desired shape, solid the finger on the cap; Push pushes the cap for 1 s (docs/gripper.md).",
      app.host.files ? "Ctrl+S save, F12 screenshot" : "Ctrl+S download the scene");
  ImGui::End();
}

}  // namespace

std::string open_scene(StudioApp& app, const std::string& path, bool* loaded) {
  bool ok = false;
  if (loaded) *loaded = false;
  const std::string text = read_file(path, ok);
  if (!ok) return "cannot read " + path;
  return load_scene_text(app, text, path, loaded);
}

std::string load_scene_text(StudioApp& app, const std::string& text, const std::string& path, bool* loaded) {
  if (loaded) *loaded = false;
  Result<Json> j = parse_json_text(text, path);
  if (!j) return j.error().message();
  if (gripper::is_grasp_scene(*j)) {  // a grasp scene opens in the Gripper window
    if (!app.host.files) return path + ": grasp scenes open from the Gripper window's presets here";
    const std::string m = open_grasp(app, path);
    if (loaded) *loaded = m.rfind("opened ", 0) == 0;
    return m;
  }
  Result<Scene> sc = scene_from_json(*j);
  if (!sc) return path + ": " + sc.error().message();
  if (loaded) *loaded = true;
  History keep = app.studio.history;
  Snapshot before;  // the scene left, with its run's timeline (shared, no copy): undo gives both back
  before.doc = app.studio.doc, before.planner = app.studio.run.planner, before.last = app.studio.run.last, before.scene_path = app.studio.scene_path;
  before.timeline = app.studio.run.timeline, before.playhead = app.studio.run.playhead;
  before.timeline_steps = app.studio.run.timeline_steps, before.timeline_bytes = app.studio.run.timeline_bytes;
  keep.undo.push_back(before);
  MessageLog log = std::move(app.studio.log);  // the log goes on across scenes
  for (LogEntry& e : log.entries) e.ended = e.ended || !e.state.empty();  // the old scene's states are over
  const double now = app.studio.now;
  app.studio = make_studio(*sc);
  app.studio.history = keep;
  log.entries.insert(log.entries.end(), app.studio.log.entries.begin(), app.studio.log.entries.end());
  if (log.entries.size() > kLogCap) log.entries.erase(log.entries.begin(), log.entries.end() - kLogCap);
  app.studio.log = std::move(log), app.studio.now = now;
  app.studio.scene_path = path;
  set_view(app, PresetView::iso);
  app.view.selected_obstacle.reset(), app.view.selected_point.reset();
  remember(app.host, path);
  return "opened " + path;
}

std::string save_scene(StudioApp& app, const std::string& path) {
  std::ofstream f(path);
  f << dump_pretty(scene_to_json(app.studio.doc.scene)) << "\n";
  if (!f) return "cannot write " + path;
  app.studio.scene_path = path;
  remember(app.host, path);
  return "saved " + path;
}

bool apply_app_action(StudioApp& app, const ScriptAction& a, std::string& message) {
  if (apply_model_action(app.studio, a, message)) {
    if (a.action == "select_branch" && message.empty()) app.host.message = app.posted_message = app.studio.branch_note;  // the status bar too (posted once)
    return true;
  }
  if (a.action == "view") {
    set_view(app, a.view);
  } else if (a.action == "copy_camera") {
    copy_camera(app);
  } else if (a.action == "paste_camera") {
    const char* clip = a.has_text ? nullptr : ImGui::GetClipboardText();
    message = paste_camera(app, a.has_text ? a.text : clip ? clip : "");
  } else if (a.action == "export_video") {  // File > Export video: the dialog's fields, then Start
    VideoDialog& d = app.video;
    std::snprintf(d.path, sizeof d.path, "%s", a.file.c_str());
    d.fps = a.fps, d.from = a.from, d.to = a.until, d.width = a.width, d.height = a.height, d.open = true;
    d.frames_per_frame = a.frames_per_frame;
    message = d.error = start_video_export(app);
  } else if (a.action == "cancel_video") {
    cancel_video_export(app);
  } else if (a.action == "export_logs") {
    app.host.message = export_run_log(app, a.file);
    if (app.host.message.rfind("wrote ", 0) != 0 && app.host.message.rfind("downloaded ", 0) != 0) message = app.host.message;
  } else if (a.action == "save_scene") {
    if (!app.host.files) {
      message = "save_scene: no files here (a browser): use Download scene";
      return true;
    }
    app.host.message = save_scene(app, a.file);
    if (app.host.message.rfind("saved ", 0) != 0) message = app.host.message;
  } else if (a.action == "bridge") {
    if (a.name == "connect") {
      app.bridge.connect.rig = a.rig, app.bridge.connect.log = a.log, app.bridge.connect.watchdog = a.watchdog;
      app.bridge.connect.codec = a.codec == "f64" ? bridge::Codec::f64 : bridge::Codec::json;
      message = bridge_connect(app);
    } else if (a.name == "replay") {
      message = bridge_load_replay(app, a.file);
    } else if (!app.host.bridge) {
      message = "bridge: no rig link here";
    } else if (a.name == "disconnect") {
      app.host.bridge->disconnect();
    } else {
      for (bridge::Request r : {bridge::Request::arm, bridge::Request::run, bridge::Request::hold, bridge::Request::vent, bridge::Request::estop,
                                bridge::Request::reset, bridge::Request::disarm})
        if (a.name == bridge::request_name(r)) app.host.bridge->request(r);
    }
  } else if (a.action == "grasp") {
    GraspModel& m = app.grasp.model;
    if (a.name == "open") {
      app.host.message = open_grasp(app, a.file);
      if (app.host.message.rfind("opened ", 0) != 0) message = app.host.message;
    } else if (a.name == "close") {
      app.grasp.open = false;
    } else if (!m.loaded) {
      message = "grasp: no grasp scene is open";
    } else if (a.name == "push") {
      message = grasp_push(m, a.to);
    } else if (a.name == "seek") {
      m.playing = false;
      grasp_seek(m, a.radius);
    } else if (a.name == "envelope") {
      GraspEnvelope& e = m.envelope;
      if (!a.sweep.is_null()) {
        Result<gripper::EnvelopeSpec> spec = envelope_spec_from_json(a.sweep, e.spec, "sweep");
        if (!spec) {
          message = spec.error().message();
          return true;
        }
        e.spec = *spec;
      }
      message = envelope_start(m);
      if (message.empty() && a.wait) envelope_wait(m);
      app.grasp.open = app.grasp.show_envelope = true;
    } else if (a.name == "cancel_envelope") {
      envelope_cancel(m);
    } else if (a.name == "open_cell") {
      const gripper::EnvelopeSpec& c = m.envelope.computed;
      const int n[4] = {static_cast<int>(c.shapes.size()), c.diameters.count, c.depths.count, c.rims.count};
      if (m.envelope.caps.empty()) {
        message = "open_cell: no envelope has been computed";
      } else if (a.cell[0] >= n[0] || a.cell[1] >= n[1] || a.cell[2] >= n[2] || a.cell[3] >= n[3]) {
        message = "open_cell: the sweep has " + std::to_string(n[0]) + " x " + std::to_string(n[1]) + " x " + std::to_string(n[2]) + " x " + std::to_string(n[3]) + " cells";
      } else {
        const std::size_t k = ((static_cast<std::size_t>(a.cell[0]) * n[1] + a.cell[1]) * n[2] + a.cell[2]) * n[3] + a.cell[3];
        message = envelope_open_cell(m, k);
        m.envelope.map = envelope_map_of(c, k);
      }
    } else {
      m.playing = a.name == "play";
    }
  } else if (a.action == "overlay") {
    Overlays& ov = app.view.overlays;
    bool* flag = a.name == "grid" ? &ov.grid : a.name == "axes" ? &ov.axes : a.name == "influence" ? &ov.influence
               : a.name == "bezier_polygon" ? &ov.bezier_polygon : a.name == "gl_polygon" ? &ov.gl_polygon : a.name == "gl_nodes" ? &ov.gl_nodes
               : a.name == "hodograph" ? &ov.hodograph : a.name == "curvature_comb" ? &ov.curvature_comb
               : a.name == "osculating_circle" ? &ov.osculating_circle : a.name == "backbone" ? &ov.backbone : a.name == "route" ? &ov.route : a.name == "ghosts" ? &ov.ghosts
               : a.name == "trail" ? &ov.trail : a.name == "ghost_arms" ? &ov.ghost_arms : nullptr;
    if (a.every > 0) ov.ghost_every = a.every;
    if (!flag) message = "overlay: no overlay named '" + a.name + "'";
    else *flag = a.on;
  } else {
    return false;
  }
  return true;
}

void notify(StudioApp& app, const std::string& text, Severity severity) {
  if (text.empty()) return;
  app.host.message = app.posted_message = text;
  post_message(app.studio, severity, text);
}

void notify(StudioApp& app, const std::string& text) { notify(app, text, notice_severity(text)); }

void post_host_message(StudioApp& app) {
  Studio& s = app.studio;
  Host& h = app.host;
  if (!h.message.empty() && h.message != app.posted_message) {  // a notice set by the platform or a panel
    const bool boundary = s.at_boundary && app.dragging == StudioApp::Dragging::point;  // said by the drag that stopped
    post_message(s, boundary ? Severity::warning : notice_severity(h.message), h.message, boundary ? "boundary" : "");
  }
  app.posted_message = h.message;
  sync_state_messages(s);
  // a notice tied to a state that has ended leaves the status bar (and --dump-state's message) with it
  for (auto it = s.log.entries.rbegin(); it != s.log.entries.rend(); ++it)
    if (it->text == h.message) {
      if (it->ended) h.message.clear(), app.posted_message.clear();
      break;
    }
}

std::string plot_csv(const Studio& s, const std::string& name) {
  std::ostringstream o;
  o.precision(17);
  const Derived& d = s.derived;
  if (name == "arc") {
    o << "s_m,kappa_per_m,tau_per_m\n";
    for (std::size_t i = 0; i < d.s.size(); ++i) o << d.s[i] << "," << d.kappa[i] << "," << d.tau[i] << "\n";
    return o.str();
  }
  const std::span<const TimeSample> h = run_samples(s);
  if (name == "energy" || name == "tip_error" || name == "clearance") {
    o << "t_s," << (name == "energy" ? "energy_per_m" : name == "tip_error" ? "tip_error_m" : "clearance_m") << "\n";
    for (const TimeSample& x : h) o << x.t << "," << (name == "energy" ? x.energy : name == "tip_error" ? x.tip_error : x.clearance) << "\n";
  } else if (name == "control_points") {
    o << "t_s";
    for (int k = 0; k < 8; ++k) o << ",p" << k << "_x,p" << k << "_y,p" << k << "_z";
    o << "\n";
    for (const TimeSample& x : h) {
      o << x.t;
      for (const Vec3& p : x.control_points) o << "," << p.x() << "," << p.y() << "," << p.z();
      o << "\n";
    }
  } else if (name == "pressures") {
    o << "t_s";
    const std::size_t n = h.empty() ? 0 : h.back().pressures.size();
    for (std::size_t k = 0; k < n; ++k) o << ",p" << k + 1 << "_Pa";
    o << "\n";
    for (const TimeSample& x : h) {
      o << x.t;
      for (double p : x.pressures) o << "," << p;
      o << "\n";
    }
  }
  return o.str();
}

namespace {
// Real-time playback (issue 21): the steps the last frame's wall time owes at the speed
// (playback_steps), each only while the frame's compute budget lasts (a step slower than real time
// drops the debt rather than freezing the window); max: steps for the whole budget. The achieved
// real-time factor is measured over the simulated time actually shown.
void playback(StudioApp& app) {
  const double start = app.host.clock_us ? app.host.clock_us() : 0.0, budget_us = 1e6 / 30.0;
  std::function<bool()> over_budget;
  if (app.host.clock_us) over_budget = [&] { return app.host.clock_us() - start > budget_us; };
  playback_frame(app.studio, app.host.frame_ms / 1000.0, over_budget);
}
}  // namespace

void studio_frame(StudioApp& app, int width, int height) {
  ImGui::NewFrame();
  if (app.studio.now < 1e9) {  // the first frame: the log starts on the wall clock
    for (LogEntry& e : app.studio.log.entries) e.time = wall_clock_s();
  }
  app.studio.now = wall_clock_s();
  keyboard(app);
  if (!app.panels) {  // the 3D view alone, the whole frame
    app.view.vx = app.view.vy = 0, app.view.vw = std::max(1, width), app.view.vh = std::max(1, height);
  } else {  // the 3D viewport: between the side panels, below the menu bar, above the status bar
    const ImGuiIO& io = ImGui::GetIO();
    const float sx = io.DisplayFramebufferScale.x, sy = io.DisplayFramebufferScale.y;
    const float top = ImGui::GetFrameHeight(), bottom = ImGui::GetFrameHeight() * 1.4f, side = side_width(app);
    app.view.vx = static_cast<int>(side * sx), app.view.vy = static_cast<int>(top * sy);
    app.view.vw = std::max(1, static_cast<int>((io.DisplaySize.x - 2 * side) * sx));
    app.view.vh = std::max(1, static_cast<int>((io.DisplaySize.y - top - bottom) * sy));
  }
  if (app.pending_view && laid_out(app.view)) {  // the first frame: framed for the laid-out viewport
    const PresetView pv = *app.pending_view;
    app.pending_view.reset();
    set_view(app, pv);
  }
  viewport_input(app, width, height);
  post_host_message(app);  // before any panel reads the log: the drag's message, tied to its stop
  Studio& s = app.studio;
  playback(app);
  follow_arm(app);
  bridge_frame(app);
  const ImGuiIO& io = ImGui::GetIO();
  if (!app.panels) {
    ImGui::Render();
    app.renderer.draw(s, app.view, width, height);
    return;
  }
  menu_bar(app);
  const float top = ImGui::GetFrameHeight(), bottom = ImGui::GetFrameHeight() * 1.4f, side = side_width(app);
  if (side > 0) {
  ImGui::SetNextWindowPos(ImVec2(0, top), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(side, io.DisplaySize.y - top - bottom), ImGuiCond_Always);
  ImGui::Begin("Scene", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  if (ImGui::CollapsingHeader("Planner", ImGuiTreeNodeFlags_DefaultOpen)) planner_panel(app);
  scene_panel(app);
  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) overlays_panel(app);
  if (app.host.bridge || app.host.files) {  // a browser has neither a rig link nor log files
    if (ImGui::CollapsingHeader("Bridge", app.bridge.snap.connected ? ImGuiTreeNodeFlags_DefaultOpen : 0)) bridge_panel(app);
    tip("The hardware console: a rig's pressures and markers live, or a recorded session (docs/bridge-protocol.md)");
  }
  ImGui::End();
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - side, top), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(side, io.DisplaySize.y - top - bottom), ImGuiCond_Always);
  ImGui::Begin("Shape", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  if (ImGui::CollapsingHeader("Curve", ImGuiTreeNodeFlags_DefaultOpen)) shape_panel(app);
  if (ImGui::CollapsingHeader("Pressures", ImGuiTreeNodeFlags_DefaultOpen)) pressures_panel(app);
  if (ImGui::CollapsingHeader("Plots", ImGuiTreeNodeFlags_DefaultOpen)) plots_panel(app);
  ImGui::End();
  }
  if (app.side_panels && drawer_mode(app)) {  // a phone: one drawer over the view, the panels as tabs
    const float w = std::min(360.0f * app.host.ui_scale, io.DisplaySize.x - 24.0f);
    ImGui::SetNextWindowPos(ImVec2(0, top), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(w, io.DisplaySize.y - top - bottom), ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.96f);
    if (ImGui::Begin("Panels", &app.side_panels, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse)) {
      if (ImGui::BeginTabBar("drawer")) {
        if (ImGui::BeginTabItem("Scene")) {
          if (ImGui::CollapsingHeader("Planner", ImGuiTreeNodeFlags_DefaultOpen)) planner_panel(app);
          scene_panel(app);
          if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) overlays_panel(app);
          ImGui::EndTabItem();
        }
        if (ImGui::BeginTabItem("Shape")) {
          if (ImGui::CollapsingHeader("Curve", ImGuiTreeNodeFlags_DefaultOpen)) shape_panel(app);
          if (ImGui::CollapsingHeader("Pressures", ImGuiTreeNodeFlags_DefaultOpen)) pressures_panel(app);
          if (ImGui::CollapsingHeader("Plots", ImGuiTreeNodeFlags_DefaultOpen)) plots_panel(app);
          ImGui::EndTabItem();
        }
        ImGui::EndTabBar();
      }
    }
    ImGui::End();
  }
  status_bar(app, height);
  timeline_bar(app);
  log_window(app);
  gripper_window(app);
  video_dialog(app);
  help_window(app);
  // ghost branches' energies next to their curves
  if (app.view.overlays.ghosts) {
    ImDrawList* fg = ImGui::GetBackgroundDrawList();
    const Vec2 vp = viewport_size(app.view.vw, app.view.vh);
    for (std::size_t b = 0; b < s.derived.branches.size(); ++b) {
      if (static_cast<int>(b) == s.derived.branch) continue;
      if (std::optional<Vec2> q = project(app.view.camera, point(s.derived.branches[b].curve, 0.6), vp))
        fg->AddText(ImVec2(float((q->x() + app.view.vx) / io.DisplayFramebufferScale.x), float((q->y() + app.view.vy) / io.DisplayFramebufferScale.y)), IM_COL32(210, 210, 230, 255),
                    ("E = " + fmt(s.derived.branches[b].energy)).c_str());
    }
  }
  handle_overlays(app);
  ImGui::Render();
  app.renderer.draw(s, app.view, width, height);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace ph::ui
