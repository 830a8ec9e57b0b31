#pragma once
// The viewport's camera and the screen-space maths of picking and dragging (no GL): an orbit camera
// about a target, perspective or orthographic, in the studio's world frame (z up).
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/quaternion.hpp"

namespace ph::ui {

using Vec2 = Eigen::Vector2d;
using Mat4 = Eigen::Matrix4d;

struct Camera {
  Vec3 target = Vec3::Zero();  // the orbit centre
  double distance = 1.0;       // from the target (m)
  double yaw = -0.6;           // about +z (rad)
  double pitch = 0.45;         // above the ground plane (rad), |pitch| < pi/2
  double fov_y = 0.7;          // perspective field of view (rad)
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

// Mouse navigation.
void orbit(Camera& c, double dx_px, double dy_px);            // left-drag on empty space
void pan(Camera& c, double dx_px, double dy_px, double viewport_height_px);  // right / middle drag
void zoom(Camera& c, double wheel_steps);                      // mouse wheel

}  // namespace ph::ui
