#pragma once
// The viewport's camera and the screen-space maths of picking and dragging (no GL): an orbit camera
// about a target, perspective or orthographic, in the studio's world frame (z up).
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/quaternion.hpp"

namespace ph::ui {

using Vec2 = Eigen::Vector2d;
using Mat4 = Eigen::Matrix4d;

// The ranges a camera may take (rad): the pitch stops short of the poles (the top view sits at
// kMaxPitch, the orbit clamps to [kMinPitch, kMaxPitch]), the vertical field of view is 0.01-3 rad
// (0.6-172 deg; the studio's is 0.7). ui/camera_json.hpp refuses a camera outside them.
constexpr double kMinPitch = -1.5707963267948966 + 1e-3, kMaxPitch = 1.5707963267948966 - 1e-6;
constexpr double kMinFov = 0.01, kMaxFov = 3.0;

struct Camera {
  Vec3 target = Vec3::Zero();  // the orbit centre
  double distance = 1.0;       // from the target (m)
  double yaw = -0.6;           // about +z (rad)
  double pitch = 0.45;         // above the ground plane (rad), in [kMinPitch, kMaxPitch]
  double fov_y = 0.7;          // perspective field of view (rad), in [kMinFov, kMaxFov]
  bool orthographic = false;   // the plane views
};

enum class PresetView { front, side, top, iso };
// A camera looking at `center` from a preset direction, far enough to see a sphere of `radius`.
Camera preset_camera(PresetView v, const Vec3& center, double radius);

Vec3 eye(const Camera& c);
Mat4 view_matrix(const Camera& c);
Mat4 projection_matrix(const Camera& c, double aspect, double near_plane = 0.01, double far_plane = 100.0);

struct Ray {
  Vec3 origin, direction;  // direction unit
};
// The ray through a pixel (x right, y down, origin at the viewport's top left).
Ray pixel_ray(const Camera& c, const Vec2& pixel, const Vec2& viewport);
// The pixel of a world point, and whether it lies in front of the camera.
std::optional<Vec2> project(const Camera& c, const Vec3& p, const Vec2& viewport);

// Picking: the index of the point whose projection is nearest the pixel, within `radius_px`.
std::optional<int> pick_point(const Camera& c, const std::vector<Vec3>& points, const Vec2& pixel, const Vec2& viewport, double radius_px);

// Dragging. The point under the cursor moves in the plane through `anchor` facing the camera; with an
// axis lock (0 = x, 1 = y, 2 = z) along that world axis through `anchor` instead (the point of the axis
// nearest the cursor's ray).
std::optional<Vec3> drag_target(const Camera& c, const Vec3& anchor, const Vec2& pixel, const Vec2& viewport, int axis_lock = -1);

// Where the ray meets the plane through `origin` with unit normal `normal` (a planar actuator's drag:
// the bending plane): origin + t d with t = (o - origin) . n / (d . n). None when the plane is behind
// the eye (t <= 0) or the ray grazes it, |d . n| <= min_cos (the point would run off to the horizon;
// 0.05 is a ray within 2.9 degrees of the plane): the caller falls back to drag_target.
std::optional<Vec3> ray_plane_point(const Ray& ray, const Vec3& origin, const Vec3& normal, double min_cos = 0.05);

// Mouse navigation.
void orbit(Camera& c, double dx_px, double dy_px);            // left-drag on empty space
void pan(Camera& c, double dx_px, double dy_px, double viewport_height_px);  // right / middle drag
void zoom(Camera& c, double wheel_steps);                      // mouse wheel (about the orbit centre)

// A press moves the camera only once the pointer has left a disc of this radius (display pixels)
// around the press point: a click or a tap never orbits.
constexpr double kDragDeadZonePx = 4.0;
// One wheel notch scales the distance by this factor (in: 0.88, out: 1/0.88); one wheel event (or one
// frame's wheel) counts as at most kMaxNotchesPerEvent notches, whatever the device reported.
constexpr double kZoomPerNotch = 0.88;
constexpr double kMaxNotchesPerEvent = 3.0;

// What zoom_at may not do: come nearer the orbit centre than min_distance, go beyond max_distance, or
// put the eye inside a solid (a sphere: centre, radius).
struct ZoomLimits {
  double min_distance = 1e-3, max_distance = 1e3;
  std::vector<std::pair<Vec3, double>> solids;
};
// The distance factor of `notches` wheel notches (> 0: towards the scene), clamped to
// +-kMaxNotchesPerEvent: kZoomPerNotch^notches.
double zoom_factor(double notches);
// Zooms towards the cursor: the point under `pixel` in the plane through the orbit centre facing the
// camera stays under the pixel, and the distance scales by zoom_factor(notches) within the limits. The
// eye never enters a solid (the step is shortened to stop outside it; from inside, only outwards).
// Returns the factor applied (1: none).
double zoom_at(Camera& c, double notches, const Vec2& pixel, const Vec2& viewport, const ZoomLimits& limits);

// ---- framing: a set of points -> a camera whose view they fill -------------------------------------
// The points' projections lie within the central (1 - margin) of the viewport on both axes, and on at
// least one axis their bounding box spans exactly that much: the tightest fit of the view frustum
// shrunk by the margin (perspective: the frustum's four side planes, each touching a point on the
// tight axis; orthographic: the box). Orientation (yaw, pitch), fov and projection are kept from
// `orientation`; the orbit centre becomes the point on the view axis at the depth of the points' box
// centre, at least min_distance from the eye (a closer fit backs off along the view axis, which only
// shrinks the picture). An empty set returns `orientation` unchanged.
Camera fit_points(const std::vector<Vec3>& points, const Camera& orientation, double aspect, double margin = 0.08, double min_distance = 1e-3);
// The camera that shows `points` (the arm, its target and the obstacles between them) with the arm as
// large as it can be: perspective, pitch 0.25-0.75 rad above the ground, the yaw searched every 5 deg,
// each candidate fitted with fit_points; the score is the projected length of the `arm` polyline. Of
// the candidates within 80 % of the best score, the one nearest the preferred yaw and pitch is taken
// (the studio prefers a three-quarter view from behind the base: the arm near, the target beyond).
Camera opening_camera(const std::vector<Vec3>& points, const std::vector<Vec3>& arm, double aspect, double margin = 0.08, double min_distance = 1e-3,
                      double preferred_yaw = -0.6, double preferred_pitch = 0.45);
// The on-screen length (pixels) of a polyline (points behind the eye count as 0 length).
double projected_length(const Camera& c, const std::vector<Vec3>& polyline, const Vec2& viewport);

}  // namespace ph::ui
