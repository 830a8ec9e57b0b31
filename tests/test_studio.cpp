// The studio's logic without a window: camera and picking maths, drags keeping the length, undo/redo,
// branch switching, scripts, the dumped state, scene round trips, CSV export.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <set>
#include <filesystem>
#include <random>
#include <tuple>
#include <cmath>
#include <fstream>
#include <future>
#include <sstream>

#include <Eigen/Geometry>

#include "core/drag.hpp"
#include "core/gauss_lobatto.hpp"
#include "core/grasp_envelope.hpp"
#include "core/scene_json.hpp"
#include "ui/camera.hpp"
#include "ui/renderer.hpp"
#include "ui/script.hpp"
#include "ui/studio_model.hpp"
#include "ui/studio_ui.hpp"
#include "test_util.hpp"

namespace ph::ui {
namespace {

Scene preset(const std::string& name, const std::string& folder = "/assets/scenes/") {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + folder + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  return scene_from_json(parse_json_text(ss.str(), name).value()).value();
}

Camera test_camera(bool ortho) {
  Camera c;
  c.target = Vec3(0.3, -0.1, 0.2), c.distance = 1.3, c.yaw = 0.7, c.pitch = 0.35, c.orthographic = ortho;
  return c;
}

// A ray through a pixel projects back onto that pixel, all along the ray (perspective and orthographic).
TEST(Camera, PixelRayProjectsBackToItsPixel) {
  const Vec2 vp(1280, 800);
  for (bool ortho : {false, true}) {
    const Camera c = test_camera(ortho);
    for (const Vec2& px : {Vec2(640, 400), Vec2(10, 790), Vec2(1200, 33)}) {
      const Ray r = pixel_ray(c, px, vp);
      EXPECT_NEAR(r.direction.norm(), 1.0, 1e-12);
      for (double t : {0.5, 1.0, 3.0}) {
        const std::optional<Vec2> q = project(c, r.origin + t * r.direction, vp);
        ASSERT_TRUE(q);
        EXPECT_LT((*q - px).norm(), 1e-7) << ortho << " " << t;
      }
    }
  }
}

// The view-plane drag: the target lies in the plane through the anchor facing the camera and under the
// cursor; with an axis lock it moves along that axis only, to the axis point nearest the cursor's ray.
TEST(Camera, DragTargetsTheViewPlaneOrTheLockedAxis) {
  const Vec2 vp(1280, 800), px(700, 300);
  const Camera c = test_camera(false);
  const Vec3 anchor(0.35, -0.05, 0.25), forward = (c.target - eye(c)).normalized();
  const Vec3 p = drag_target(c, anchor, px, vp).value();
  EXPECT_NEAR((p - anchor).dot(forward), 0.0, 1e-12);
  EXPECT_LT((project(c, p, vp).value() - px).norm(), 1e-7);
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 q = drag_target(c, anchor, px, vp, axis).value();
    for (int k = 0; k < 3; ++k)
      if (k != axis) {
        EXPECT_NEAR(q[k], anchor[k], 1e-12);
      }
    // nearest point: the segment to the ray is perpendicular to the axis
    const Ray r = pixel_ray(c, px, vp);
    const double t = (q - r.origin).dot(r.direction);
    EXPECT_NEAR((q - (r.origin + t * r.direction)).dot(Vec3::Unit(axis)), 0.0, 1e-12);
  }
}

// The planar drag's ray/plane point: on the plane and on the ray ahead of the eye; none behind the eye
// (t <= 0) or for a ray within |cos| <= 0.05 of the plane, both sides of each threshold.
TEST(Camera, RayPlanePointIsAheadAndNotGrazing) {
  const Vec3 o(0.1, 0.2, 0.3), n = Vec3::UnitZ();
  const auto ray_at = [&](double c, double height) {  // from `height` above the plane, |d . n| = c, going down
    return Ray{o + Vec3(0.0, 0.0, height), Vec3(std::sqrt(1.0 - c * c), 0.0, -c)};
  };
  for (double c : {1.0, 0.5, 0.06, 0.051}) {
    const Ray r = ray_at(c, 0.4);
    const std::optional<Vec3> p = ray_plane_point(r, o, n);
    ASSERT_TRUE(p) << c;
    EXPECT_NEAR((*p - o).dot(n), 0.0, 1e-15) << c;                                       // on the plane
    EXPECT_NEAR(((*p - r.origin) - (*p - r.origin).dot(r.direction) * r.direction).norm(), 0.0, 1e-14) << c;  // on the ray
    EXPECT_GT((*p - r.origin).dot(r.direction), 0.0) << c;                               // ahead
    EXPECT_NEAR((*p - r.origin).norm(), 0.4 / c, 1e-12 / c) << c;                        // t = h / cos
  }
  for (double c : {0.049, 0.02, 0.0}) EXPECT_FALSE(ray_plane_point(ray_at(c, 0.4), o, n)) << c;  // grazing
  EXPECT_FALSE(ray_plane_point(ray_at(0.5, -0.4), o, n));  // below the plane going down: it is behind the eye
  EXPECT_TRUE(ray_plane_point(Ray{o - Vec3(0, 0, 0.4), Vec3(0.0, 0.0, 1.0)}, o, n));  // below, going up: ahead
  EXPECT_FALSE(ray_plane_point(Ray{o, Vec3(0.6, 0.0, 0.8)}, o, n));  // t = 0: the eye on the plane
  EXPECT_FALSE(ray_plane_point(ray_at(0.5, 0.4), o, n, 0.6));  // the cutoff is the caller's
}

TEST(Camera, PickingTakesTheNearestWithinTheRadius) {
  const Vec2 vp(800, 600);
  const Camera c = test_camera(false);
  const std::vector<Vec3> pts{Vec3(0.3, -0.1, 0.2), Vec3(0.32, -0.1, 0.2), Vec3(0.0, 0.5, 0.0)};
  const Vec2 p1 = project(c, pts[1], vp).value();
  EXPECT_EQ(pick_point(c, pts, p1 + Vec2(1, 0), vp, 12.0), 1);
  EXPECT_FALSE(pick_point(c, pts, Vec2(5, 5), vp, 12.0));
}

// ---- the camera as people expect it (issue 20) -------------------------------------------------------

// The projected points of a framing: all inside the central (1 - margin) of the viewport (to 1e-6 px),
// and on the tight axis their box spans exactly that much (the fit touches both side planes).
struct FitCheck {
  bool all_inside = true;
  double fill = 0.0;  // the larger of the box's spans over the view's, per axis
};
FitCheck check_fit(const Camera& c, const std::vector<Vec3>& pts, const Vec2& vp, double margin) {
  FitCheck out;
  Eigen::AlignedBox2d box;
  for (const Vec3& p : pts) {
    const std::optional<Vec2> q = project(c, p, vp);
    if (!q) {
      out.all_inside = false;
      continue;
    }
    box.extend(*q);
    for (int k = 0; k < 2; ++k)
      if (q->coeff(k) < 0.5 * margin * vp[k] - 1e-6 || q->coeff(k) > (1.0 - 0.5 * margin) * vp[k] + 1e-6) out.all_inside = false;
  }
  if (!box.isEmpty()) out.fill = std::max(box.sizes().x() / vp.x(), box.sizes().y() / vp.y());
  return out;
}

// Seeded random point sets (1 to 60 points, spreads from 1 mm to 10 m, anywhere within 20 m), random
// orientations and aspects, perspective and orthographic: every set fits, tightly on one axis.
TEST(CameraFraming, FitPointsFillsTheViewWithinTheMarginOnRandomSets) {
  std::mt19937_64 rng(20);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int cases = 0, fitted = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double spread = ph::test::log_uniform(rng, 1e-3, 10.0);
    const Vec3 centre(20 * u(rng), 20 * u(rng), 20 * u(rng));
    std::vector<Vec3> pts(1 + trial % 60);
    for (Vec3& p : pts) p = centre + spread * Vec3(u(rng), u(rng), 0.3 * u(rng));
    if (pts.size() == 1) pts.push_back(pts[0] + Vec3(spread, 0, 0));  // a lone point has no extent to fill
    Camera o;
    o.yaw = 3.14159 * u(rng), o.pitch = 1.5 * u(rng), o.fov_y = 0.4 + 0.5 * (u(rng) + 1), o.orthographic = trial % 3 == 0;
    const double aspect = ph::test::log_uniform(rng, 0.4, 2.5), margin = 0.04 + 0.06 * (u(rng) + 1);
    const Vec2 vp(800 * aspect, 800);
    const Camera c = fit_points(pts, o, aspect, margin, 1e-9);
    EXPECT_EQ(c.yaw, o.yaw);
    EXPECT_EQ(c.pitch, o.pitch);
    const FitCheck k = check_fit(c, pts, vp, margin);
    ++cases;
    const bool ok = k.all_inside && std::abs(k.fill - (1.0 - margin)) < 1e-6;
    fitted += ok;
    EXPECT_TRUE(ok) << "trial " << trial << ": inside " << k.all_inside << ", fill " << k.fill << " against " << 1.0 - margin;
  }
  std::printf("fit_points: %d of %d random sets fill the view to the margin, all points inside\n", fitted, cases);
}

// A set smaller than the minimum distance allows: the eye backs off along the view axis to it, the
// points stay centred (to 2 px; a perspective fit centres the frustum, not the box) and inside, and no
// longer fill the view.
TEST(CameraFraming, FitPointsKeepsTheMinimumDistance) {
  Camera o;
  const std::vector<Vec3> pts{Vec3(1, 2, 3), Vec3(1.001, 2, 3)};
  const Camera c = fit_points(pts, o, 1.5, 0.08, 0.5);
  EXPECT_NEAR(c.distance, 0.5, 1e-12);
  const FitCheck k = check_fit(c, pts, Vec2(1200, 800), 0.08);
  EXPECT_TRUE(k.all_inside);
  EXPECT_LT(k.fill, 0.1);
  EXPECT_LT((project(c, Vec3(1.0005, 2, 3), Vec2(1200, 800)).value() - Vec2(600, 400)).norm(), 2.0);  // centred
  EXPECT_EQ(fit_points({}, o, 1.5).target, o.target);  // nothing to frame: unchanged
}

// The wheel zooms towards the cursor: the point under it (in the plane through the orbit centre) keeps
// its pixel, the distance scales by 0.88 a notch, and one event counts as at most 3 notches (the
// browser's 100 "notches" of a pixel-mode wheel event are 3), both sides of the bound; never nearer the
// orbit centre than the minimum, never past it (the view direction is kept).
TEST(CameraZoom, ZoomsTowardsTheCursorByABoundedFactor) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (bool ortho : {false, true})
    for (int trial = 0; trial < 50; ++trial) {
      Camera c = test_camera(ortho);
      c.yaw = 6 * u(rng), c.pitch = 1.4 * (u(rng) - 0.5);
      const Vec2 vp(900, 700), px(900 * u(rng), 700 * u(rng));
      const Vec3 fixed = drag_target(c, c.target, px, vp).value();
      for (double notches : {1.0, -1.0, 2.5, 3.0, 4.0, 100.0, -100.0}) {
        Camera z = c;
        const double f = zoom_at(z, notches, px, vp, ZoomLimits{});
        const double want = std::pow(0.88, std::clamp(notches, -3.0, 3.0));
        EXPECT_NEAR(f, want, 1e-12) << notches;
        EXPECT_NEAR(z.distance, c.distance * want, 1e-12 * c.distance);
        EXPECT_LT((project(z, fixed, vp).value() - px).norm(), 1e-6) << "ortho " << ortho << " notches " << notches;
        EXPECT_EQ(z.yaw, c.yaw);
        EXPECT_EQ(z.pitch, c.pitch);
      }
      EXPECT_NEAR(zoom_factor(3.0 + 1e-9), zoom_factor(3.0), 0.0);
      EXPECT_LT(zoom_factor(3.0 - 1e-3), zoom_factor(2.0));  // below the bound the notches count
      ZoomLimits lim;
      lim.min_distance = 0.2;
      Camera z = c;
      for (int k = 0; k < 100; ++k) zoom_at(z, 3.0, px, vp, lim);
      EXPECT_NEAR(z.distance, 0.2, 1e-12);
      EXPECT_EQ(zoom_at(z, 1.0, px, vp, lim), 1.0);  // at the minimum: no further
      EXPECT_GT(zoom_at(z, -1.0, px, vp, lim), 1.0);  // out still works
    }
  Camera c = test_camera(false);
  const double d0 = c.distance;
  EXPECT_EQ(zoom_at(c, std::nan(""), Vec2(10, 10), Vec2(100, 100), ZoomLimits{}), 1.0);
  EXPECT_EQ(c.distance, d0);
}

// A solid between the eye and the cursor's point: zooming in stops with the eye on its surface, never
// inside; from inside a solid only zooming out moves.
TEST(CameraZoom, TheEyeNeverEntersASolid) {
  Camera c = test_camera(false);
  const Vec2 vp(800, 600), px(400, 300);  // the centre: the eye moves straight at the orbit centre
  ZoomLimits lim;
  const Vec3 e0 = eye(c), centre = e0 + 0.5 * (c.target - e0);
  lim.solids.push_back({centre, 0.1});
  for (int k = 0; k < 200; ++k) {
    zoom_at(c, 1.0, px, vp, lim);
    ASSERT_GE((eye(c) - centre).norm(), 0.1 - 1e-12) << k;
  }
  EXPECT_NEAR((eye(c) - centre).norm(), 0.1, 1e-6);  // stopped at the surface
  EXPECT_NEAR(c.distance, 0.5 * test_camera(false).distance + 0.1, 1e-6);
  Camera inside = test_camera(false);
  lim.solids = {{eye(inside), 0.05}};
  EXPECT_EQ(zoom_at(inside, 1.0, px, vp, lim), 1.0);
  EXPECT_GT(zoom_at(inside, -1.0, px, vp, lim), 1.0);
}

