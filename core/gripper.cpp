#include "core/gripper.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>

#include "core/gauss_lobatto.hpp"
#include "core/ph_curve.hpp"
#include "core/septic.hpp"
#include "core/shape_error.hpp"
#include "core/validation.hpp"

namespace ph::gripper {
namespace {

using V2 = Eigen::Vector2d;
constexpr double kPi = 3.14159265358979323846;

// The polyline's point and unit tangent at arc length s (beyond its end: along its last segment).
std::pair<V2, V2> at_length(const std::vector<V2>& p, double s) {
  double acc = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double l = (p[i] - p[i - 1]).norm();
    if (l <= 0) continue;
    const V2 t = (p[i] - p[i - 1]) / l;
    if (acc + l >= s || i + 1 == p.size()) return {p[i - 1] + (s - acc) * t, t};
    acc += l;
  }
  return {p.back(), V2(0, -1)};
}

// The distance from q to a polyline, and the polyline's closest point.
// The squared distance from q to segment [a, b] and its closest point.
double segment_distance2(const V2& q, const V2& a, const V2& b, V2& closest) {
  const V2 d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0 ? std::clamp((q - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  closest = a + t * d;
  return (q - closest).squaredNorm();
}

// The distance from q to the polyline p, exact: its segments in runs of 8, a run skipped when its
// bounding box is farther than the best so far (the cap's distances are most of a grasp's time).
double distance_to_polyline(const V2& q, const std::vector<V2>& p, V2* closest = nullptr) {
  constexpr std::size_t kRun = 8;
  double best = INFINITY;  // squared, until the end
  V2 c;
  for (std::size_t start = 1; start < p.size(); start += kRun) {
    const std::size_t end = std::min(start + kRun, p.size());
    V2 lo = p[start - 1], hi = p[start - 1];
    for (std::size_t i = start; i < end; ++i) lo = lo.cwiseMin(p[i]), hi = hi.cwiseMax(p[i]);
    if ((q - q.cwiseMax(lo).cwiseMin(hi)).squaredNorm() >= best) continue;
    for (std::size_t i = start; i < end; ++i) {
      const double dist = segment_distance2(q, p[i - 1], p[i], c);
      if (dist < best) {
        best = dist;
        if (closest) *closest = c;
      }
    }
  }
  return std::sqrt(best);
}

// Inside the cap: the region bounded by the meridian, the line from its rim to the axis, and the axis.
bool inside(const V2& q, const std::vector<V2>& m) {
  const std::size_t n = m.size() + 1;  // the meridian and the point under its rim on the axis, closed
  const V2 axis(0.0, m.back().y());
  auto at = [&](std::size_t i) -> const V2& { return i < m.size() ? m[i] : axis; };
  bool in = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const V2 &pi = at(i), &pj = at(j);
    if ((pi.y() > q.y()) != (pj.y() > q.y()) && q.x() < (pj.x() - pi.x()) * (q.y() - pi.y()) / (pj.y() - pi.y()) + pi.x()) in = !in;
  }
  return in;
}

CapProfile conic_cap(double a, double c, double zc, double theta_rim, int samples) {
  CapProfile cap;
  for (int i = 0; i <= samples; ++i) {
    const double th = theta_rim * i / samples;
    cap.meridian.emplace_back(a * std::sin(th), zc + c * std::cos(th));
  }
  return cap;
}

double bern3(int i, double x) {
  static const double c[] = {1, 3, 3, 1};
  return c[i] * std::pow(1 - x, 3 - i) * std::pow(x, i);
}

std::complex<double> eval_cubic(const Preimage& w, double x) {
  std::complex<double> v(0, 0);
  for (int i = 0; i <= 3; ++i) v += bern3(i, x) * w[i];
  return v;
}

}  // namespace

std::vector<Vec3> septic_control_points(const Vec3& base, const Preimage& w) {
  // the hodograph w^2 in Bernstein form (degree 6): h_k = sum_{i+j=k} C(3,i) C(3,j) / C(6,k) w_i w_j
  static const double c3[] = {1, 3, 3, 1}, c6[] = {1, 6, 15, 20, 15, 6, 1};
  std::complex<double> h[7] = {};
  for (int i = 0; i <= 3; ++i)
    for (int j = 0; j <= 3; ++j) h[i + j] += c3[i] * c3[j] / c6[i + j] * w[i] * w[j];
  std::vector<Vec3> p = {base};
  for (int k = 0; k < 7; ++k) p.push_back(p.back() + Vec3(h[k].real(), h[k].imag(), 0) / 7.0);
  return p;
}

// int_0^1 |w|^2 by 8-point Gauss-Legendre: exact for the degree-6 speed.
double septic_length(const Preimage& w) {
  static const double x8[] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double w8[] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                              0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  double sum = 0;
  for (int q = 0; q < 8; ++q) sum += 0.5 * w8[q] * std::norm(eval_cubic(w, 0.5 * (1 + x8[q])));
  return sum;
}

// p' = w^2, p'' = 2 w w': p' x p'' = Im(conj(p') p'') = 2 |w|^2 Im(conj(w) w'), |p'|^3 = |w|^6.
double septic_curvature(const Preimage& w, double xi) {
  const std::complex<double> v = eval_cubic(w, xi);
  const std::complex<double> dv = 3.0 * ((w[1] - w[0]) * std::pow(1 - xi, 2) + 2.0 * (w[2] - w[1]) * (1 - xi) * xi + (w[3] - w[2]) * xi * xi);
  return 2.0 * std::imag(std::conj(v) * dv) / std::pow(std::norm(v), 2);
}

CapProfile spherical_cap(double R, double zc, double theta_rim, int samples) { return conic_cap(R, R, zc, theta_rim, samples); }
CapProfile ellipsoidal_cap(double a, double c, double zc, double theta_rim, int samples) { return conic_cap(a, c, zc, theta_rim, samples); }

Result<CapProfile> contour_cap(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 3) return Error{"contour", std::to_string(points.size()) + " points", "needs at least 3 (rho, z) points"};
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite() || points[i].x() < 0) return Error{"contour[" + std::to_string(i) + "]", "", "must be finite with rho >= 0"};
  if (points.front().x() > 1e-9) return Error{"contour[0]", format_number(points.front().x()), "must start on the axis (rho = 0): the cap's top"};
  for (std::size_t i = 1; i < points.size(); ++i)
    if ((points[i] - points[i - 1]).norm() < 1e-9) return Error{"contour[" + std::to_string(i) + "]", "", "repeats the point before it"};
  CapProfile cap;
  cap.meridian = points;
  return cap;
}

