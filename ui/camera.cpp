#include "ui/camera.hpp"

#include <algorithm>
#include <cmath>

namespace ph::ui {

constexpr double kPi = 3.14159265358979323846;

Camera preset_camera(PresetView v, const Vec3& center, double radius) {
  Camera c;
  c.target = center;
  c.distance = std::max(radius, 1e-3) / std::tan(0.5 * c.fov_y) * 1.15;
  switch (v) {
    case PresetView::front: c.yaw = -kPi / 2, c.pitch = 0.0, c.orthographic = true; break;  // looking along +y
    case PresetView::side: c.yaw = 0.0, c.pitch = 0.0, c.orthographic = true; break;        // looking along -x
    case PresetView::top: c.yaw = -kPi / 2, c.pitch = kPi / 2 - 1e-6, c.orthographic = true; break;
    case PresetView::iso: c.yaw = -0.6, c.pitch = 0.45, c.orthographic = false; break;
  }
  return c;
}

Vec3 eye(const Camera& c) {
  const double cp = std::cos(c.pitch);
  return c.target + c.distance * Vec3(cp * std::cos(c.yaw), cp * std::sin(c.yaw), std::sin(c.pitch));
}

namespace {
// Camera basis: forward (eye -> target), right, up.
void basis(const Camera& c, Vec3& f, Vec3& r, Vec3& u) {
  f = (c.target - eye(c)).normalized();
  r = f.cross(Vec3::UnitZ());
  if (r.norm() < 1e-9) r = Vec3(-std::sin(c.yaw), std::cos(c.yaw), 0.0);  // straight down: yaw sets "right"
  r.normalize();
  u = r.cross(f);
}
double ortho_half_height(const Camera& c) { return c.distance * std::tan(0.5 * c.fov_y); }
}  // namespace

Mat4 view_matrix(const Camera& c) {
  Vec3 f, r, u;
  basis(c, f, r, u);
  const Vec3 e = eye(c);
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = r.transpose(), m(0, 3) = -r.dot(e);
  m.block<1, 3>(1, 0) = u.transpose(), m(1, 3) = -u.dot(e);
  m.block<1, 3>(2, 0) = -f.transpose(), m(2, 3) = f.dot(e);
  return m;
}

Mat4 projection_matrix(const Camera& c, double aspect, double n, double f) {
  Mat4 p = Mat4::Zero();
  if (c.orthographic) {
    const double h = ortho_half_height(c), w = h * aspect;
    p(0, 0) = 1.0 / w, p(1, 1) = 1.0 / h, p(2, 2) = -2.0 / (f - n), p(2, 3) = -(f + n) / (f - n), p(3, 3) = 1.0;
  } else {
    const double t = 1.0 / std::tan(0.5 * c.fov_y);
    p(0, 0) = t / aspect, p(1, 1) = t, p(2, 2) = -(f + n) / (f - n), p(2, 3) = -2.0 * f * n / (f - n), p(3, 2) = -1.0;
  }
  return p;
}

Ray pixel_ray(const Camera& c, const Vec2& px, const Vec2& vp) {
  Vec3 f, r, u;
  basis(c, f, r, u);
  const double ndc_x = 2.0 * px.x() / vp.x() - 1.0, ndc_y = 1.0 - 2.0 * px.y() / vp.y(), aspect = vp.x() / vp.y();
  if (c.orthographic) {
    const double h = ortho_half_height(c);
    return {eye(c) + r * (ndc_x * h * aspect) + u * (ndc_y * h), f};
  }
  const double t = std::tan(0.5 * c.fov_y);
  return {eye(c), (f + r * (ndc_x * t * aspect) + u * (ndc_y * t)).normalized()};
}

std::optional<Vec2> project(const Camera& c, const Vec3& p, const Vec2& vp) {
  const Eigen::Vector4d q = projection_matrix(c, vp.x() / vp.y()) * view_matrix(c) * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  if (!(q.w() > 1e-12)) return std::nullopt;
  return Vec2((q.x() / q.w() + 1.0) * 0.5 * vp.x(), (1.0 - q.y() / q.w()) * 0.5 * vp.y());
}

std::optional<int> pick_point(const Camera& c, const std::vector<Vec3>& points, const Vec2& px, const Vec2& vp, double radius_px) {
  std::optional<int> best;
  double best_d = radius_px;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::optional<Vec2> q = project(c, points[i], vp);
    if (!q) continue;
    const double d = (*q - px).norm();
    if (d <= best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

std::optional<Vec3> drag_target(const Camera& c, const Vec3& anchor, const Vec2& px, const Vec2& vp, int axis_lock) {
  const Ray ray = pixel_ray(c, px, vp);
  if (axis_lock >= 0 && axis_lock <= 2) {  // the point of the axis line nearest the ray
    const Vec3 a = Vec3::Unit(axis_lock), w = anchor - ray.origin;
    const double b = a.dot(ray.direction), d = a.dot(w), e = ray.direction.dot(w), den = 1.0 - b * b;
    if (den < 1e-9) return std::nullopt;  // looking along the axis
    return anchor + a * ((b * e - d) / den);
  }
  Vec3 f, r, u;
  basis(c, f, r, u);
  const double den = ray.direction.dot(f);
  if (std::abs(den) < 1e-12) return std::nullopt;
  const double t = (anchor - ray.origin).dot(f) / den;
  if (!(t > 0.0)) return std::nullopt;
  return ray.origin + t * ray.direction;
}

void orbit(Camera& c, double dx, double dy) {
  c.yaw -= 0.008 * dx;
  c.pitch = std::clamp(c.pitch + 0.008 * dy, -kPi / 2 + 1e-3, kPi / 2 - 1e-6);
  c.orthographic = false;
}

void pan(Camera& c, double dx, double dy, double h) {
  Vec3 f, r, u;
  basis(c, f, r, u);
  const double scale = 2.0 * c.distance * std::tan(0.5 * c.fov_y) / std::max(h, 1.0);
  c.target += (-dx * r + dy * u) * scale;
}

void zoom(Camera& c, double steps) { c.distance = std::clamp(c.distance * std::pow(0.88, steps), 1e-3, 1e3); }

}  // namespace ph::ui