std::vector<std::string> scene_presets() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes"))
    if (e.path().extension() == ".json") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The 3D viewport at 1280 x 800 with the side panels (studio_frame's layout: 340 px panels, a 19 px
// menu bar and a 26.6 px status bar), and on a 390 x 844 phone without them.
void lay_out(StudioApp& app, int w, int h, bool side_panels) {
  const double side = side_panels ? std::min(340.0, 0.28 * w) : 0.0, top = 19.0, bottom = 19.0 * 1.4;
  app.view.vx = static_cast<int>(side), app.view.vy = static_cast<int>(top);
  app.view.vw = static_cast<int>(w - 2 * side), app.view.vh = static_cast<int>(h - top - bottom);
}

// Every preset opens framed on what matters: at 1280 x 800 the arm is at least 100 px long and the
// target, the base and the obstacles on the way are inside the view; F (nothing selected) frames the
// arm at least 300 px long; Home brings every obstacle into view. The same on a phone's view.
TEST(CameraFraming, EveryPresetOpensWithTheArmLargeAndTheTargetInView) {
  const std::vector<std::string> names = scene_presets();
  ASSERT_GE(names.size(), 7u);
  for (const auto& [w, h, panels] : {std::tuple{1280, 800, true}, std::tuple{390, 844, false}}) {
    for (const std::string& name : names) {
      StudioApp app;
      app.studio = make_studio(preset(name));
      lay_out(app, w, h, panels);
      set_view(app, PresetView::iso);
      const Vec2 vp(app.view.vw, app.view.vh);
      const double arm = projected_length(app.view.camera, framing_points(app, Framing::arm), vp);
      const Vec3 target = app.studio.doc.scene.target.point;
      const std::optional<Vec2> t = project(app.view.camera, target, vp);
      EXPECT_GE(arm, 100.0) << name << " at " << w << "x" << h;
      ASSERT_TRUE(t) << name;
      EXPECT_TRUE(t->x() > 0 && t->x() < vp.x() && t->y() > 0 && t->y() < vp.y()) << name << ": the target at " << t->transpose();
      EXPECT_TRUE(check_fit(app.view.camera, framing_points(app, Framing::opening), vp, 0.08).all_inside) << name;
      frame_view(app, Framing::selection);  // F with nothing selected: the arm
      const double framed = projected_length(app.view.camera, framing_points(app, Framing::arm), vp);
      if (panels) EXPECT_GE(framed, 300.0) << name;
      frame_view(app, Framing::scene);  // Home
      EXPECT_TRUE(check_fit(app.view.camera, framing_points(app, Framing::scene), vp, 0.08).all_inside) << name;
      for (const Obstacle& o : app.studio.doc.scene.obstacles) EXPECT_TRUE(project(app.view.camera, o.center, vp)) << name;
      std::printf("%-16s %4dx%-4d opening: arm %5.0f px; F: arm %5.0f px\n", name.c_str(), w, h, arm, framed);
      for (PresetView v : {PresetView::front, PresetView::side, PresetView::top}) {  // the plane views fit the same points
        set_view(app, v);
        EXPECT_TRUE(app.view.camera.orthographic);
        EXPECT_TRUE(check_fit(app.view.camera, framing_points(app, Framing::opening), vp, 0.08).all_inside) << name;
      }
    }
  }
}

// F on a selection: an obstacle with its influence shell, or a GL point, fills the view.
TEST(CameraFraming, FFramesTheSelection) {
  StudioApp app;
  app.studio = make_studio(preset("three_obstacles"));
  lay_out(app, 1280, 800, true);
  set_view(app, PresetView::iso);
  const Vec2 vp(app.view.vw, app.view.vh);
  app.view.selected_obstacle = 1;
  frame_view(app, Framing::selection);
  const Obstacle& o = app.studio.doc.scene.obstacles[1];
  EXPECT_LT((project(app.view.camera, o.center, vp).value() - 0.5 * vp).norm(), 0.02 * vp.y());  // centred
  const FitCheck k = check_fit(app.view.camera, framing_points(app, Framing::selection), vp, 0.08);
  EXPECT_TRUE(k.all_inside);
  EXPECT_NEAR(k.fill, 0.92, 1e-6);
  app.view.selected_obstacle.reset(), app.view.selected_point = 3;
  frame_view(app, Framing::selection);
  EXPECT_LT((project(app.view.camera, app.studio.doc.shape.polygon[3], vp).value() - 0.5 * vp).norm(), 0.02 * vp.y());
  EXPECT_NEAR(check_fit(app.view.camera, framing_points(app, Framing::selection), vp, 0.08).fill, 0.92, 1e-6);
}

// Follow the arm: during a run the orbit centre moves exactly as the base shown, the direction and
// distance stay; off, the camera stays where it is.
TEST(CameraFraming, FollowTheArmMovesTheViewWithTheBase) {
  for (bool on : {true, false}) {
    StudioApp app;
    app.studio = make_studio(preset("three_obstacles"));
    lay_out(app, 1280, 800, true);
    set_view(app, PresetView::iso);
    app.follow_arm = on;
    const Camera c0 = app.view.camera;
    const Vec3 b0 = app.studio.run.last ? app.studio.run.last->base : app.studio.run.planner.base;
    follow_arm(app);
    for (int k = 0; k < 60; ++k) planner_step(app.studio), follow_arm(app);
    const Vec3 b1 = app.studio.run.last ? app.studio.run.last->base : app.studio.run.planner.base;
    ASSERT_GT((b1 - b0).norm(), 0.05);  // the base drove
    const Vec3 want = on ? Vec3(c0.target + (b1 - b0)) : c0.target;
    EXPECT_LT((app.view.camera.target - want).norm(), 1e-12) << on;
    EXPECT_EQ(app.view.camera.distance, c0.distance);
    EXPECT_EQ(app.view.camera.yaw, c0.yaw);
  }
}

// The dumped camera has exactly the agreed shape.
TEST(CameraFraming, CameraJsonHasTheAgreedShape) {
  Camera c = test_camera(false);
  const OrderedJson j = camera_json(c);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"target", "distance", "yaw", "pitch", "fov"}));
  EXPECT_EQ(j["target"][0].get<double>(), 0.3);
  EXPECT_EQ(j["distance"].get<double>(), 1.3);
  EXPECT_EQ(j["fov"].get<double>(), c.fov_y);
}

// Dragging the tip solves the IKM [3.2]: the tip goes where asked, the length stays L to round-off;
// an interior GL point's inextensible drag keeps L too.
TEST(StudioModel, DragsKeepTheLength) {
  Studio s = make_studio(preset("three_obstacles"));
  const double L = s.doc.scene.robot.length;
  EXPECT_NEAR(s.derived.length, L, 1e-12);
  ASSERT_EQ(s.derived.control_points.size(), 8u);
  begin_edit(s);
  const Vec3 goal = s.derived.tip + Vec3(-0.05, 0.06, 0.04);
  ASSERT_EQ(drag_point(s, 5, goal, DragKind::inextensible), "");
  EXPECT_LT((s.derived.tip - goal).norm(), 1e-9);
  EXPECT_NEAR(s.derived.length, L, 1e-9 * L);
  EXPECT_EQ(s.history.undo.size(), 1u);
  // an interior point of the planner's arm (a septic off the folds; the IKM's elevated quintic sits on one)
  Studio p = make_studio(preset("three_obstacles"));
  for (int k = 0; k < 150; ++k) planner_step(p);
  const std::vector<Vec3> r = p.doc.shape.polygon;
  const Vec3 goal3 = r[3] + Vec3(0, 0.01, 0.01);
  EXPECT_EQ(drag_point(p, 3, goal3, DragKind::inextensible), "");
  EXPECT_NEAR(p.derived.length, L, 1e-9 * L);
  // the handle is at the goal (the shape follows it, issue 20), the base and its direction clamped
  const std::vector<Vec3>& q = p.doc.shape.polygon;
  EXPECT_LT((q[3] - goal3).norm(), 1e-9 * L) << p.drag_reason;
  EXPECT_EQ(q[0], r[0]);
  EXPECT_LT(((q[1] - q[0]).normalized() - (r[1] - r[0]).normalized()).norm(), 1e-12);
  // free mode: the length follows the point
  begin_edit(s);
  drag_point(s, 5, s.derived.tip + Vec3(0.05, 0, 0), DragKind::free);
  EXPECT_GT(s.derived.length, L + 0.01);
  EXPECT_FALSE(s.derived.warnings.empty());
  EXPECT_EQ(drag_point(s, 0, Vec3::Zero(), DragKind::free), "point 0: only GL points 1 to 5 move (0 is the clamped base)");
}

TEST(StudioModel, UndoAndRedoRestoreTheDocument) {
  Studio s = make_studio(preset("three_obstacles"));
  const std::vector<Vec3> before = s.derived.control_points;
  const std::size_t obstacles = s.doc.scene.obstacles.size();
  begin_edit(s);
  add_obstacle(s, Obstacle{Vec3(0.3, 0.2, 0.3), 0.05, 0.05, Vec3::Zero()});
  begin_edit(s);
  drag_point(s, 5, s.derived.tip + Vec3(-0.03, 0.05, 0.0), DragKind::inextensible);
  const std::vector<Vec3> dragged = s.derived.control_points;
  undo(s);
  EXPECT_EQ(s.doc.scene.obstacles.size(), obstacles + 1);
  EXPECT_EQ(s.derived.control_points, before);  // bit for bit: the document is restored, not recomputed
  undo(s);
  EXPECT_EQ(s.doc.scene.obstacles.size(), obstacles);
  undo(s);  // nothing left: no change
  EXPECT_EQ(s.doc.scene.obstacles.size(), obstacles);
  redo(s), redo(s);
  EXPECT_EQ(s.derived.control_points, dragged);
  begin_edit(s);  // a new edit clears the redo stack
  set_target(s, Vec3(1, 1, 0.3));
  EXPECT_TRUE(s.history.redo.empty());
}

// Another septic with the same GL polygon: the polygon and the length stay, the energy changes.
TEST(StudioModel, SwitchingBranchKeepsThePolygon) {
  Studio s = make_studio(preset("three_obstacles"));
  drag_point(s, 5, s.derived.tip + Vec3(-0.05, 0.08, 0.05), DragKind::inextensible);
  ASSERT_GE(s.derived.branches.size(), 2u);
  const int other = s.derived.branch == 0 ? 1 : 0;
  const std::vector<Vec3> polygon = s.doc.shape.polygon;
  const double e = s.derived.energy;
  select_branch(s, other);
  EXPECT_EQ(s.derived.branch, other);
  for (int k = 0; k < 6; ++k) EXPECT_LT((s.doc.shape.polygon[k] - polygon[k]).norm(), 1e-9);
  EXPECT_NEAR(s.derived.length, s.doc.scene.robot.length, 1e-9);
  EXPECT_NE(s.derived.energy, e);
}

// The planner in the studio is the CLI's planner: the same steps give the same arm, bit for bit.
TEST(StudioModel, PlannerStepsMatchTheCommandLinePlanner) {
  const Scene sc = preset("three_obstacles");
  Studio s = make_studio(sc);
  PlannerState st = initial_state(sc);
  PlanStep last;
  for (int k = 0; k < 20; ++k) planner_step(s), last = plan_step(sc, st);
  EXPECT_EQ(s.derived.control_points, last.control_points);
  EXPECT_EQ(run_samples(s).size(), 20u);
  EXPECT_EQ(timeline_size(s), 20);
}

// The studio's figures beside the arm (tip error, clearance) are the planner's at the step shown, with
// the target and obstacles where they were at that step's time, not at the planner's next step or at
// t = 0: on the moving-obstacle preset, and on a sphere sweeping through a still arm (first inside the
// arm at step 21, tests/scenes/sweep_through_still_arm.json, derived in test_planner.cpp; the collision
// ends the run there).
TEST(StudioModel, DerivedFiguresAreThePlannersAtTheStepShown) {
  for (const auto& [name, folder] : {std::pair<std::string, std::string>{"moving_obstacle", "/assets/scenes/"}, {"sweep_through_still_arm", "/tests/scenes/"}}) {
    const Scene sc = preset(name, folder);
    Studio s = make_studio(sc);
    PlannerState st = initial_state(sc);
    int k = 0;
    for (; k < 30 && !plan_done(sc, st, sc.planner.max_steps); ++k) {
      planner_step(s);
      const PlanStep p = plan_step(sc, st);
      ASSERT_TRUE(s.run.last.has_value());
      EXPECT_EQ(s.run.last->t, p.t);
      // the studio measures at 129 arc-length samples, the planner at 129 parameters: equal ends, and
      // clearances within their sampling (0.2 mm)
      EXPECT_NEAR(s.derived.tip_error, p.tip_error, 1e-9) << name << " step " << k;
      ASSERT_TRUE(s.derived.clearance && p.min_clearance);
      EXPECT_NEAR(*s.derived.clearance, *p.min_clearance, 2e-4) << name << " step " << k;
      if (name == "sweep_through_still_arm") {
        EXPECT_EQ(*s.derived.clearance <= 0.0, k == 21) << "step " << k;
      }
    }
    if (name == "sweep_through_still_arm") {  // the collision at step 21 ends the run, in the studio as in plan
      EXPECT_EQ(k, 22);
      EXPECT_TRUE(s.run.planner.collided);
      EXPECT_FALSE(s.run.playing);
    } else {
      EXPECT_EQ(k, 30);
    }
  }
}

// An edit during a run (an obstacle added in the base's way) makes the guided planner search its route
// again at the next step; a still scene otherwise keeps the route it found at step 0.
TEST(StudioModel, AnEditedSceneIsReplannedByTheGuide) {
  Studio s = make_studio(preset("three_obstacles"));
  for (int k = 0; k < 20; ++k) planner_step(s);
  EXPECT_EQ(s.run.planner.route_step, 0);
  add_obstacle(s, Obstacle{Vec3(1.0, 0.0, 0.33), 0.05, 0.05, Vec3::Zero()});
  planner_step(s);
  EXPECT_EQ(s.run.planner.route_step, 20);
  ASSERT_TRUE(s.run.planner.route.found);
  for (const Vec3& p : s.run.planner.route.points) EXPECT_GT((p - Vec3(1.0, 0.0, p.z())).norm(), 0.05) << "the route crosses the new sphere";
}