namespace {

// The boundary's segments: k = 1 .. n-1 is [m[k-1], m[k]], k = n the chord from the rim to the axis, and
// k = n + 1 the axis back up to the top (the inside test's only).
std::pair<V2, V2> segment(const std::vector<V2>& m, int k) {
  const int n = static_cast<int>(m.size());
  if (k < n) return {m[static_cast<std::size_t>(k - 1)], m[static_cast<std::size_t>(k)]};
  if (k == n) return {m.back(), V2(0.0, m.back().y())};
  return {V2(0.0, m.back().y()), m.front()};
}

bool crosses(const V2& q, const V2& pi, const V2& pj) {
  return (pi.y() > q.y()) != (pj.y() > q.y()) && q.x() < (pj.x() - pi.x()) * (q.y() - pi.y()) / (pj.y() - pi.y()) + pi.x();
}

}  // namespace

void index_cap(CapProfile& cap) {
  const std::vector<V2>& m = cap.meridian;
  auto ix = std::make_shared<CapIndex>();
  if (m.size() < 2) return;
  const int n = static_cast<int>(m.size());
  V2 lo = V2(0.0, m.back().y()), hi = lo;
  for (const V2& p : m) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  constexpr double kAround = 0.02;
  ix->origin = lo - V2::Constant(kAround);
  ix->nx = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * kAround) / ix->h));
  ix->ny = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * kAround) / ix->h));
  const double r = 0.5 * std::sqrt(2.0) * ix->h;  // a cell's half diagonal
  std::vector<double> d(static_cast<std::size_t>(n));
  ix->cell_start.push_back(0);
  for (int j = 0; j < ix->ny; ++j)
    for (int i = 0; i < ix->nx; ++i) {
      const V2 c = ix->origin + ix->h * V2(i + 0.5, j + 0.5);
      double best = INFINITY;
      V2 closest;
      for (int k = 1; k <= n; ++k) {
        const auto [a, b] = segment(m, k);
        d[static_cast<std::size_t>(k - 1)] = std::sqrt(segment_distance2(c, a, b, closest));
        best = std::min(best, d[static_cast<std::size_t>(k - 1)]);
      }
      // a segment can be nearest to some point of the cell only if d(c, s) - r <= best + r
      for (int k = 1; k <= n; ++k)
        if (d[static_cast<std::size_t>(k - 1)] <= best + 2 * r + 1e-12) ix->cell_segments.push_back(k);
      ix->cell_start.push_back(static_cast<int>(ix->cell_segments.size()));
    }
  ix->band_start.push_back(0);
  for (int j = 0; j < ix->ny; ++j) {
    const double y0 = ix->origin.y() + j * ix->h, y1 = y0 + ix->h;
    for (int k = 1; k <= n + 1; ++k) {
      const auto [a, b] = segment(m, k);
      if (std::max(a.y(), b.y()) >= y0 && std::min(a.y(), b.y()) <= y1) ix->band_segments.push_back(k);
    }
    ix->band_start.push_back(static_cast<int>(ix->band_segments.size()));
  }
  cap.index = std::move(ix);
}

