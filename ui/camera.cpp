#include "ui/camera.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace ph::ui {

constexpr double kPi = 3.14159265358979323846;

Camera preset_camera(PresetView v, const Vec3& center, double radius) {
  Camera c;
  c.target = center;
  c.distance = std::max(radius, 1e-3) / std::tan(0.5 * c.fov_y) * 1.15;
  switch (v) {
    case PresetView::front: c.yaw = -kPi / 2, c.pitch = 0.0, c.orthographic = true; break;  // looking along +y
    case PresetView::side: c.yaw = 0.0, c.pitch = 0.0, c.orthographic = true; break;        // looking along -x
    case PresetView::top: c.yaw = -kPi / 2, c.pitch = kMaxPitch, c.orthographic = true; break;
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
  if (c.orthographic) {  // the depth range is symmetric about the eye: a plane view clips nothing behind it
    const double h = ortho_half_height(c), w = h * aspect;
    n = -f;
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

std::optional<Vec3> ray_plane_point(const Ray& ray, const Vec3& origin, const Vec3& normal, double min_cos) {
  const double c = ray.direction.dot(normal);
  if (!(std::abs(c) > min_cos)) return std::nullopt;  // grazing (or NaN)
  const double t = (origin - ray.origin).dot(normal) / c;
  if (!(t > 0.0)) return std::nullopt;  // behind the eye
  return Vec3(ray.origin + t * ray.direction);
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
  c.pitch = std::clamp(c.pitch + 0.008 * dy, kMinPitch, kMaxPitch);
  c.orthographic = false;
}

void pan(Camera& c, double dx, double dy, double h) {
  Vec3 f, r, u;
  basis(c, f, r, u);
  const double scale = 2.0 * c.distance * std::tan(0.5 * c.fov_y) / std::max(h, 1.0);
  c.target += (-dx * r + dy * u) * scale;
}

void zoom(Camera& c, double steps) { c.distance = std::clamp(c.distance * zoom_factor(steps), 1e-3, 1e3); }

double zoom_factor(double notches) {
  if (!std::isfinite(notches)) return 1.0;
  return std::pow(kZoomPerNotch, std::clamp(notches, -kMaxNotchesPerEvent, kMaxNotchesPerEvent));
}

namespace {
bool inside_solid(const Vec3& p, const ZoomLimits& lim) {
  for (const auto& [centre, radius] : lim.solids)
    if ((p - centre).norm() < radius) return true;
  return false;
}
// The camera after scaling the distance by f about the point `fixed` (which keeps its pixel).
Camera dolly(const Camera& c, const Vec3& fixed, double f) {
  Camera out = c;
  out.distance = c.distance * f;
  out.target = fixed + (c.target - fixed) * f;  // eye' = fixed + f (eye - fixed): the same ray to `fixed`
  return out;
}
}  // namespace

double zoom_at(Camera& c, double notches, const Vec2& px, const Vec2& vp, const ZoomLimits& lim) {
  const double lo = std::max(lim.min_distance, 1e-9), hi = std::max(lim.max_distance, lo);
  const double want = std::clamp(c.distance * zoom_factor(notches), std::min(lo, c.distance), std::max(hi, c.distance));
  double f = want / c.distance;
  if (!(f > 0.0) || f == 1.0) return 1.0;
  Vec3 fixed = c.target;  // the cursor's point in the plane through the orbit centre facing the camera
  if (std::isfinite(px.x()) && std::isfinite(px.y()))
    if (std::optional<Vec3> q = drag_target(c, c.target, px, vp)) fixed = *q;
  const bool was_inside = inside_solid(eye(c), lim);
  if (was_inside && f < 1.0) return 1.0;  // from inside a solid, only outwards
  if (!was_inside && inside_solid(eye(dolly(c, fixed, f)), lim)) {
    double ok = 1.0, bad = f;  // the eye moves along a line: bisect the step to stop outside the solid
    for (int k = 0; k < 40; ++k) {
      const double mid = 0.5 * (ok + bad);
      (inside_solid(eye(dolly(c, fixed, mid)), lim) ? bad : ok) = mid;
    }
    f = ok;
  }
  if (f == 1.0) return 1.0;
  c = dolly(c, fixed, f);
  return f;
}

Camera fit_points(const std::vector<Vec3>& pts, const Camera& orientation, double aspect, double margin, double min_distance) {
  Camera c = orientation;
  if (pts.empty()) return c;
  aspect = std::max(aspect, 1e-3);
  margin = std::clamp(margin, 0.0, 0.9);
  min_distance = std::max(min_distance, 1e-9);
  Vec3 f, r, u;
  basis(c, f, r, u);  // depends on yaw and pitch only
  const double t = std::tan(0.5 * c.fov_y);
  Eigen::AlignedBox3d box;  // in camera coordinates (right, up, forward)
  for (const Vec3& p : pts) box.extend(Vec3(r.dot(p), u.dot(p), f.dot(p)));
  const Vec3 mid = box.center();
  if (c.orthographic) {  // the box's half extents against the half view (h * aspect, h)
    const Vec3 half = 0.5 * box.sizes();
    const double h = std::max(half.x() / aspect, half.y()) / (1.0 - margin);
    c.distance = std::max(h / t, min_distance);
    c.target = r * mid.x() + u * mid.y() + f * mid.z();
    return c;
  }
  // Each point inside the shrunk frustum: |x - ex| <= tx (z - ez), |y - ey| <= ty (z - ez). The
  // tightest eye on one axis has both side planes through a point: ex - tx ez = max(x - tx z),
  // ex + tx ez = min(x + tx z); the eye takes the farther back of the two axes' depths.
  const double tx = t * aspect * (1.0 - margin), ty = t * (1.0 - margin);
  double A = -1e300, B = 1e300, C = -1e300, D = 1e300;
  for (const Vec3& p : pts) {
    const double x = r.dot(p), y = u.dot(p), z = f.dot(p);
    A = std::max(A, x - tx * z), B = std::min(B, x + tx * z), C = std::max(C, y - ty * z), D = std::min(D, y + ty * z);
  }
  const double ex = 0.5 * (A + B), ey = 0.5 * (C + D);
  double ez = std::min((B - A) / (2.0 * tx), (D - C) / (2.0 * ty));
  double d = mid.z() - ez;  // the orbit centre at the depth of the box's centre
  if (d < min_distance) ez -= min_distance - d, d = min_distance;
  const Vec3 e = r * ex + u * ey + f * ez;
  c.distance = d;
  c.target = e + d * f;
  return c;
}

double projected_length(const Camera& c, const std::vector<Vec3>& line, const Vec2& vp) {
  double len = 0.0;
  std::optional<Vec2> prev;
  for (const Vec3& p : line) {
    const std::optional<Vec2> q = project(c, p, vp);
    if (q && prev) len += (*q - *prev).norm();
    prev = q;
  }
  return len;
}

Camera opening_camera(const std::vector<Vec3>& pts, const std::vector<Vec3>& arm, double aspect, double margin, double min_distance, double preferred_yaw,
                      double preferred_pitch) {
  const Vec2 vp(1000.0 * std::max(aspect, 1e-3), 1000.0);
  struct Candidate {
    Camera c;
    double score, off;
  };
  std::vector<Candidate> all;
  Camera o;
  for (double pitch : {0.25, 0.4, 0.55, 0.75})
    for (int k = 0; k < 72; ++k) {
      o.yaw = -kPi + k * (2.0 * kPi / 72.0), o.pitch = pitch;
      const Camera c = fit_points(pts, o, aspect, margin, min_distance);
      const double dy = std::remainder(o.yaw - preferred_yaw, 2.0 * kPi), dp = pitch - preferred_pitch;
      all.push_back({c, projected_length(c, arm, vp), dy * dy + dp * dp});
    }
  double best = 0.0;
  for (const Candidate& k : all) best = std::max(best, k.score);
  const Candidate* pick = &all.front();
  double off = 1e300;
  for (const Candidate& k : all)
    if (k.score >= 0.8 * best && k.off < off) off = k.off, pick = &k;
  return pick->c;
}

}  // namespace ph::ui