// A stall in the studio says why, as plan's summary does: the warning carries explain_stall's reason.
TEST(StudioModel, AStallExplainsItselfInTheWarnings) {
  Scene sc = preset("concave_trap");
  sc.planner.mode = PlannerMode::thesis;  // the thesis's law stops in front of the cup (the guided one goes round)
  Studio s = make_studio(sc);
  for (int k = 0; k < sc.planner.max_steps && !s.run.planner.stalled; ++k) planner_step(s);
  ASSERT_TRUE(s.run.planner.stalled);
  const std::string reason = explain_stall(sc, s.run.planner, *s.run.last).reason;
  EXPECT_NE(reason.find("obstacles 0, 1, 2, 3 and 4"), std::string::npos) << reason;
  EXPECT_NE(std::find(s.derived.warnings.begin(), s.derived.warnings.end(), "stall: " + reason), s.derived.warnings.end());
}

TEST(StudioModel, PressuresFollowTheShape) {
  Studio s = make_studio(preset("cbha_table"));
  ASSERT_TRUE(s.derived.pressures) << s.derived.pressure_note;
  EXPECT_EQ(s.derived.pressures->segments.size(), 2u);
  EXPECT_EQ(s.derived.pressures->segments[0].pressures.size(), 3u);
  Studio none = make_studio(preset("three_obstacles"));
  Scene bare = none.doc.scene;
  bare.actuator.reset();
  ASSERT_FALSE(set_scene(none, bare));
  EXPECT_FALSE(none.derived.pressures);
  EXPECT_NE(none.derived.pressure_note.find("no actuator"), std::string::npos);
}

// Undoing an edit made after a run restores the planner's state with the shape: the arm stays on its base.
TEST(StudioModel, UndoKeepsTheArmOnItsBase) {
  Studio s = make_studio(preset("three_obstacles"));
  for (int k = 0; k < 50; ++k) planner_step(s);
  begin_edit(s);
  set_target(s, Vec3(1.0, 0.3, 0.4));
  for (int k = 0; k < 50; ++k) planner_step(s);
  undo(s);
  EXPECT_EQ(s.run.planner.step, 50);
  ASSERT_TRUE(s.run.last);
  EXPECT_LT((s.doc.shape.polygon.front() - s.run.last->base).norm(), 1e-12);  // the base this arm was computed at
}

// The GL nodes overlay marks points of the curve itself (a review found them drawn at the rule's
// [-1, 1] nodes used as curve parameters, off the arm).
TEST(Renderer, GlNodesLieOnTheCurve) {
  Studio s = make_studio(preset("cbha_table"));
  ViewState v;
  v.overlays = Overlays{};
  v.overlays.gl_nodes = true, v.overlays.gl_polygon = false;
  const FrameGeometry g = build_geometry(s, v);
  ASSERT_EQ(g.points.size(), 5u);  // the m = 5 nodes of the 5-edge polygon
  for (const Vertex& p : g.points) {
    double best = 1e300;
    for (const Vec3& q : s.derived.points) best = std::min(best, (Vec3(p.p[0], p.p[1], p.p[2]) - q).norm());
    EXPECT_LT(best, s.doc.scene.robot.length / 128);  // within a sample spacing of the sampled curve
  }
  EXPECT_LT((Vec3(g.points.front().p[0], g.points.front().p[1], g.points.front().p[2]) - s.derived.points.front()).norm(), 1e-6);
}

TEST(Script, ParsesAndRefusesWithThePath) {
  const Json ok = Json::parse(R"([{"action": "drag", "point": 5, "by": [0.01, 0, 0]}, {"action": "play", "steps": 3},
    {"action": "view", "preset": "top"}, {"action": "frames", "count": 2}])");
  ASSERT_TRUE(parse_script(ok));
  EXPECT_EQ(parse_script(Json::parse(R"([{"action": "fly"}])")).error().field, "script[0].action");
  EXPECT_EQ(parse_script(Json::parse(R"([{"action": "play", "steps": 1}, {"action": "drag", "point": 9, "to": [0,0,0]}])")).error().message(),
            "script[1].point: must be from 1 to 5, got 9");
  EXPECT_EQ(parse_script(Json::parse(R"([{"action": "drag", "point": 2}])")).error().message(),
            "script[0]: needs exactly one of \"to\" (a point) or \"by\" (a displacement)");
  EXPECT_EQ(parse_script(Json::parse(R"({"action": "play"})")).error().field, "script");
  EXPECT_EQ(parse_script(Json::parse(R"([{"action": "play", "steps": 1, "speed": 2}])")).error().field, "script[0].speed");
}

TEST(Script, ActionsRunOnTheModel) {
  Studio s = make_studio(preset("three_obstacles"));
  const std::vector<ScriptAction> a = parse_script(Json::parse(R"([{"action": "add_obstacle", "center": [0.2, 0.3, 0.3], "radius": 0.04, "influence": 0.04},
    {"action": "resize_obstacle", "index": 3, "radius": 0.05}, {"action": "delete_obstacle", "index": 0}, {"action": "play", "steps": 5},
    {"action": "move_obstacle", "index": 7, "to": [0, 0, 0]}])")).value();
  std::string msg;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) {
    EXPECT_TRUE(apply_model_action(s, a[i], msg));
    EXPECT_EQ(msg, "");
  }
  EXPECT_EQ(s.doc.scene.obstacles.size(), 3u);
  EXPECT_EQ(s.doc.scene.obstacles[2].radius, 0.05);
  EXPECT_EQ(s.run.planner.step, 5);
  apply_model_action(s, a.back(), msg);
  EXPECT_EQ(msg, "move_obstacle: no obstacle 7 (the scene has 3)");
}