double cap_distance(const CapProfile& cap, const Eigen::Vector2d& q, Eigen::Vector2d* normal) {
  // the region's boundary off the axis: the meridian, then the chord from the rim back to the axis (the
  // cap's underside)
  const std::vector<V2>& m = cap.meridian;
  const CapIndex* ix = cap.index.get();
  V2 c, cc;
  double d = INFINITY, dc = INFINITY;
  bool in = false;
  // the cell, range-checked in double before the cast (a point far off, or not finite, takes the brute force)
  const double fx = ix ? std::floor((q.x() - ix->origin.x()) / ix->h) : -1.0, fy = ix ? std::floor((q.y() - ix->origin.y()) / ix->h) : -1.0;
  const bool on_grid = ix && fx >= 0 && fy >= 0 && fx < ix->nx && fy < ix->ny;
  const int i = on_grid ? static_cast<int>(fx) : -1, j = on_grid ? static_cast<int>(fy) : -1;
  if (on_grid) {  // the index: the same answers, from a few segments
    const int n = static_cast<int>(m.size()), cell = j * ix->nx + i;
    double best = INFINITY;
    for (int s = ix->cell_start[static_cast<std::size_t>(cell)]; s < ix->cell_start[static_cast<std::size_t>(cell) + 1]; ++s) {
      const int k = ix->cell_segments[static_cast<std::size_t>(s)];
      const auto [a, b] = segment(m, k);
      V2 p;
      const double dist = segment_distance2(q, a, b, p);
      if (k == n) dc = std::sqrt(dist), cc = p;
      else if (dist < best) best = dist, c = p;
    }
    d = std::sqrt(best);
    for (int s = ix->band_start[static_cast<std::size_t>(j)]; s < ix->band_start[static_cast<std::size_t>(j) + 1]; ++s) {
      const auto [a, b] = segment(m, ix->band_segments[static_cast<std::size_t>(s)]);
      if (crosses(q, a, b)) in = !in;
    }
  } else {
    d = distance_to_polyline(q, m, &c);
    dc = std::sqrt(segment_distance2(q, m.back(), V2(0.0, m.back().y()), cc));
    in = inside(q, m);
  }
  if (dc < d) d = dc, c = cc;
  if (normal) {
    if (d > 1e-12) {
      *normal = (in ? c - q : q - c) / d;
    } else {  // on the surface: the outward normal of the nearest segment (the chord's points down)
      std::size_t k = 1;
      for (std::size_t i = 1; i < m.size(); ++i)
        if ((m[i] - q).norm() + (m[i - 1] - q).norm() < (m[k] - q).norm() + (m[k - 1] - q).norm()) k = i;
      const V2 t = dc <= d ? V2(-1.0, 0.0) : V2((m[k] - m[k - 1]).normalized());
      *normal = V2(-t.y(), t.x());
    }
  }
  return in ? -d : d;
}