TEST(StudioModel, StateJsonCarriesTheContract) {
  const Studio s = make_studio(preset("finger_two"));
  const OrderedJson j = state_json(s);
  for (const char* k : {"length", "prescribed_length", "control_points", "gl_polygon", "energy", "tip", "planner", "pressures", "warnings", "scene"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["control_points"].size(), 8u);
  EXPECT_NEAR(j["length"].get<double>(), j["prescribed_length"].get<double>(), 1e-12);
  EXPECT_TRUE(all_finite(j));
  // the scene in the state reads back as the same scene (actuator included)
  const Scene back = scene_from_json(Json::parse(j["scene"].dump())).value();
  EXPECT_EQ(dump_pretty(scene_to_json(back)), dump_pretty(scene_to_json(s.doc.scene)));
  ASSERT_TRUE(back.actuator);
  EXPECT_EQ(back.actuator->segments.size(), 2u);
}

TEST(StudioUi, PlotCsvHasAHeaderAndOneRowPerSample) {
  Studio s = make_studio(preset("three_obstacles"));
  for (int k = 0; k < 4; ++k) planner_step(s);
  const std::string arc = plot_csv(s, "arc");
  EXPECT_EQ(arc.substr(0, arc.find('\n')), "s_m,kappa_per_m,tau_per_m");
  EXPECT_EQ(std::count(arc.begin(), arc.end(), '\n'), 130);
  const std::string cp = plot_csv(s, "control_points");
  EXPECT_EQ(std::count(cp.begin(), cp.end(), '\n'), 5);
  const std::string pr = plot_csv(s, "pressures");
  EXPECT_EQ(pr.substr(0, pr.find('\n')), "t_s,p1_Pa,p2_Pa,p3_Pa,p4_Pa,p5_Pa,p6_Pa");
}

// ---- the Gripper window's envelope (the model; no window) -----------------------------------------

// The 45 mm preset with a short regulation and no push (each cap's grasp ~0.5 s), the sweep two
// diameters at its depth and rim.
GraspModel short_grasp() {
  GraspModel m;
  EXPECT_EQ(grasp_open(m, std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grasps/cap45_sphere.json"), "");
  m.opened.control.duration = 4.0;
  m.opened.push.reset();
  m.opened.load_directions = 2;
  m.envelope.spec.diameters = {0.038, 0.050, 2};
  m.envelope.spec.depths = {0.032, 0.032, 1};
  m.envelope.spec.rims = {130.0, 130.0, 1};
  m.envelope.spec.shapes = {gripper::CapShape::sphere};
  m.envelope.spec.push = 0.0;
  return m;
}

// No NaN, no infinity and no null anywhere under j.
bool clean(const OrderedJson& j) {
  if (j.is_null()) return false;
  if (j.is_number()) return std::isfinite(j.get<double>());
  for (const OrderedJson& x : j) if ((x.is_structured() || x.is_number() || x.is_null()) && !clean(x)) return false;
  return true;
}

// The Gripper window's frame shows each finger's set point at the clock: during the approach the hold's
// (start_grasp's, run here on its own), after it the sample's at the clock (they differ between fingers,
// and they ramp: 1 s and 6 s in differ); with control.setpoints "equal", force_setpoint for every finger.
TEST(GripperWindow, TheFrameShowsEachFingersSetPointAtTheClock) {
  GraspModel m;
  ASSERT_EQ(grasp_open(m, std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grasps/cap45_sphere.json"), "");
  const gripper::GraspSim hold = *gripper::start_grasp(m.opened);
  const double ramp = gripper::kSetpointSpeed * m.opened.control.force_setpoint * m.opened.control.dt;
  grasp_seek(m, 0.5 * m.approach_time());
  GraspFrame fr = grasp_frame(m);
  ASSERT_TRUE(fr.approaching);
  ASSERT_EQ(fr.setpoint.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(fr.setpoint[i], hold.state[i].setpoint, ramp * (1 + 1e-9));  // at most one step's ramp from the hold's
  std::vector<std::vector<double>> seen;
  for (double t : {1.0, 6.0}) {
    grasp_seek(m, m.approach_time() + t);
    fr = grasp_frame(m);
    ASSERT_FALSE(fr.approaching);
    const std::size_t n = static_cast<std::size_t>(std::lround(fr.t_regulation / m.sim.scene.control.dt));
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(fr.setpoint[i], m.sim.result.samples[n].fingers[i].setpoint) << t;
    EXPECT_GT(std::abs(fr.setpoint[0] - fr.setpoint[1]), 0.05 * m.opened.control.force_setpoint);
    seen.push_back(fr.setpoint);
  }
  EXPECT_NE(seen[0], seen[1]);
  gripper::GraspScene equal = m.opened;
  equal.control.equal_setpoints = true;
  ASSERT_EQ(grasp_start(m, equal), "");
  grasp_seek(m, m.approach_time() + 6.0);
  for (double s : grasp_frame(m).setpoint) EXPECT_EQ(s, equal.control.force_setpoint);
}

// The sweep around a scene's cap: 5 diameters by 3 depths at its rim angle and shape, its push.
TEST(GripperEnvelope, TheDefaultSweepIsASmallGridAroundTheCap) {
  GraspModel m;
  ASSERT_EQ(grasp_open(m, std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grasps/cap45_sphere.json"), "");
  const gripper::EnvelopeSpec& e = m.envelope.spec;
  EXPECT_EQ(e.diameters.count, 5);
  EXPECT_NEAR(e.diameters.from, 0.035, 1e-12);
  EXPECT_NEAR(e.diameters.to, 0.055, 1e-12);
  EXPECT_EQ(e.depths.count, 3);
  EXPECT_NEAR(e.depths.from, 0.030, 1e-12);
  EXPECT_EQ(e.rims.count, 1);
  EXPECT_NEAR(e.rims.from, 130.0, 1e-9);
  EXPECT_EQ(e.shapes, std::vector<gripper::CapShape>{gripper::CapShape::sphere});
  EXPECT_NEAR(e.push, 1.0, 1e-12);  // the scene's push: 1 N along -x, from 180 deg
  EXPECT_NEAR(e.push_direction, 180.0, 1e-9);
  EXPECT_EQ(envelope_check(e), "");
  EXPECT_EQ(envelope_marker(e, m.sim.scene.cap), std::optional<std::size_t>(7));  // the middle cell (45 mm, 32 mm)
  EXPECT_TRUE(m.envelope.caps.empty());
  EXPECT_EQ(envelope_state_json(m)["state"], "none");
}

// Every cell of a computed sweep holds the row envelope_row gives for its cap (whatever the threads'
// timing), the state carries it without a NaN, and clicking a cell opens exactly its cap: the restarted
// grasp reaches that cell's verdict, and the map is kept.
TEST(GripperEnvelope, ComputedCellsAreTheirRowsAndAClickOpensTheCap) {
  GraspModel m = short_grasp();
  ASSERT_EQ(envelope_start(m, 2), "");
  EXPECT_TRUE(m.envelope.running());
  EXPECT_EQ(m.envelope.caps.size(), 2u);
  envelope_wait(m);
  EXPECT_FALSE(m.envelope.running());
  EXPECT_FALSE(m.envelope.job);
  ASSERT_EQ(m.envelope.done_count(), 2u);
  const std::vector<gripper::EnvelopeCap> caps = gripper::envelope_caps(m.envelope.computed, m.opened.cap);
  ASSERT_EQ(caps.size(), 2u);
  for (std::size_t k = 0; k < caps.size(); ++k) {
    const gripper::EnvelopeRow direct = gripper::envelope_row(m.opened, m.envelope.computed, caps[k]);
    const gripper::EnvelopeRow& got = m.envelope.rows[k];
    EXPECT_EQ(got.cap.cap.diameter, caps[k].cap.diameter) << k;
    EXPECT_EQ(got.holds, direct.holds) << k;
    EXPECT_EQ(got.refused, direct.refused) << k;
    EXPECT_EQ(got.causes, direct.causes) << k;
    EXPECT_EQ(got.messages, direct.messages) << k;
    EXPECT_EQ(got.worst_shape, direct.worst_shape) << k;
    EXPECT_EQ(got.worst_force, direct.worst_force) << k;
    ASSERT_EQ(got.rated_load.size(), direct.rated_load.size()) << k;
    for (std::size_t d = 0; d < got.rated_load.size(); ++d) EXPECT_EQ(got.rated_load[d].load, direct.rated_load[d].load) << k;
    EXPECT_EQ(envelope_verdict(m.envelope, k), direct.holds ? "holds" : direct.causes.at(0)) << k;
  }
  OrderedJson st = grasp_state_json(m);
  const OrderedJson& e = st["envelope"];
  EXPECT_EQ(e["state"], "done");
  EXPECT_EQ(e["done"], 2);
  ASSERT_EQ(e["cells"].size(), 2u);
  EXPECT_EQ(e["cells"][1]["index"], OrderedJson::array({0, 1, 0, 0}));
  EXPECT_EQ(e["cells"][1]["verdict"], envelope_verdict(m.envelope, 1));
  EXPECT_EQ(e["current"], 1);  // 45 mm: nearer 50 than 38
  EXPECT_TRUE(clean(e)) << e.dump();
  // the click
  ASSERT_EQ(envelope_open_cell(m, 0), "");
  EXPECT_EQ(m.sim.scene.cap.diameter, caps[0].cap.diameter);
  EXPECT_EQ(m.sim.scene.cap.depth, caps[0].cap.depth);
  EXPECT_EQ(m.sim.scene.cap.rim_angle, caps[0].cap.rim_angle);
  EXPECT_EQ(m.sim.scene.cap.shape, caps[0].cap.shape);
  EXPECT_EQ(m.opened.cap.diameter, caps[0].cap.diameter);
  EXPECT_EQ(m.time, 0.0);
  EXPECT_TRUE(m.playing);
  EXPECT_EQ(m.envelope.done_count(), 2u);  // the map stays
  EXPECT_EQ(grasp_state_json(m)["envelope"]["current"], 0);
  EXPECT_EQ(grasp_state_json(m)["cap"]["diameter"], 0.038);
  grasp_seek(m, 1e9);  // the whole run: the cell's verdict
  EXPECT_EQ(m.sim.result.holds, m.envelope.rows[0].holds);
  EXPECT_EQ(m.sim.result.causes, m.envelope.rows[0].causes);
  EXPECT_NE(envelope_open_cell(m, 2), "");
}

// Cancel: the cell in flight lands, the others stay pending, the workers stop; nothing NaN in the
// state. The worker is held after its first row until the cancel is in, so the count is exact.
TEST(GripperEnvelope, CancelStopsTheWorkersAndLeavesTheRestPending) {
  GraspModel m = short_grasp();
  m.envelope.spec.diameters = {0.040, 0.050, 3};
  std::promise<void> landed, cancelled;
  std::shared_future<void> go = cancelled.get_future().share();
  std::atomic<int> rows{0};
  ASSERT_EQ(envelope_start(m, 1, [&](std::size_t) {
              if (rows++ == 0) landed.set_value(), go.wait();
            }),
            "");
  landed.get_future().wait();
  envelope_cancel(m);
  EXPECT_FALSE(m.envelope.running());
  cancelled.set_value();
  envelope_wait(m);
  EXPECT_EQ(rows.load(), 1);
  EXPECT_EQ(m.envelope.done_count(), 1u);
  EXPECT_TRUE(m.envelope.cancelled);
  EXPECT_FALSE(m.envelope.job);
  EXPECT_NE(envelope_verdict(m.envelope, 0), "pending");
  EXPECT_EQ(envelope_verdict(m.envelope, 1), "pending");
  EXPECT_EQ(envelope_verdict(m.envelope, 2), "pending");
  const OrderedJson e = envelope_state_json(m);
  EXPECT_EQ(e["state"], "cancelled");
  EXPECT_EQ(e["cells"][2]["verdict"], "pending");
  EXPECT_TRUE(clean(e)) << e.dump();
  // opening another scene drops the envelope
  ASSERT_EQ(grasp_open(m, std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grasps/cap60_sphere.json"), "");
  EXPECT_TRUE(m.envelope.caps.empty());
  EXPECT_NEAR(m.envelope.spec.diameters.from, 0.050, 1e-12);
}

// The marker: the cell nearest the cap, within half a step of the grid; its shape among the sweep's.
TEST(GripperEnvelope, TheMarkerPicksTheNearestCell) {
  gripper::EnvelopeSpec e;
  e.diameters = {0.035, 0.055, 5};  // 5 mm steps
  e.depths = {0.030, 0.034, 3};     // 2 mm
  e.rims = {120.0, 140.0, 3};       // 10 deg
  e.shapes = {gripper::CapShape::sphere, gripper::CapShape::ellipsoid};
  const auto cap = [](gripper::CapShape s, double d, double z, double rim) {
    gripper::CapSpec c;
    c.shape = s, c.diameter = d, c.depth = z, c.rim_angle = rim * kRodPi / 180.0;
    return c;
  };
  const std::vector<gripper::EnvelopeCap> caps = gripper::envelope_caps(e, gripper::CapSpec{});
  const auto at = [&](std::optional<std::size_t> k) { return k ? caps[*k] : gripper::EnvelopeCap{}; };
  const gripper::EnvelopeCap a = at(envelope_marker(e, cap(gripper::CapShape::sphere, 0.0464, 0.0329, 131)));
  EXPECT_EQ(a.cap.diameter, 0.045);
  EXPECT_NEAR(a.cap.depth, 0.032, 1e-15);
  EXPECT_NEAR(a.cap.rim_angle * 180 / kRodPi, 130.0, 1e-9);
  EXPECT_EQ(a.cap.shape, gripper::CapShape::sphere);
  EXPECT_EQ(envelope_marker(e, cap(gripper::CapShape::sphere, 0.0464, 0.0329, 131)), std::optional<std::size_t>(((0 * 5 + 2) * 3 + 1) * 3 + 1));
  const gripper::EnvelopeCap b = at(envelope_marker(e, cap(gripper::CapShape::ellipsoid, 0.0574, 0.0291, 144)));  // just inside every edge
  EXPECT_EQ(b.cap.shape, gripper::CapShape::ellipsoid);
  EXPECT_EQ(b.cap.diameter, 0.055);
  EXPECT_EQ(b.cap.depth, 0.030);
  EXPECT_EQ(b.rim, 2);
  EXPECT_FALSE(envelope_marker(e, cap(gripper::CapShape::sphere, 0.0576, 0.032, 130)));  // past half a step
  EXPECT_FALSE(envelope_marker(e, cap(gripper::CapShape::sphere, 0.045, 0.0288, 130 + 16)));
  EXPECT_FALSE(envelope_marker(e, cap(gripper::CapShape::contour, 0.045, 0.032, 130)));
  e.shapes = {gripper::CapShape::sphere};
  EXPECT_FALSE(envelope_marker(e, cap(gripper::CapShape::ellipsoid, 0.045, 0.032, 130)));
  e.rims = {130.0, 130.0, 1};  // a one-value axis: within 2.5 deg (1 mm for lengths)
  EXPECT_TRUE(envelope_marker(e, cap(gripper::CapShape::sphere, 0.045, 0.032, 132)));
  EXPECT_FALSE(envelope_marker(e, cap(gripper::CapShape::sphere, 0.045, 0.032, 133)));
  // the cell of a map, and back
  for (int map = 0; map < envelope_map_count(e); ++map)
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_EQ(envelope_map_of(e, envelope_cell(e, map, i, j)), map);
}

// The script's envelope request: its sweep (mm, deg) read over the window's, refusals naming the field.
TEST(GripperEnvelope, ScriptRequestsParseAndRefuse) {
  const auto parse = [](const std::string& text) { return parse_script(Json::parse(text)); };
  const auto ok = parse(R"([{"action": "grasp", "request": "envelope", "sweep": {"diameters": [40, 50, 2], "depths": 32, "rims": 130,
    "shapes": ["sphere", "ellipsoid"], "push": 0.5, "push_direction": 90}, "wait": true},
    {"action": "grasp", "request": "open_cell", "cell": [1, 1, 0, 0]}, {"action": "grasp", "request": "cancel_envelope"}])");
  ASSERT_TRUE(ok) << ok.error().message();
  EXPECT_TRUE((*ok)[0].wait);
  EXPECT_EQ((*ok)[1].cell, (std::vector<int>{1, 1, 0, 0}));
  const gripper::EnvelopeSpec e = envelope_spec_from_json((*ok)[0].sweep, gripper::EnvelopeSpec{}, "sweep").value();
  EXPECT_EQ(e.diameters.from, 0.040);
  EXPECT_EQ(e.diameters.count, 2);
  EXPECT_EQ(e.depths.count, 1);
  EXPECT_EQ(e.depths.from, 0.032);
  EXPECT_EQ(e.shapes.size(), 2u);
  EXPECT_EQ(e.push, 0.5);
  for (const auto& [text, want] : std::vector<std::pair<std::string, std::string>>{
           {R"({"diameters": [50, 40, 2]})", "script[0].sweep: "},
           {R"({"diameters": [40, 50, 2.5]})", "script[0].sweep.diameters"},
           {R"({"rims": [60, 130, 2]})", "rim angles must lie within"},
           {R"({"shapes": ["cube"]})", "script[0].sweep.shapes"},
           {R"({"width": 3})", "script[0].sweep.width"}}) {
    const auto r = parse(R"([{"action": "grasp", "request": "envelope", "sweep": )" + text + "}]");
    ASSERT_FALSE(r) << text;
    EXPECT_NE(r.error().message().find(want), std::string::npos) << r.error().message();
  }
  const auto cell = parse(R"([{"action": "grasp", "request": "open_cell", "cell": [0, 1]}])");
  ASSERT_FALSE(cell);
  EXPECT_NE(cell.error().message().find("script[0].cell"), std::string::npos) << cell.error().message();
}

// ------------------------------------------------------------ the run's timeline (issue 21) ----------

// phstudio plan's loop (app/cli.cpp run_plan) in process: its steps, the state after each, its JSON Lines
// (less planning_time, the wall clock) and its CSV, written by the same functions the CLI calls.
struct CliRun {
  std::vector<PlanStep> steps;
  std::vector<PlannerState> after;
  std::string jsonl, csv;
};
CliRun cli_plan(const Scene& sc) {
  CliRun r;
  PlannerState st = initial_state(sc);
  r.csv = plan_csv_header();
  do {
    r.steps.push_back(plan_step(sc, st));
    r.after.push_back(st);
    r.jsonl += plan_step_to_json(r.steps.back()).dump() + "\n";
    r.csv += plan_step_csv_row(r.steps.back());
  } while (!plan_done(sc, st, sc.planner.max_steps));
  r.jsonl += plan_summary_to_json(summarize(sc, st, r.steps.back())).dump() + "\n";
  return r;
}

void expect_same_state(const PlannerState& a, const PlannerState& b, const std::string& where) {
  EXPECT_EQ(a.step, b.step) << where;
  EXPECT_EQ(a.base, b.base) << where;
  EXPECT_EQ(a.heading, b.heading) << where;
  ASSERT_EQ(a.rom.septic.has_value(), b.rom.septic.has_value()) << where;
  if (a.rom.septic)
    for (std::size_t i = 0; i < a.rom.septic->size(); ++i) {
      const Quat &p = (*a.rom.septic)[i], &q = (*b.rom.septic)[i];
      EXPECT_TRUE(p.w == q.w && p.x == q.x && p.y == q.y && p.z == q.z) << where << " A_" << i;
    }
  EXPECT_EQ(a.rom.kind, b.rom.kind) << where;
  EXPECT_EQ(a.rom.steps_since_exact_try, b.rom.steps_since_exact_try) << where;
  EXPECT_EQ(a.rom_curvature_violations, b.rom_curvature_violations) << where;
  EXPECT_EQ(a.best_error, b.best_error) << where;
  EXPECT_EQ(a.best_step, b.best_step) << where;
  EXPECT_EQ(std::tie(a.reached, a.stalled, a.collided, a.collided_step, a.collided_obstacle, a.within_since, a.last_progress, a.route_step),
            std::tie(b.reached, b.stalled, b.collided, b.collided_step, b.collided_obstacle, b.within_since, b.last_progress, b.route_step)) << where;
  EXPECT_EQ(a.route.points, b.route.points) << where;
  EXPECT_EQ(a.route.found, b.route.found) << where;
  EXPECT_EQ(a.best_remaining, b.best_remaining) << where;
  EXPECT_EQ(a.min_clearance, b.min_clearance) << where;
  EXPECT_EQ(a.delta_max, b.delta_max) << where;
}

// The studio's state as --dump-state gives it, less what differs between a scrubbed studio and one
// stepped to the same step (its log, undo depth and the timeline's own figures).
std::string shown_state(const Studio& s) {
  OrderedJson j = state_json(s);
  for (const char* k : {"log", "status_message", "undo_depth"}) j.erase(k);
  for (const char* k : {"playhead", "timeline_steps", "timeline_bytes", "timeline_full", "playing"}) j["planner"].erase(k);
  return j.dump();
}

Scene short_run(const std::string& name, int steps) {
  Scene sc = preset(name);
  sc.planner.max_steps = steps;
  return sc;
}

// Scrubbing to step k shows exactly what phstudio plan reports for step k: the reported step (its JSON
// line, byte for byte), its backbone, the planner's state after it, and every derived figure a studio
// stepped k + 1 times from the start shows (the dumped state, byte for byte: doubles round-trip). Ten
// steps drawn with a seed, the first and the last, scrubbed to in a shuffled order, on two presets (a
// still scene and moving obstacles, whose figures depend on the time).
TEST(Timeline, ScrubbingReproducesThePlanAtThatStepBitForBit) {
  for (const std::string name : {"three_obstacles", "moving_obstacle"}) {
    const Scene sc = short_run(name, 120);
    const CliRun cli = cli_plan(sc);
    const int n = static_cast<int>(cli.steps.size());
    Studio s = make_studio(sc);
    for (int k = 0; k < n; ++k) planner_step(s);
    ASSERT_EQ(timeline_size(s), n) << name;
    std::mt19937 rng(21);
    std::vector<int> ks = {0, n - 1};
    for (int i = 0; i < 10; ++i) ks.push_back(std::uniform_int_distribution<int>(0, n - 1)(rng));
    std::sort(ks.begin(), ks.end());
    ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
    std::map<int, std::string> stepped;  // a studio stepped k + 1 times, never scrubbed
    Studio ref = make_studio(sc);
    for (int k : ks) {
      while (ref.run.planner.step < k + 1) planner_step(ref);
      stepped[k] = shown_state(ref);
    }
    std::shuffle(ks.begin(), ks.end(), rng);
    for (int k : ks) {
      const std::string where = name + " step " + std::to_string(k);
      scrub_to(s, k);
      EXPECT_EQ(s.run.playhead, k) << where;
      ASSERT_TRUE(s.run.last) << where;
      EXPECT_EQ(plan_step_to_json(*s.run.last).dump(), plan_step_to_json(cli.steps[k]).dump()) << where;
      EXPECT_EQ(s.run.last->backbone.points, cli.steps[k].backbone.points) << where;
      EXPECT_EQ(s.run.last->backbone.sigma, cli.steps[k].backbone.sigma) << where;
      expect_same_state(s.run.planner, cli.after[k], where);
      EXPECT_EQ(s.derived.control_points, cli.steps[k].control_points) << where;
      EXPECT_EQ(shown_state(s), stepped[k]) << where;
    }
    // the start (-1) is the scene's start, as Reset leaves it, with the timeline kept
    scrub_to(s, -5);
    EXPECT_EQ(s.run.playhead, -1);
    EXPECT_EQ(shown_state(s), shown_state(make_studio(sc)));
    EXPECT_EQ(timeline_size(s), n);
    // playing on from a scrubbed step replays the timeline (no new steps) until its end
    scrub_to(s, n - 3);
    planner_step(s);
    EXPECT_EQ(s.run.playhead, n - 2);
    EXPECT_EQ(timeline_size(s), n);
    EXPECT_EQ(plan_step_to_json(*s.run.last).dump(), plan_step_to_json(cli.steps[n - 2]).dump());
    planner_step_back(s), planner_step_back(s);
    EXPECT_EQ(s.run.playhead, n - 4);
  }
}

// An edit of the scene at a scrubbed time drops the steps after it: the run goes on from there in the
// edited scene (the next step is plan_step of the edited scene from the state at the scrubbed step);
// undo gives back the whole run and its playhead, redo the edited one.
TEST(Timeline, AnEditAtAScrubbedTimeRestartsFromThereAndUndoRestoresTheRun) {
  const Scene sc = short_run("three_obstacles", 60);
  Studio s = make_studio(sc);
  for (int k = 0; k < 60; ++k) planner_step(s);
  const std::string whole = run_log_jsonl(s);
  scrub_to(s, 20);
  begin_edit(s);
  Obstacle o = s.doc.scene.obstacles[0];
  o.center += Vec3(0.0, 0.05, 0.0);
  set_obstacle(s, 0, o);
  EXPECT_EQ(timeline_size(s), 21);
  EXPECT_EQ(s.run.playhead, 20);
  planner_step(s);
  ASSERT_EQ(timeline_size(s), 22);
  const CliRun cli = cli_plan(sc);
  PlannerState st = cli.after[20];
  st.route_step = -1;  // the scene changed: the guide searches again
  const PlanStep next = plan_step(s.doc.scene, st);
  EXPECT_EQ(plan_step_to_json(*s.run.last).dump(), plan_step_to_json(next).dump());
  EXPECT_NE(plan_step_to_json(next).dump(), plan_step_to_json(cli.steps[21]).dump());  // the edit matters
  const std::string edited = run_log_jsonl(s);
  undo(s);
  EXPECT_EQ(timeline_size(s), 60);
  EXPECT_EQ(s.run.playhead, 20);
  EXPECT_EQ(s.doc.scene.obstacles[0].center, sc.obstacles[0].center);
  EXPECT_EQ(run_log_jsonl(s), whole);  // the shared timeline was never written through
  expect_same_state(s.run.planner, cli.after[20], "undone");
  redo(s);
  EXPECT_EQ(timeline_size(s), 22);
  EXPECT_EQ(run_log_jsonl(s), edited);
  // a drag of the arm is no scene edit: the steps after it stay
  scrub_to(s, 5);
  begin_edit(s);
  drag_point(s, 3, s.doc.shape.polygon[3] + Vec3(0, 0.01, 0), DragKind::inextensible);
  EXPECT_EQ(timeline_size(s), 22);
}

// Undo costs the timeline no copy (issue 21 review): 50 edits during a run, each followed by a step,
// leave one Timeline object shared by the run and every undo entry (the steps appended in place, each
// entry seeing its prefix); each undo gives back its run bit for bit (phstudio plan's log of that many
// steps, the planner's state after the last). A new step after an undo to an earlier prefix (the run
// diverges) makes a new timeline from the prefix; the entries' timeline is untouched and redo gives it back.
TEST(Timeline, UndoEntriesShareOneAppendOnlyTimeline) {
  const Scene sc = short_run("three_obstacles", 60);
  const CliRun cli = cli_plan(sc);
  ASSERT_GE(cli.steps.size(), 52u);
  Studio s = make_studio(sc);
  planner_step(s);
  const Timeline* const one = s.run.timeline.get();
  std::vector<std::string> logs;  // the run's log when each entry was taken
  for (int k = 0; k < 50; ++k) {
    logs.push_back(run_log_jsonl(s));
    begin_edit(s);
    drag_point(s, 3, s.doc.shape.polygon[3] + Vec3(0, 0.002, 0), DragKind::inextensible);  // no scene edit: the run goes on
    planner_step(s);
  }
  ASSERT_EQ(timeline_size(s), 51);
  EXPECT_EQ(s.run.timeline.get(), one);  // appended in place: never copied
  EXPECT_EQ(s.run.timeline.use_count(), 51);  // the run and the 50 entries
  for (const Snapshot& x : s.history.undo) EXPECT_EQ(x.timeline.get(), one);
  EXPECT_EQ(s.run.timeline_bytes, s.run.timeline->bytes);
  const std::string whole = run_log_jsonl(s);
  for (int k = 49; k >= 0; --k) {
    undo(s);
    ASSERT_EQ(timeline_size(s), k + 1) << k;
    EXPECT_EQ(run_log_jsonl(s), logs[k]) << k;
    expect_same_state(s.run.planner, cli.after[k], "undo " + std::to_string(k));
    EXPECT_EQ(s.run.timeline.get(), one);
  }
  EXPECT_EQ(one->steps.size(), 51u);  // the timeline holds the whole run still
  // diverging: a new step from the 1-step prefix makes a new timeline (redo's entries keep the old)
  planner_step(s);
  EXPECT_NE(s.run.timeline.get(), one);
  EXPECT_EQ(timeline_size(s), 2);
  EXPECT_EQ(s.run.timeline->steps.size(), 2u);
  EXPECT_EQ(plan_step_to_json(s.run.timeline->steps[1]).dump(), plan_step_to_json(cli.steps[1]).dump());
  EXPECT_EQ(one->steps.size(), 51u);
  for (int k = 0; k < 50; ++k) redo(s);
  EXPECT_EQ(s.run.timeline.get(), one);
  EXPECT_EQ(run_log_jsonl(s), whole);
  expect_same_state(s.run.planner, cli.after[50], "redone");
}

// A Scene panel edit at a scrubbed time (issue 21 review): an actuator-only edit (E, p_max: not the
// planner's) keeps the whole timeline and the playhead, the pressures shown the new actuator's; a planner
// field (k_att) drops the steps after the playhead (the run goes on from there); L or the base's start
// (the arm at t = 0) restarts the run from t = 0. Undo gives each run back.
TEST(Timeline, APanelEditAtAScrubbedTimeKeepsCutsOrRestartsTheRun) {
  const Scene sc = short_run("three_obstacles", 40);
  ASSERT_TRUE(sc.actuator.has_value());
  Studio s = make_studio(sc);
  for (int k = 0; k < 40; ++k) planner_step(s);
  ASSERT_EQ(timeline_size(s), 40);
  scrub_to(s, 20);
  const std::string whole = run_log_jsonl(s);
  const int route = s.run.planner.route_step;
  ASSERT_TRUE(s.derived.pressures.has_value());
  const std::vector<double> p0 = s.derived.pressures->segments[0].pressures;
  Scene a = s.doc.scene;
  a.actuator->segments[0].E *= 2.0, a.actuator->segments[0].pressure_max *= 1.5;
  begin_edit(s);
  ASSERT_FALSE(set_scene(s, a).has_value());
  EXPECT_EQ(timeline_size(s), 40);  // kept
  EXPECT_EQ(s.run.playhead, 20);
  EXPECT_EQ(s.run.planner.route_step, route);
  EXPECT_EQ(run_log_jsonl(s), whole);
  ASSERT_TRUE(s.derived.pressures.has_value());
  EXPECT_NE(s.derived.pressures->segments[0].pressures, p0);  // the new actuator's
  Scene k = s.doc.scene;
  k.planner.k_att *= 1.5;
  begin_edit(s);
  ASSERT_FALSE(set_scene(s, k).has_value());
  EXPECT_EQ(timeline_size(s), 21);  // cut after the playhead
  EXPECT_EQ(s.run.playhead, 20);
  Scene l = s.doc.scene;
  l.robot.base_point += Vec3(0.01, 0.0, 0.0);  // (L must stay the actuator's segments' sum: the same path)
  begin_edit(s);
  ASSERT_FALSE(set_scene(s, l).has_value());
  EXPECT_EQ(timeline_size(s), 0);  // restarted from t = 0
  EXPECT_EQ(s.run.playhead, -1);
  undo(s), undo(s);
  EXPECT_EQ(timeline_size(s), 40);
  EXPECT_EQ(s.run.playhead, 20);
  EXPECT_EQ(run_log_jsonl(s), whole);
  undo(s);
  EXPECT_EQ(s.doc.scene.actuator->segments[0].E, sc.actuator->segments[0].E);
  EXPECT_EQ(run_log_jsonl(s), whole);
}

// The scrubber's label tells the start (no step, playhead -1) from step 0, both at t = 0 (issue 21
// review), and every step of a run from every other.
TEST(Timeline, TheScrubberLabelsTheStartAndEveryStepApart) {
  Studio s = make_studio(short_run("one_obstacle", 30));
  for (int k = 0; k < 30; ++k) planner_step(s);
  ASSERT_EQ(timeline_size(s), 30);
  std::set<std::string> labels;
  for (int k = -1; k < 30; ++k) {
    scrub_to(s, k);
    ASSERT_EQ(s.run.playhead, k);
    labels.insert(timeline_label(s));
  }
  EXPECT_EQ(labels.size(), 31u);
  scrub_to(s, -1);
  EXPECT_EQ(timeline_label(s), "start (no step), t = 0.00 s");
  scrub_to(s, 0);
  EXPECT_EQ(timeline_label(s), "step 1 of 30, t = 0.00 s");
  scrub_to(s, 29);
  EXPECT_EQ(timeline_label(s), "step 30 of 30, t = 1.45 s");
}

// The timeline's bytes are what its steps hold; at the cap the run stops with a message, one step
// short of it it does not; Reset and an edit that drops steps lift it.
TEST(Timeline, TheCapStopsTheRunWithAMessage) {
  const Scene sc = short_run("three_obstacles", 200);
  Studio s = make_studio(sc);
  for (int k = 0; k < 10; ++k) planner_step(s);
  std::size_t sum = 0;
  for (int i = 0; i < 10; ++i) sum += timeline_step_bytes(s.run.timeline->steps[i], s.run.timeline->after[i], s.run.timeline->samples[i]);
  EXPECT_EQ(s.run.timeline->bytes, sum);
  EXPECT_TRUE(s.run.timeline->steps[3].backbone.points.empty());  // not kept: recomputed when scrubbed to
  const std::size_t per_step = sum / 10;
  std::printf("[ measured ] timeline: %zu bytes a step; an hour at dt = %.2f s (%d steps): %.1f MiB\n", per_step, sc.planner.dt,
              static_cast<int>(std::lround(3600 / sc.planner.dt)), per_step * 3600 / sc.planner.dt / (1 << 20));
  EXPECT_LT(per_step * 3600 / sc.planner.dt, double(kTimelineCapBytes));  // an hour fits under the cap
  for (const std::string name : {"one_obstacle", "moving_obstacle", "concave_trap"}) {  // the routes differ: the bytes too
    Studio p = make_studio(short_run(name, 100));
    p.run.playing = true;
    while (p.run.playing) planner_step(p);
    const double b = double(p.run.timeline->bytes) / timeline_size(p);
    std::printf("[ measured ] %s: %.0f bytes a step over %d steps; an hour at dt = %.2f s: %.1f MiB\n", name.c_str(), b, timeline_size(p),
                p.doc.scene.planner.dt, b * 3600 / p.doc.scene.planner.dt / (1 << 20));
    EXPECT_LT(b * 3600 / p.doc.scene.planner.dt, double(kTimelineCapBytes)) << name;
  }
  Studio c = make_studio(sc);
  c.run.cap_bytes = s.run.timeline->bytes;  // full exactly at the 10th step
  c.run.playing = true;
  for (int k = 0; k < 9; ++k) planner_step(c);
  EXPECT_FALSE(c.run.full);
  EXPECT_TRUE(c.run.playing);
  planner_step(c);
  EXPECT_TRUE(c.run.full);
  EXPECT_FALSE(c.run.playing);
  ASSERT_NE(status_message(c), nullptr);
  EXPECT_NE(status_message(c)->text.find("the timeline is full (10 steps"), std::string::npos) << status_message(c)->text;
  planner_step(c);
  EXPECT_EQ(timeline_size(c), 10);  // no step past the cap
  scrub_to(c, 4);
  begin_edit(c);
  set_target(c, c.doc.scene.target.point + Vec3(0.01, 0, 0));
  EXPECT_FALSE(c.run.full);
  EXPECT_EQ(timeline_size(c), 5);
  planner_reset(c);
  EXPECT_EQ(timeline_size(c), 0);
  EXPECT_EQ(c.run.playhead, -1);
}

// The playback step function: over 5 s of wall time in frames of 8 to 40 ms (seeded), the simulated
// time advanced is the speed's share of it within one dt (the carried remainder), at every speed;
// dropping the remainder instead would lose up to a frame's share a frame (shown to fail the bound);
// a hitch counts kMaxFrameWall at most; max asks the caller to fill its budget.
TEST(Playback, StepsFollowWallTimeAtEverySpeedWithinOneDt) {
  const double dt = 0.05;
  for (double speed : kPlaybackSpeeds) {
    if (speed == kSpeedMax) continue;
    for (unsigned seed : {1u, 2u, 3u}) {
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> frame(0.008, 0.040);
      double wall = 0.0, carry = 0.0, lossy_carry = 0.0;
      long steps = 0, lossy = 0;
      std::vector<int> trace;
      while (wall < 5.0) {
        const double w = std::min(frame(rng), 5.0 - wall);
        wall += w;
        const int k = playback_steps(w, speed, dt, carry);
        ASSERT_GE(carry, 0.0);
        ASSERT_LT(carry, dt);
        steps += k, trace.push_back(k);
        lossy_carry = 0.0;
        lossy += playback_steps(w, speed, dt, lossy_carry);
      }
      EXPECT_NEAR(steps * dt + carry, speed * 5.0, 1e-9) << speed;  // nothing lost, nothing made up
      EXPECT_LE(std::abs(steps * dt - speed * 5.0), dt) << speed << " seed " << seed;
      if (speed <= 1.0) {
        EXPECT_GT(std::abs(lossy * dt - speed * 5.0), dt) << speed;  // without the carry: off by more
      }
      std::mt19937 again(seed);  // deterministic: the same frames, the same steps
      std::uniform_real_distribution<double> frame2(0.008, 0.040);
      double w2 = 0.0, c2 = 0.0;
      std::vector<int> trace2;
      while (w2 < 5.0) {
        const double w = std::min(frame2(again), 5.0 - w2);
        w2 += w;
        trace2.push_back(playback_steps(w, speed, dt, c2));
      }
      EXPECT_EQ(trace, trace2);
    }
  }
  double carry = 0.0, dropped = -1.0;
  EXPECT_EQ(playback_steps(2.0, 1.0, dt, carry, &dropped), 5);  // a 2 s hitch: 0.25 s counted
  EXPECT_DOUBLE_EQ(dropped, 1.75);                              // the rest dropped, and reported
  carry = 0.0;
  EXPECT_EQ(playback_steps(0.4, 2.0, dt, carry, &dropped), 10);  // 2x: 0.5 s owed, 0.3 s dropped
  EXPECT_NEAR(dropped, 0.3, 1e-15);
  EXPECT_EQ(playback_steps(kMaxFrameWall, 1.0, dt, carry, &dropped), 5);  // at the bound: nothing dropped
  EXPECT_EQ(dropped, 0.0);
  carry = 0.0;
  EXPECT_EQ(playback_steps(0.016, kSpeedMax, dt, carry), -1);
  carry = 0.0;
  EXPECT_EQ(playback_steps(std::nan(""), 1.0, dt, carry), 0);
  EXPECT_EQ(playback_steps(-1.0, 1.0, dt, carry), 0);
  EXPECT_EQ(carry, 0.0);
  RealTimeMeter m;
  m.add(0.3, 0.3);
  EXPECT_EQ(m.factor, -1.0);  // under half a second: no figure yet
  m.add(0.2, 0.2);
  EXPECT_DOUBLE_EQ(m.factor, 1.0);
  m.add(0.5, 0.25);
  EXPECT_DOUBLE_EQ(m.factor, 0.5);
  // the dumped state has the factor only once there is one (no -1 sentinel, no null)
  Studio shown = make_studio(preset("three_obstacles"));
  EXPECT_FALSE(state_json(shown)["planner"]["playback"].contains("real_time_factor"));
  shown.run.meter = m;
  EXPECT_DOUBLE_EQ(state_json(shown)["planner"]["playback"]["real_time_factor"].get<double>(), 0.5);
  // the accounting: owed = sim + dropped + carry (drop_carry moves the carry into dropped)
  ph::ui::Run r;
  r.carry = 0.03;
  drop_carry(r);
  EXPECT_EQ(r.carry, 0.0);
  EXPECT_EQ(r.meter.total_dropped, 0.03);
  r.meter.add(0.1, 0.05, 0.1, 0.05);
  EXPECT_DOUBLE_EQ(r.meter.total_owed, 0.1);
  EXPECT_DOUBLE_EQ(r.meter.total_dropped, 0.08);
}

// A frame of playback accounts for all the time it owes (issue 21 review), deterministically: frames of
// seeded wall times (8-40 ms, every 17th a 0.3 s hitch) with a budget of 3 steps a frame on every 5th,
// a pause, a speed change and the run's end: after every frame owed = sim + dropped + carry (round-off),
// and a controlled frame drops exactly its hitch and the steps its budget did not hold.
TEST(Playback, AFrameAccountsForTheTimeItDoesNotSimulate) {
  Studio s = make_studio(short_run("concave_trap", 120));
  const double dt = s.doc.scene.planner.dt;
  s.run.speed = 1.0, s.run.playing = true;
  int budget = 0;  // steps a frame's budget holds (0: no limit)
  int in_frame = 0;
  const std::function<bool()> over = [&] { return budget > 0 && ++in_frame >= budget; };
  const auto frame = [&](double wall) {
    in_frame = 0;
    playback_frame(s, wall, over);
  };
  const auto identity = [&](const std::string& where) {
    const RealTimeMeter& m = s.run.meter;
    EXPECT_NEAR(m.total_sim + m.total_dropped + s.run.carry, m.total_owed, 1e-9) << where;
    EXPECT_NEAR(m.total_sim, (s.run.playhead + 1) * dt, 1e-9) << where;
  };
  // a controlled frame: 0.3 s at 1x is 0.25 s counted (5 steps), a budget of 2: 0.05 + 3 dt dropped
  budget = 2;
  frame(0.3);
  EXPECT_EQ(s.run.playhead, 1);
  EXPECT_NEAR(s.run.meter.total_dropped, 0.05 + 3 * dt, 1e-12);
  EXPECT_EQ(s.run.carry, 0.0);
  identity("controlled");
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> wall(0.008, 0.040);
  int frames = 0;
  double dropped_before = s.run.meter.total_dropped;
  bool dropped_by_budget = false;
  while ((s.run.playing || frames == 40) && frames < 20000) {  // (paused in frame 40 only)
    ++frames;
    budget = frames % 5 == 0 ? 3 : 0;
    if (frames == 40) s.run.playing = false;  // a pause of one frame: its carry is dropped
    if (frames == 41) s.run.playing = true;
    if (frames == 60) s.run.speed = 2.0, drop_carry(s.run);
    frame(frames % 17 == 0 ? 0.3 : wall(rng));
    if (budget > 0 && s.run.meter.total_dropped > dropped_before + 1e-12) dropped_by_budget = true;
    dropped_before = s.run.meter.total_dropped;
    identity("frame " + std::to_string(frames));
  }
  EXPECT_FALSE(s.run.playing);  // the run ended (120 steps: max_steps)
  EXPECT_EQ(timeline_size(s), 120);
  EXPECT_GT(frames, 60);  // the pause and the speed change happened during the run
  EXPECT_TRUE(dropped_by_budget);
  frame(0.016);  // a frame after the end: the carry left is dropped
  EXPECT_EQ(s.run.carry, 0.0);
  identity("after the end");
  // max without a clock: one step a frame, nothing owed or dropped
  Studio m = make_studio(short_run("three_obstacles", 10));
  m.run.speed = kSpeedMax, m.run.playing = true;
  playback_frame(m, 0.016, nullptr);
  EXPECT_EQ(m.run.playhead, 0);
  EXPECT_EQ(m.run.meter.total_owed, 0.0);
  EXPECT_EQ(m.run.meter.total_dropped, 0.0);
}

// The trail's points are the plan's base and tip at every step up to the one shown, its colour the
// tip error's; the ghost arms are the arm at t = 0, N, 2N, ... (their ends the curve's end points);
// the geometry draws exactly those lines; a long run is strided to kTrailMaxPoints, ending at the step shown.
TEST(Trail, PointsAreThePlansBaseAndTip) {
  const Scene sc = short_run("three_obstacles", 80);
  const CliRun cli = cli_plan(sc);
  Studio s = make_studio(sc);
  EXPECT_TRUE(build_trail(s, 1.0).base.empty());
  for (int k = 0; k < 80; ++k) planner_step(s);
  for (int shown : {79, 30}) {
    scrub_to(s, shown);
    const Trail tr = build_trail(s, 1.0);
    ASSERT_EQ(tr.base.size(), static_cast<std::size_t>(shown + 1));
    for (int i = 0; i <= shown; ++i) {
      EXPECT_EQ(tr.steps[i], i);
      EXPECT_EQ(tr.base[i], cli.steps[i].base) << i;
      EXPECT_EQ(tr.tip[i], cli.steps[i].tip) << i;
      EXPECT_EQ(tr.tip_error[i], cli.steps[i].tip_error) << i;
    }
    ASSERT_EQ(tr.ghosts.size(), static_cast<std::size_t>(shown / 20 + 1));  // every 1 s = 20 steps of 0.05 s
    for (std::size_t g = 0; g < tr.ghosts.size(); ++g) {
      EXPECT_EQ(tr.ghosts[g].front(), cli.steps[20 * g].control_points.front());
      EXPECT_EQ(tr.ghosts[g].back(), cli.steps[20 * g].control_points.back());
    }
    ViewState v;
    v.overlays.trail = v.overlays.ghost_arms = false;
    const std::size_t without = build_geometry(s, v).scene_lines.size();
    v.overlays.trail = true;
    const std::vector<Vertex> with = build_geometry(s, v).scene_lines;
    ASSERT_EQ(with.size(), without + 4 * shown);  // base and tip: a segment (2 vertices) between each two points
    v.overlays.ghost_arms = true;
    EXPECT_EQ(build_geometry(s, v).scene_lines.size(), without + 4 * shown + tr.ghosts.size() * 2 * 64);
    // the trail's vertices are its points (as floats), in order; the tip's segment coloured by its end's error
    int found = 0;
    for (std::size_t i = 0; i + 1 < with.size(); i += 2)
      if (with[i].p[0] == float(tr.tip[shown - 1].x()) && with[i].p[1] == float(tr.tip[shown - 1].y()) && with[i + 1].p[0] == float(tr.tip[shown].x())) {
        const std::array<float, 4> c = tip_error_color(tr.tip_error[shown], sc.planner.tolerance);
        EXPECT_EQ(std::vector<float>(with[i].c, with[i].c + 4), std::vector<float>(c.begin(), c.end()));
        ++found;
      }
    EXPECT_EQ(found, 1);
  }
  // the colour map's stops, on both sides of each
  const double tol = sc.planner.tolerance;
  EXPECT_EQ(tip_error_color(tol, tol), tip_error_color(0.5 * tol, tol));     // green at and within the tolerance
  EXPECT_NE(tip_error_color(1.1 * tol, tol), tip_error_color(tol, tol));
  EXPECT_EQ(tip_error_color(100 * tol, tol), tip_error_color(1000 * tol, tol));  // red from 100 x
  EXPECT_NE(tip_error_color(90 * tol, tol), tip_error_color(100 * tol, tol));
  const std::array<float, 4> yellow = tip_error_color(10 * tol, tol);
  EXPECT_NEAR(yellow[0], 0.95f, 1e-6);
  EXPECT_NEAR(yellow[1], 0.90f, 1e-6);
  // a long timeline (steps made up: the stride is the trail's own arithmetic)
  Studio l = make_studio(sc);
  Timeline& t = *l.run.timeline;
  for (int i = 0; i <= 10000; ++i) {
    PlanStep p;
    p.base = Vec3(i, 0, 0), p.tip = Vec3(i, 1, 0);
    p.control_points.assign(8, Vec3(i, 0, 0));
    t.steps.push_back(p), t.after.emplace_back(), t.samples.emplace_back();
  }
  l.run.timeline_steps = t.steps.size();
  l.run.playhead = 10000;
  const Trail tr = build_trail(l, 0.0);
  EXPECT_LE(tr.steps.size(), static_cast<std::size_t>(kTrailMaxPoints) + 1);
  EXPECT_GE(tr.steps.size(), static_cast<std::size_t>(kTrailMaxPoints) / 2);
  EXPECT_EQ(tr.steps.front(), 0);
  EXPECT_EQ(tr.steps.back(), 10000);
  EXPECT_EQ(tr.base.back(), Vec3(10000, 0, 0));
  EXPECT_TRUE(tr.ghosts.empty());
  // the ghost arms are at most kTrailMaxGhosts: every 1 s (20 steps) while that fits, the spacing raised
  // to ceil((shown + 1) / 200) steps past it (both sides of the bound: 200 ghosts at step 3980, not 201 at 4000)
  ASSERT_EQ(sc.planner.dt, 0.05);
  const auto ghosts = [&](int shown) {
    l.run.playhead = shown;
    return build_trail(l, 1.0);
  };
  const Trail at = ghosts(3980), past = ghosts(4000), far = ghosts(10000);
  EXPECT_EQ(at.ghosts.size(), 200u);
  EXPECT_EQ(at.ghost_steps[1], 20);
  EXPECT_EQ(past.ghost_steps[1], 21);  // ceil(4001 / 200)
  EXPECT_EQ(past.ghosts.size(), 191u);  // floor(4000 / 21) + 1
  EXPECT_EQ(far.ghost_steps[1], 51);   // ceil(10001 / 200)
  EXPECT_EQ(far.ghosts.size(), 197u);
  EXPECT_EQ(far.ghosts[1].front(), Vec3(51, 0, 0));  // the arm at that step
  for (const Trail* x : {&at, &past, &far}) EXPECT_LE(x->ghosts.size(), static_cast<std::size_t>(kTrailMaxGhosts));
}

// The run's logs are phstudio plan's: its JSON Lines (planning_time aside: the studio times no run)
// and its CSV, byte for byte, for the whole timeline whatever step is shown. (The real executables
// are compared in tests/test_studio_window.cpp, StudioHeadless.ExportedRunLogsAreThePlanCommands.)
TEST(Timeline, ExportedLogsAreThePlanCommandsOutput) {
  for (const std::string name : {"three_obstacles", "moving_obstacle"}) {
    const Scene sc = short_run(name, 90);
    const CliRun cli = cli_plan(sc);
    Studio s = make_studio(sc);
    EXPECT_EQ(run_log_jsonl(s), "");
    EXPECT_EQ(run_log_csv(s), plan_csv_header());
    s.run.playing = true;
    while (s.run.playing) planner_step(s);
    scrub_to(s, 17);
    EXPECT_EQ(run_log_jsonl(s), cli.jsonl) << name;
    EXPECT_EQ(run_log_csv(s), cli.csv) << name;
    const std::string header = plan_csv_header();
    for (const char* unit : {"t_s,", "base_x_m,", "heading_rad,", "cp7_z_m,", "tip_error_m,", "min_clearance_m,", "rom_max_curvature_per_m,", "base_speed_m_per_s,"})
      EXPECT_NE(header.find(unit), std::string::npos) << unit;
  }
}

// Opening another scene starts a new run; undo gives back the scene left with its whole timeline and
// the step it showed (the snapshot shares the timeline, no copy).
TEST(Timeline, UndoPastAnOpenedSceneGivesItsRunBack) {
  StudioApp app;
  app.studio = make_studio(short_run("three_obstacles", 200));
  for (int k = 0; k < 30; ++k) planner_step(app.studio);
  scrub_to(app.studio, 10);
  const std::string log = run_log_jsonl(app.studio), shown = shown_state(app.studio);
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/one_obstacle.json");
  std::stringstream text;
  text << f.rdbuf();
  bool loaded = false;
  load_scene_text(app, text.str(), "one_obstacle.json", &loaded);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(timeline_size(app.studio), 0);
  EXPECT_EQ(app.studio.run.playhead, -1);
  undo(app.studio);
  EXPECT_EQ(timeline_size(app.studio), 30);
  EXPECT_EQ(app.studio.run.playhead, 10);
  EXPECT_EQ(run_log_jsonl(app.studio), log);
  EXPECT_EQ(shown_state(app.studio), shown);
}

// The script's timeline actions: scrub by time or step, step_back, speed, export_logs, the trail
// overlays; refusals name the field.
TEST(Script, TimelineActionsParseRunAndRefuse) {
  const Json ok = Json::parse(R"([{"action": "play", "steps": 30}, {"action": "scrub", "time": 0.52}, {"action": "step_back"},
      {"action": "speed", "value": 0.25}, {"action": "speed", "value": "max"}, {"action": "scrub", "step": 3},
      {"action": "overlay", "name": "ghost_arms", "on": true, "every": 0.5}, {"action": "export_logs", "file": "x.jsonl"}])");
  Result<std::vector<ScriptAction>> a = parse_script(ok);
  ASSERT_TRUE(a) << a.error().message();
  Studio s = make_studio(preset("three_obstacles"));
  std::string m;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(apply_model_action(s, (*a)[i], m)) << m;
  EXPECT_EQ(s.run.playhead, 9);  // t = 0.52 s is step 10 (0.50 s nearer than 0.55 s), then one back
  EXPECT_TRUE(apply_model_action(s, (*a)[3], m));
  EXPECT_EQ(s.run.speed, 0.25);
  EXPECT_TRUE(apply_model_action(s, (*a)[4], m));
  EXPECT_EQ(s.run.speed, kSpeedMax);
  EXPECT_TRUE(apply_model_action(s, (*a)[5], m));
  EXPECT_EQ(s.run.playhead, 3);
  EXPECT_EQ(state_json(s)["planner"]["speed"], "max");
  EXPECT_FALSE(apply_model_action(s, (*a)[6], m));  // the view's: the app applies them
  EXPECT_FALSE(apply_model_action(s, (*a)[7], m));
  EXPECT_EQ((*a)[6].every, 0.5);
  Studio empty = make_studio(preset("three_obstacles"));
  EXPECT_TRUE(apply_model_action(empty, (*a)[1], m));
  EXPECT_EQ(m, "scrub: the run has no steps yet (play first)");
  const auto refused = [](const char* text) { return parse_script(Json::parse(text)).error().field; };
  EXPECT_EQ(refused(R"([{"action": "scrub"}])"), "script[0]");
  EXPECT_EQ(refused(R"([{"action": "scrub", "time": 1, "step": 2}])"), "script[0]");
  EXPECT_EQ(refused(R"([{"action": "scrub", "time": -1}])"), "script[0].time");
  EXPECT_EQ(refused(R"([{"action": "scrub", "step": 1.5}])"), "script[0].step");
  EXPECT_EQ(refused(R"([{"action": "speed", "value": 3}])"), "script[0].value");
  EXPECT_EQ(refused(R"([{"action": "speed", "value": 0}])"), "script[0].value");
  EXPECT_EQ(refused(R"([{"action": "export_logs", "file": "x.txt"}])"), "script[0].file");
  EXPECT_EQ(refused(R"([{"action": "overlay", "name": "trail", "on": true, "every": 1}])"), "script[0].every");
  EXPECT_EQ(refused(R"([{"action": "overlay", "name": "ghost_arms", "on": true, "every": 0}])"), "script[0].every");
}

// ---- drags that follow the hand (issue 20) -----------------------------------------------------------

// The issue's drag, `phstudio cbha_table.json --script [{"action":"drag","point":1,"by":[-0.02,0,0.01],
// "steps":20}]` (the script's steps through drag_point): it stays on its branch. Continuity, derived:
// along a continuous path the energy and the largest curvature are Lipschitz in the drag's fraction, so
// the same drag in 200 steps has steps about 10 times smaller than in 20; a branch jump is a step of
// finite size whatever the step count (the issue's was 9.4 -> 800), so the largest step would not
// shrink. Bound: the largest 200-step change at most half the largest 20-step change (10x smaller steps,
// the slope allowed to vary 5x within a coarse step: the largest curvature is a maximum over the arc,
// whose slope jumps where two peaks trade places, 2.9x measured here). And the two paths end on the same
// shape to 2 % of the move: the minimum-norm path depends on the step size only to first order in it,
// while another branch is a finite distance away.
TEST(StudioDrag, TheCbhaTableDragStaysOnItsBranch) {
  const auto run = [](int steps, std::vector<double>& E, std::vector<double>& K) {
    Studio s = make_studio(preset("cbha_table"));
    E = {s.derived.energy}, K = {s.derived.max_kappa};
    const Vec3 from = s.doc.shape.polygon[1], by(-0.02, 0.0, 0.01);
    begin_edit(s);
    for (int i = 1; i <= steps; ++i) {
      EXPECT_EQ(drag_point(s, 1, from + (double(i) / steps) * by, DragKind::inextensible), "");
      E.push_back(s.derived.energy), K.push_back(s.derived.max_kappa);
      EXPECT_NEAR(s.derived.length, 0.33, 1e-12);
    }
    return s;
  };
  std::vector<double> e20, k20, e200, k200;
  const Studio a = run(20, e20, k20), b = run(200, e200, k200);
  const auto max_step = [](const std::vector<double>& v) {
    double m = 0.0;
    for (std::size_t i = 1; i < v.size(); ++i) m = std::max(m, std::abs(v[i] - v[i - 1]));
    return m;
  };
  EXPECT_LE(max_step(e200), 0.5 * max_step(e20));
  EXPECT_LE(max_step(k200), 0.5 * max_step(k20));
  const std::vector<Vec3> pa = control_points(a.doc.shape.curve), pb = control_points(b.doc.shape.curve);
  double apart = 0.0;
  for (std::size_t i = 0; i < pa.size(); ++i) apart = std::max(apart, (pa[i] - pb[i]).norm());
  EXPECT_LT(apart, 0.02 * Vec3(-0.02, 0.0, 0.01).norm());
  // and it is the same branch of the polygon's septics it started on, at a sensible energy
  EXPECT_EQ(a.derived.branch, make_studio(preset("cbha_table")).derived.branch);
  EXPECT_LT(e20.back(), 2.0 * e20.front());
  // point 1 lies on the clamped base ray: the handle slides along it and says why it is off the cursor
  EXPECT_NE(a.drag_reason.find("base ray"), std::string::npos) << a.drag_reason;
  std::printf("cbha_table drag: E %.4g -> %.4g, max kappa %.4g -> %.4g 1/m, largest step E %.3g (20) %.3g (200), kappa %.3g %.3g; "
              "20 vs 200 steps end %.3g mm apart\n", e20.front(), e20.back(), k20.front(), k20.back(), max_step(e20), max_step(e200), max_step(k20),
              max_step(k200), apart * 1e3);
}

// Every GL point of every preset, dragged 40 px on screen along 4 seeded random directions in 10 moves of
// the cursor (the default camera: iso at 1280 x 800 with the side panels; the target as the window
// takes it, the view plane through the handle, or for a planar actuator the cursor ray's point in the
// bending plane): after each move the handle is within 3 px of the cursor, or the studio says why
// (drag_reason, drawn next to the handle). Never neither. The rate of handles under the cursor is printed.
TEST(StudioDrag, EveryHandleOfEveryPresetFollowsTheCursorOrSaysWhy) {
  std::mt19937_64 rng(2020);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * 3.14159265358979323846);
  int moves = 0, under = 0, explained = 0, unexplained = 0;
  std::map<std::string, int> reasons;
  for (const std::string& name : scene_presets()) {
    for (int k = 1; k <= 5; ++k) {
      for (int d = 0; d < 4; ++d) {
        StudioApp app;
        app.studio = make_studio(preset(name));
        lay_out(app, 1280, 800, true);
        set_view(app, PresetView::iso);
        Studio& s = app.studio;
        const Camera& cam = app.view.camera;
        const Vec2 vp(app.view.vw, app.view.vh);
        const double a = angle(rng);
        const Vec2 start = project(cam, s.doc.shape.polygon[k], vp).value(), dir(std::cos(a), std::sin(a));
        begin_edit(s);
        for (int i = 1; i <= 10; ++i) {
          const Vec2 cursor = start + 4.0 * i * dir;
          // as the window takes it: the bending plane's point when ahead and not grazing, else the view plane's
          Vec3 to = drag_target(cam, s.doc.shape.polygon[k], cursor, vp).value();
          if (s.derived.bending_plane)
            if (std::optional<Vec3> on = ray_plane_point(pixel_ray(cam, cursor, vp), s.doc.shape.polygon[0], *s.derived.bending_plane)) to = *on;
          ASSERT_EQ(drag_point(s, k, to, DragKind::inextensible), "");
          ++moves;
          const double px = (project(cam, s.doc.shape.polygon[k], vp).value() - cursor).norm();
          // an explanation is a stop (base ray, out of reach, cannot follow, cannot turn): "following: N mm
          // to go" is no reason for being off the cursor, it is still on its way
          const std::string why = s.drag_reason.substr(0, s.drag_reason.find_first_of("(:"));
          const bool stop = !s.drag_reason.empty() && s.drag_reason.rfind("following", 0) != 0;
          if (px <= 3.0) ++under;
          else if (stop) ++explained, ++reasons[why];
          else ++unexplained, ++reasons["(none) " + why], ADD_FAILURE() << name << " point " << k << " dir " << d << " move " << i << ": " << px << " px off, reason '" << s.drag_reason << "'";
          EXPECT_NEAR(s.derived.length, s.doc.scene.robot.length, 1e-9 * s.doc.scene.robot.length);
        }
      }
    }
  }
  std::printf("handles within 3 px of the cursor: %d of %d moves (%.1f %%); off and stopped with a reason: %d (%.1f %%); off, no stop: %d\n", under,
              moves, 100.0 * under / moves, explained, 100.0 * explained / moves, unexplained);
  for (const auto& [why, n] : reasons) std::printf("  %4d  %s\n", n, why.c_str());
  EXPECT_EQ(under + explained, moves);
  EXPECT_GT(under, 0.7 * moves);  // point 1 (on the base ray) explains itself: the rest follow
}

// A straight arm (a straight septic, the planner's first arm of a fixed base with its tip ahead) bends
// when any interior GL point 2..4 is dragged 5 % L sideways: the handle reaches the target, the length
// stays L, the curvature becomes nonzero, and no red stop.
TEST(StudioDrag, AStraightArmBendsAtEveryInteriorPoint) {
  Studio s0 = make_studio(preset("one_obstacle"));
  const double L = s0.doc.scene.robot.length;
  ShapeDragRequest straighten;  // the arm made straight along its base direction
  const Vec3 d = hodograph(s0.doc.shape.curve, 0.0).normalized();
  PhCurve c;
  c.origin = s0.doc.shape.curve.origin;
  for (int j = 0; j < 4; ++j) c.preimage.push_back(std::sqrt(L) * star_sqrt(d));
  s0.doc.shape = {c, gauss_lobatto_polygon(c, 5), false};
  update_derived(s0);
  ASSERT_LT(s0.derived.max_kappa, 1e-9);
  for (int k = 2; k <= 4; ++k) {
    Studio s = s0;
    const Vec3 side = d.unitOrthogonal();
    EXPECT_EQ(drag_point(s, k, s.doc.shape.polygon[k] + 0.05 * L * side, DragKind::inextensible), "");
    EXPECT_LT((s.doc.shape.polygon[k] - (s0.doc.shape.polygon[k] + 0.05 * L * side)).norm(), 1e-9 * L) << k << ": " << s.drag_reason;
    EXPECT_FALSE(s.at_boundary) << k;
    EXPECT_GT(s.derived.max_kappa, 0.1 / L) << k;
    EXPECT_NEAR(s.derived.length, L, 1e-12 * L) << k;
  }
}

// Planar actuators get planar curves: both fingers open on a curve in the bending plane (every control
// point in it to 1e-9 L, planar_curve) with zero torsion to round-off (the torsion of a curve in a plane
// is 0/0-free round-off: |tau| <= 1e-6 1/m against the 32 1/m of the spatial branch before), and they
// stay planar through drags (a target off the plane is projected onto it) and planner steps. The CBHA
// (three chambers) is not a planar actuator.
TEST(StudioDrag, PlanarFingersHavePlanarCurves) {
  for (const std::string name : {"finger_one", "finger_two"}) {
    Studio s = make_studio(preset(name));
    ASSERT_TRUE(s.derived.bending_plane) << name;
    const Vec3 n = *s.derived.bending_plane;
    const auto check = [&](const std::string& when) {
      EXPECT_TRUE(s.derived.planar_curve) << name << " " << when;
      EXPECT_LT(s.derived.max_torsion, 1e-6) << name << " " << when;
      for (const Vec3& p : s.derived.control_points) EXPECT_LT(std::abs((p - s.derived.control_points[0]).dot(n)), 1e-9 * s.doc.scene.robot.length) << name;
    };
    check("opened");
    EXPECT_EQ(drag_point(s, 3, s.doc.shape.polygon[3] + 0.05 * s.doc.scene.robot.length * (n + s.derived.tip_direction), DragKind::inextensible), "");
    check("dragged");
    EXPECT_EQ(turn_tip(s, s.derived.tip_direction + 0.2 * n.cross(s.derived.tip_direction)), "");
    check("tip turned");
    double worst = s.planar_fit_miss;
    for (int i = 0; i < 5; ++i) planner_step(s), worst = std::max(worst, s.planar_fit_miss);
    check("planned");
    // the shown arm is the planar fit of the planner's: it fits within its tolerance on these presets
    EXPECT_LE(worst, kPlanarFitTolerance * s.doc.scene.robot.length) << name;
    std::printf("%s: planar fit miss over 5 steps <= %.3g mm (tolerance %.3g mm)\n", name.c_str(), 1e3 * worst, 1e3 * kPlanarFitTolerance * s.doc.scene.robot.length);
    EXPECT_TRUE(state_json(s)["planar_curve"].get<bool>());
  }
  EXPECT_FALSE(make_studio(preset("cbha_table")).derived.bending_plane);
}

// A branch switch is explicit, reported and undoable: select_branch says from which to which, undo
// brings the curve back bit for bit, redo the switched one; a drag never changes the branch index.
TEST(StudioDrag, ABranchSwitchIsReportedAndUndoable) {
  Studio s = make_studio(preset("cbha_table"));
  ASSERT_GE(s.derived.branches.size(), 2u);
  const PhCurve before = s.doc.shape.curve;
  const int from = s.derived.branch, to = from == 0 ? 1 : 0;
  const std::string note = select_branch(s, to);
  EXPECT_EQ(s.derived.branch, to);
  // 1-based, as the Shape panel's "branch i+1" list
  EXPECT_EQ(note.rfind("branch switched " + std::to_string(from + 1) + " -> " + std::to_string(to + 1) + " of ", 0), 0u) << note;
  EXPECT_EQ(state_json(s)["branch_note"].get<std::string>(), note);
  const PhCurve switched = s.doc.shape.curve;
  undo(s);
  EXPECT_EQ(s.doc.shape.curve.preimage.size(), before.preimage.size());
  for (std::size_t j = 0; j < before.preimage.size(); ++j) EXPECT_EQ(norm(s.doc.shape.curve.preimage[j] - before.preimage[j]), 0.0);
  EXPECT_EQ(s.derived.branch, from);
  redo(s);
  for (std::size_t j = 0; j < switched.preimage.size(); ++j) EXPECT_EQ(norm(s.doc.shape.curve.preimage[j] - switched.preimage[j]), 0.0);
  EXPECT_EQ(select_branch(s, 99), "");  // not a branch: nothing happens
}

// The planar fit's miss is checked: a planner shape far out of the bending plane (finger_one with its
// target lifted 0.6 L off the plane: the planner's arm leans out, its projection is short of L) cannot be
// fitted within kPlanarFitTolerance L; the planner's shape is then kept (not planar) and one warning says
// by how much the fit missed. The in-plane preset fits (PlanarFingersHavePlanarCurves).
TEST(StudioDrag, APlanarFitThatMissesKeepsThePlannersShapeAndWarns) {
  Scene sc = preset("finger_one");
  const double L = sc.robot.length;
  Studio probe = make_studio(sc);
  ASSERT_TRUE(probe.derived.bending_plane);
  sc.target.point += 0.6 * L * *probe.derived.bending_plane;
  Studio s = make_studio(sc);
  double worst = s.planar_fit_miss;
  for (int i = 0; i < 40 && worst <= kPlanarFitTolerance * L; ++i) planner_step(s), worst = std::max(worst, s.planar_fit_miss);
  std::printf("finger_one, target 0.6 L off the plane: planar fit miss %.3g mm (tolerance %.3g mm)\n", 1e3 * worst, 1e3 * kPlanarFitTolerance * L);
  ASSERT_GT(worst, kPlanarFitTolerance * L) << "the case does not exercise a missing fit";
  EXPECT_GT(s.planar_fit_miss, kPlanarFitTolerance * L);
  EXPECT_FALSE(s.derived.planar_curve);  // the planner's own (spatial) shape is shown
  int warned = 0;
  for (const LogEntry& e : s.log.entries) warned += e.severity == Severity::warning && e.text.rfind("the planar fit of the planner's shape misses", 0) == 0;
  EXPECT_EQ(warned, 1);  // once, not every step
}

// A scripted branch switch is said in the message log (the dumped state's log), 1-based, not only kept
// in branch_note; it is not a script error (the message out-parameter stays empty).
TEST(StudioDrag, AScriptedBranchSwitchIsInTheMessageLog) {
  Studio s = make_studio(preset("cbha_table"));
  ASSERT_GE(s.derived.branches.size(), 2u);
  const int from = s.derived.branch, to = from == 0 ? 1 : 0;
  Result<std::vector<ScriptAction>> a = parse_script(Json::parse(R"([{"action": "select_branch", "index": )" + std::to_string(to) + "}]"));
  ASSERT_TRUE(a) << a.error().message();
  const std::size_t n0 = s.log.entries.size();
  std::string m;
  EXPECT_TRUE(apply_model_action(s, (*a)[0], m));
  EXPECT_EQ(m, "");
  EXPECT_EQ(s.derived.branch, to);
  ASSERT_GT(s.log.entries.size(), n0);
  const std::string said = s.log.entries.back().text;
  EXPECT_EQ(said, s.branch_note);
  EXPECT_EQ(said.rfind("branch switched " + std::to_string(from + 1) + " -> " + std::to_string(to + 1) + " of " + std::to_string(s.derived.branches.size()), 0), 0u) << said;
  EXPECT_EQ(s.log.entries.back().severity, Severity::info);
  const auto log = state_json(s)["log"];
  ASSERT_TRUE(log.is_array());
  EXPECT_EQ(log.back()["text"].get<std::string>(), said);
  int switches = 0;
  for (const LogEntry& e : s.log.entries) switches += e.text.rfind("branch switched", 0) == 0;
  EXPECT_EQ(switches, 1);
}

// In the app (--script, the web page) the switch is in the status bar too, and posted once: the frame's
// post_host_message does not log the status bar's text again.
TEST(StudioDrag, AnAppBranchSwitchIsInTheStatusBarOnce) {
  StudioApp app;
  app.studio = make_studio(preset("cbha_table"));
  ASSERT_GE(app.studio.derived.branches.size(), 2u);
  Result<std::vector<ScriptAction>> a = parse_script(Json::parse(R"([{"action": "select_branch", "index": 1}])"));
  ASSERT_TRUE(a) << a.error().message();
  std::string m;
  EXPECT_TRUE(apply_app_action(app, (*a)[0], m));
  EXPECT_EQ(m, "");
  EXPECT_EQ(app.host.message, app.studio.branch_note);
  EXPECT_EQ(app.host.message.rfind("branch switched ", 0), 0u) << app.host.message;
  post_host_message(app);
  int logged = 0;
  for (const LogEntry& e : app.studio.log.entries) logged += e.text == app.studio.branch_note;
  EXPECT_EQ(logged, 1);
}

// The tip direction handle turns the tip tangent with the tip held (the tip drag alone cannot), on a
// spatial preset; the handle sits 0.25 L ahead of the tip.
TEST(StudioDrag, TheTipDirectionHandleTurnsTheTip) {
  Studio s = make_studio(preset("one_obstacle"));
  const double L = s.doc.scene.robot.length;
  EXPECT_NEAR((tip_direction_handle(s) - s.derived.tip).norm(), 0.25 * L, 1e-12);
  const Vec3 tip = s.doc.shape.polygon[5], t0 = s.derived.tip_direction;
  const Vec3 D = Eigen::AngleAxisd(0.4, t0.unitOrthogonal()) * t0;
  EXPECT_EQ(turn_tip(s, D), "");
  EXPECT_LT((s.derived.tip_direction - D).norm(), 1e-6) << s.drag_reason;
  EXPECT_LT((s.doc.shape.polygon[5] - tip).norm(), 1e-9 * L) << s.drag_reason;
  EXPECT_NEAR(s.derived.length, L, 1e-12 * L);
  EXPECT_EQ(turn_tip(s, Vec3::Zero()), "the tip direction must be a finite nonzero vector");
  // the ring's drag, both sides of its dead zone (0.05 L): 0.049 L from the tip, across the tangent, is
  // ignored (no change); 0.051 L turns the tip toward it
  const Vec3 across = s.derived.tip_direction.unitOrthogonal();
  const PhCurve held = s.doc.shape.curve;
  EXPECT_EQ(turn_tip_toward(s, s.derived.tip + 0.049 * L * across), "");
  for (std::size_t j = 0; j < held.preimage.size(); ++j) EXPECT_EQ(norm(s.doc.shape.curve.preimage[j] - held.preimage[j]), 0.0);
  const Vec3 toward = s.derived.tip + 0.051 * L * (s.derived.tip_direction + across).normalized();
  EXPECT_EQ(turn_tip_toward(s, toward), "");
  EXPECT_LT((s.derived.tip_direction - (toward - s.doc.shape.polygon[5]).normalized()).norm(), 1e-6) << s.drag_reason;
}

// Overlapping handles are pickable: two GL points 1 px apart on screen are both candidates, the one
// nearer the camera first; a second click at the same spot picks the other, a third the first again; a
// click elsewhere starts over. A handle 20 px away is not a candidate at a 14 px radius, one at 13 px is.
TEST(StudioDrag, OverlappingHandlesCycleOnRepeatedClicks) {
  Camera c;
  c.target = Vec3::Zero(), c.distance = 1.0;
  const Vec2 vp(800, 600);
  const Vec3 towards = (eye(c) - c.target).normalized();
  // r_1 and r_2 on one line of sight (r_2 nearer the camera), r_3 13 px and r_4 20 px to the side
  const Vec2 centre = project(c, Vec3::Zero(), vp).value();
  const Ray side13 = pixel_ray(c, centre + Vec2(13, 0), vp), side20 = pixel_ray(c, centre + Vec2(20, 0), vp);
  const std::vector<Vec3> poly{Vec3(0, 0, -0.5), Vec3::Zero(), 0.1 * towards, side13.origin + 1.0 * side13.direction,
                               side20.origin + 1.0 * side20.direction, Vec3(0, 0, 0.5)};
  const std::vector<int> under = handles_under(c, poly, centre, vp, 14.0);
  ASSERT_EQ(under.size(), 3u);
  EXPECT_EQ(under[0], 2);  // nearer the camera, same pixel
  EXPECT_EQ(under[1], 1);
  EXPECT_EQ(under[2], 3);  // 13 px: inside the radius, after the coincident pair
  PickCycle cycle;
  EXPECT_EQ(pick_handle(cycle, under, centre), 2);
  EXPECT_EQ(pick_handle(cycle, under, centre + Vec2(1, 1)), 1);  // a repeated click (within 3 px)
  EXPECT_EQ(pick_handle(cycle, under, centre), 3);
  EXPECT_EQ(pick_handle(cycle, under, centre), 2);  // and round again
  EXPECT_EQ(pick_handle(cycle, under, centre + Vec2(5, 0)), 2);  // 5 px away: a new click, the first again
  EXPECT_FALSE(pick_handle(cycle, {}, centre));
}

// The issue's script, run through the script path (what --script does): the drag ends on the branch it
// started on with no error, at_boundary false, and the reason for point 1 in the state; turn_tip parses,
// runs and refuses a zero direction by name.
TEST(StudioDrag, TheIssuesScriptKeepsTheBranchAndTurnTipRuns) {
  Studio s = make_studio(preset("cbha_table"));
  const int branch = s.derived.branch;
  const double e0 = s.derived.energy;
  const auto actions = parse_script(Json::parse(R"([{"action":"drag","point":1,"by":[-0.02,0,0.01],"steps":20},
                                                    {"action":"turn_tip","direction":[0.2,0.1,1.0]}])")).value();
  std::string message;
  ASSERT_TRUE(apply_model_action(s, actions[0], message));
  EXPECT_EQ(message, "");
  EXPECT_EQ(s.derived.branch, branch);
  EXPECT_LT(std::abs(s.derived.energy - e0), 0.1 * e0);  // 2.750 -> 2.818 (the issue's jump was 9.4 -> 800)
  EXPECT_FALSE(state_json(s)["at_boundary"].get<bool>());
  EXPECT_NE(state_json(s)["drag_reason"].get<std::string>().find("base ray"), std::string::npos);
  const Vec3 tip = s.doc.shape.polygon[5];
  ASSERT_TRUE(apply_model_action(s, actions[1], message));
  EXPECT_EQ(message, "") << message;
  EXPECT_LT((s.derived.tip_direction - Vec3(0.2, 0.1, 1.0).normalized()).norm(), 1e-6) << s.drag_reason;
  EXPECT_LT((s.doc.shape.polygon[5] - tip).norm(), 1e-9 * 0.33);
  undo(s);  // one undo entry each
  EXPECT_LT((s.doc.shape.polygon[5] - tip).norm(), 1e-15);
  EXPECT_EQ(parse_script(Json::parse(R"([{"action":"turn_tip"}])")).error().message().substr(0, 9), "script[0]");
  const auto zero = parse_script(Json::parse(R"([{"action":"turn_tip","direction":[0,0,0]}])")).value();
  ASSERT_TRUE(apply_model_action(s, zero[0], message));
  EXPECT_EQ(message, "the tip direction must be a finite nonzero vector");
}

}  // namespace
}  // namespace ph::ui