double curve_clearance(const CapProfile& cap, const std::vector<Vec3>& control_points, double length, double thickness) {
  std::vector<double> s;
  for (int i = 0; i <= 200; ++i) s.push_back(length * i / 200.0);
  double best = INFINITY;
  for (const Vec3& q : bezier_points_at_arc_lengths(control_points, s))
    best = std::min(best, cap_distance(cap, V2(std::abs(q.x()), q.y())) - 0.5 * thickness);
  return best;
}

std::size_t widest(const CapProfile& cap) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < cap.meridian.size(); ++i)
    if (cap.meridian[i].x() > cap.meridian[k].x()) k = i;
  return k;
}

namespace {
Result<FingerGoal> finger_goal_at(const CapProfile& cap, const std::vector<RodSegment>& segments, double thickness, double margin);
}

// The septic follows the contact path within a millimetre or two and may cut into the cap by a
// fraction of that: the path is offset by a growing margin until the finger clears the cap by
// kGoalClearance (the approach, which samples its curves more coarsely, needs that room: grasp_approach).
Result<FingerGoal> finger_goal(const CapProfile& cap, const std::vector<RodSegment>& segments, double thickness) {
  double margin = 0.0;
  for (int k = 0;; ++k) {
    Result<FingerGoal> g = finger_goal_at(cap, segments, thickness, margin);
    if (!g || g->clearance >= kGoalClearance || k == 8) return g;
    margin += kGoalClearance - g->clearance + 1e-5;
  }
}

namespace {
Result<FingerGoal> finger_goal_at(const CapProfile& cap, const std::vector<RodSegment>& segments, double thickness, double margin) {
  const std::vector<V2>& m = cap.meridian;
  const CapProfile& m_cap = cap;
  if (m.size() < 3) return Error{"cap", "", "has no meridian"};
  if (!(thickness > 0)) return Error{"thickness", format_number(thickness), "must be positive"};
  FingerGoal g;
  for (const RodSegment& s : segments) g.length += s.length;
  const double L = g.length, h = 0.5 * thickness;
  g.margin = margin;
  // the contact path: the meridian offset by t/2 along its outward normal, from the widest point on
  const std::size_t k0 = widest(cap);
  std::vector<V2> offset;
  for (std::size_t i = k0; i < m.size(); ++i) {
    const V2 d = m[std::min(i + 1, m.size() - 1)] - m[i == 0 ? 0 : i - 1];
    const V2 n = V2(-d.y(), d.x()).normalized();  // the tangent turned by +90 deg: outward for a meridian top-down
    offset.push_back(m[i] + (h + margin) * n);
  }
  g.base_u = offset.front().x();
  if (offset.front().y() >= 0) return Error{"cap", format_number(offset.front().y()), "its widest point must lie below the palm (z < 0)"};
  g.path.emplace_back(g.base_u, 0.0);
  g.path.insert(g.path.end(), offset.begin(), offset.end());
  g.contact_start = -offset.front().y();
  {  // the path to the finger's length exactly: cut there, or continued along the rim's tangent
    std::vector<V2> cut = {g.path.front()};
    double acc = 0.0;
    for (std::size_t i = 1; i < g.path.size() && acc < L; ++i) {
      const double l = (g.path[i] - g.path[i - 1]).norm();
      if (acc + l >= L) {
        cut.push_back(g.path[i - 1] + (L - acc) / l * (g.path[i] - g.path[i - 1]));
        acc = L;
      } else {
        cut.push_back(g.path[i]);
        acc += l;
      }
    }
    if (acc < L) cut.push_back(cut.back() + (L - acc) * (cut.back() - cut[cut.size() - 2]).normalized());
    g.path = cut;
  }
  if (g.contact_start >= L) return Error{"finger", format_number(L), "is too short to reach the cap's widest point (" + format_rounded(g.contact_start, 6) + " m below the palm)"};
  // A planar PH septic: p'(xi) = w(xi)^2 with w a complex cubic (u + i w coordinates), so its speed
  // |w|^2 is a polynomial and its length exact. w(0) is fixed by the base tangent; w_1..w_3 are the
  // least-squares fit of sqrt(L) exp(i theta(L xi) / 2) over 129 samples, theta the contact path's
  // (unwrapped) tangent angle; w is then scaled so the length is exactly L.
  using C = std::complex<double>;
  std::vector<double> theta;
  const int n = 128;
  for (int k = 0; k <= n; ++k) {
    const V2 t = at_length(g.path, L * k / n).second;
    double a = std::atan2(t.y(), t.x());
    if (!theta.empty()) a += 2 * kPi * std::round((theta.back() - a) / (2 * kPi));
    theta.push_back(a);
  }
  const C w0 = std::sqrt(L) * std::exp(C(0, theta.front() / 2));
  Eigen::MatrixXcd A(n + 1, 3);
  Eigen::VectorXcd b(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double x = static_cast<double>(k) / n;
    for (int i = 1; i <= 3; ++i) A(k, i - 1) = bern3(i, x);
    b(k) = std::sqrt(L) * std::exp(C(0, theta[k] / 2)) - w0 * bern3(0, x);
  }
  const Eigen::VectorXcd sol = A.colPivHouseholderQr().solve(b);
  Preimage w = {w0, sol(0), sol(1), sol(2)};
  const double scale = std::sqrt(L / septic_length(w));
  for (C& x : w) x *= scale;
  g.preimage = w;
  g.control_points = septic_control_points(Vec3(g.base_u, 0, 0), w);
  const auto curve_points = [&](const std::vector<double>& s) { return bezier_points_at_arc_lengths(g.control_points, s); };
  // conformity over the contact part, clearance over the whole finger
  std::vector<double> s_contact;
  for (int i = 0; i <= 100; ++i) s_contact.push_back(g.contact_start + (L - g.contact_start) * i / 100.0);
  double sum = 0.0;
  for (const Vec3& q : curve_points(s_contact)) {
    const double d = distance_to_polyline(q.head<2>(), g.path);
    sum += d, g.conformity_max = std::max(g.conformity_max, d);
  }
  g.conformity_mean = sum / static_cast<double>(s_contact.size());
  g.clearance = curve_clearance(m_cap, g.control_points, L, thickness);
  // the rod frame: x along the base tangent (down), y toward the axis (the bending side)
  for (const Vec3& q : g.control_points) g.rod_control_points.emplace_back(-q.y(), g.base_u - q.x(), -q.z());  // right-handed
  g.rod_control_points.front() = Vec3::Zero();
  Result<InverseSolution> inv = inverse_pressures(g.rod_control_points, segments, {});
  if (!inv) return Error{"finger", "", "the inverse pressures: " + inv.error().message()};
  g.pressures = *inv;
  return g;
}
}  // namespace

}  // namespace ph::gripper
