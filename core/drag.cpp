#include "core/drag.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "core/gauss_lobatto.hpp"
#include "core/validation.hpp"

namespace ph {
namespace {

// Nearest point of the ellipse x^2/a^2 + y^2/b^2 = 1 (a >= b > 0) to (x0, y0), x0, y0 >= 0
// (D. Eberly, "Distance from a point to an ellipse", by bisection on the Lagrange parameter).
void nearest_on_ellipse(double a, double b, double x0, double y0, double& x, double& y) {
  if (y0 > 0.0) {
    if (x0 > 0.0) {
      const auto F = [&](double t) {
        const double u = a * x0 / (t + a * a), v = b * y0 / (t + b * b);
        return u * u + v * v - 1.0;
      };
      double lo = -b * b + b * y0, hi = -b * b + std::hypot(a * x0, b * y0);
      for (int it = 0; it < 200 && hi - lo > 1e-300; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid == lo || mid == hi) break;
        (F(mid) > 0.0 ? lo : hi) = mid;
      }
      const double t = 0.5 * (lo + hi);
      x = a * a * x0 / (t + a * a), y = b * b * y0 / (t + b * b);
    } else {
      x = 0.0, y = b;
    }
    return;
  }
  const double edge = (a * a - b * b) / a;
  if (x0 < edge) {
    x = a * a * x0 / (a * a - b * b);
    y = b * std::sqrt(std::max(0.0, 1.0 - (x / a) * (x / a)));
  } else {
    x = a, y = 0.0;
  }
}

// Nearest point to p of the prolate spheroid {q : |q - f1| + |q - f2| = sum}; `hint` picks the
// meridian plane when p lies on the axis.
Vec3 nearest_on_spheroid(const Vec3& f1, const Vec3& f2, double sum, const Vec3& p, const Vec3& hint) {
  const Vec3 m = 0.5 * (f1 + f2);
  const double focal = 0.5 * (f2 - f1).norm(), a = 0.5 * sum;
  const Vec3 u = focal > 0.0 ? Vec3((f2 - f1) / (2.0 * focal)) : Vec3::UnitX();
  const double b = std::sqrt(std::max(0.0, a * a - focal * focal));
  const Vec3 d = p - m;
  const double x0 = d.dot(u);
  Vec3 w = d - x0 * u;
  if (w.norm() < 1e-300) w = (hint - m) - (hint - m).dot(u) * u;
  if (w.norm() < 1e-300) w = u.unitOrthogonal();
  const Vec3 wn = w.normalized();
  double x, y;
  if (b <= 1e-300) {  // a segment: the foci touch the spheroid
    x = std::clamp(std::abs(x0), 0.0, a), y = 0.0;
  } else {
    nearest_on_ellipse(a, b, std::abs(x0), std::max(0.0, d.dot(wn)), x, y);
  }
  return m + (x0 < 0.0 ? -x : x) * u + y * wn;
}

std::vector<Vec3> fabrik_to(const std::vector<Vec3>& r, const Vec3& target) {
  const int m = static_cast<int>(r.size()) - 1;
  std::vector<double> len(m);
  for (int k = 0; k < m; ++k) len[k] = (r[k + 1] - r[k]).norm();
  const Vec3 base = r[0], dir = (r[1] - r[0]).normalized();
  std::vector<Vec3> q = r;
  for (int it = 0; it < 500; ++it) {
    q[m] = target;  // backward
    for (int k = m - 1; k >= 1; --k) q[k] = q[k + 1] + len[k] * (q[k] - q[k + 1]).normalized();
    q[0] = base;  // forward, with the clamped base direction
    q[1] = base + len[0] * dir;
    for (int k = 1; k < m; ++k) q[k + 1] = q[k] + len[k] * (q[k + 1] - q[k]).normalized();
    if ((q[m] - target).norm() < 1e-14 * (1.0 + target.norm())) break;
  }
  return q;
}

}  // namespace

std::vector<Vec3> constrained_polygon(const std::vector<Vec3>& r, int k, const Vec3& target, DragMode mode) {
  std::vector<Vec3> q = r;
  const Vec3 dir = (r[1] - r[0]).normalized();
  if (mode == DragMode::free) {  // r_1 stays on the clamped base ray
    q[k] = k == 1 ? Vec3(r[0] + std::max((target - r[0]).dot(dir), 1e-9 * polygon_length(r)) * dir) : target;
    return q;
  }
  if (k == 5) return fabrik_to(r, target);
  if (k >= 2) {
    const double sum = (r[k] - r[k - 1]).norm() + (r[k + 1] - r[k]).norm();
    q[k] = nearest_on_spheroid(r[k - 1], r[k + 1], sum, target, r[k]);
    return q;
  }
  // k == 1: slide along the base ray to t (the target's projection); r_2 then takes the nearest point of
  // the spheroid with foci r_1, r_3 that restores the length of the first three edges. That needs
  // slack(t) = sum3 - t - |r_3 - r_0 - t dir| > 0, which decreases with t: stop where it runs out.
  const double sum3 = (r[1] - r[0]).norm() + (r[2] - r[1]).norm() + (r[3] - r[2]).norm();
  const auto slack = [&](double t) { return sum3 - t - (r[3] - r[0] - t * dir).norm(); };
  const double t0 = (r[1] - r[0]).norm(), floor = 1e-9 * sum3;
  double t = std::max((target - r[0]).dot(dir), floor);
  if (slack(t) <= floor) {
    double lo = t0, hi = t;  // slack(lo) > 0 (the current polygon), slack(hi) <= floor
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (slack(mid) > floor ? lo : hi) = mid;
    }
    t = lo;
  }
  q[1] = r[0] + t * dir;
  q[2] = nearest_on_spheroid(q[1], r[3], sum3 - t, r[2], r[2]);
  return q;
}

Result<DragResult> drag_gl_point(const DragRequest& req, const GlInverseOptions& o) {
  if (auto e = validate_gl_polygon(req.polygon)) return *e;
  if (req.index < 1 || req.index > 5)
    return Error{"index", std::to_string(req.index), "must be 1 to 5 (r_0 is the clamped base)"};
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(req.target[c])) return Error{"target", format_vec(req.target), "must be finite"};
  // Path following along the drag: each trial continues from the last accepted solution (not from the
  // request's), the step doubling after a success and halving after a failure; the drag stops where
  // the step falls below 2^-30 of the move (the realizable boundary, or a fold of the branch).
  const auto attempt = [&](double f, const std::vector<Quat>& from, DragResult& out) {
    const Vec3 t = req.polygon[req.index] + f * (req.target - req.polygon[req.index]);
    const std::vector<Vec3> q = constrained_polygon(req.polygon, req.index, t, req.mode);
    if (validate_gl_polygon(q)) return false;
    const Result<GlContinuation> g = gl_inverse_continue(q, from, o);
    // only the solution continued from the previous step counts: where it vanishes (two solutions
    // merge at a fold) the drag stops, rather than letting the curve jump to another branch. A straight
    // polygon is the exception: its solutions are a degenerate family that Newton cannot follow, but
    // every member is the same straight arm, so there is no branch to jump to.
    if (!g.ok() || !g->solution || !(g->continued || all_edges_parallel(q))) return false;
    out.polygon = q, out.solution = *g->solution, out.length = polygon_length(q), out.fraction = f;
    return true;
  };
  DragResult best;
  if (!attempt(0.0, req.preimage, best)) return Error{"polygon", "", "the starting polygon is not realizable"};
  double f = 0.0, step = 1.0;
  while (f < 1.0 && step > 0x1p-30) {
    DragResult r;
    const double next = std::min(1.0, f + step);
    if (attempt(next, best.solution.curve.preimage, r)) {
      f = next, best = r, step = std::min(1.0, 2.0 * step);
    } else {
      step *= 0.5;
    }
  }
  best.at_boundary = f < 1.0;
  return best;
}

}  // namespace ph

// ---- drag_shape, planar_septic_fit (issue 20) ----
namespace ph {
namespace {

using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

// The parametrisation of a preimage: 16 reals (A_0..A_3), or 8 in a plane (A_j = q (a_j + b_j k)).
struct Param {
  bool planar = false;
  Quat q{1, 0, 0, 0};  // planar: the rotation taking (i, j, k) to (d, n x d, n)
  Vec3 origin = Vec3::Zero(), d = Vec3::UnitX();
  std::optional<double> length;

  std::vector<Quat> preimage(const VecX& x) const {
    std::vector<Quat> a(4);
    for (int j = 0; j < 4; ++j)
      a[j] = planar ? q * Quat{x[2 * j], 0.0, 0.0, x[2 * j + 1]} : Quat{x[4 * j], x[4 * j + 1], x[4 * j + 2], x[4 * j + 3]};
    return a;
  }
  PhCurve curve(const VecX& x) const { return {origin, preimage(x)}; }
  VecX from(const std::vector<Quat>& a) const {
    VecX x(planar ? 8 : 16);
    for (int j = 0; j < 4; ++j) {
      if (planar) {
        const Quat b = conj(q) * a[j];
        x[2 * j] = b.w, x[2 * j + 1] = b.z;
      } else {
        x[4 * j] = a[j].w, x[4 * j + 1] = a[j].x, x[4 * j + 2] = a[j].y, x[4 * j + 3] = a[j].z;
      }
    }
    return x;
  }
  // The exact projection onto the clamp: base tangent along d (a left rotation of the whole preimage,
  // which rotates the curve about its base), then the length (a scale of the preimage, |A|^2 [3.9]).
  VecX project(const VecX& x) const {
    std::vector<Quat> a = preimage(x);
    if (planar) {  // rotate about n: w_j -> w_j conj(w_0) / |w_0| (complex w = a + b k), so w_0 > 0
      const double r = std::hypot(x[0], x[1]);
      VecX y = x;
      if (r > 0.0) {
        const double c = x[0] / r, s = -x[1] / r;
        for (int j = 0; j < 4; ++j) y[2 * j] = x[2 * j] * c - x[2 * j + 1] * s, y[2 * j + 1] = x[2 * j] * s + x[2 * j + 1] * c;
      }
      if (length) {
        const double len = arc_length(curve(y));
        if (len > 0.0) y *= std::sqrt(*length / len);
      }
      return y;
    }
    const Vec3 h0 = i_sandwich(a[0], a[0]);
    if (h0.norm() > 0.0) {
      const Vec3 u = h0.normalized();
      const double c = u.dot(d);
      Quat r;
      if (c > -1.0 + 1e-12) {
        const Vec3 ax = u.cross(d);
        r = Quat{1.0 + c, ax.x(), ax.y(), ax.z()};
      } else {
        const Vec3 ax = u.unitOrthogonal();
        r = Quat{0.0, ax.x(), ax.y(), ax.z()};
      }
      r = r / norm(r);
      for (Quat& aj : a) aj = r * aj;
    }
    if (length) {
      const double len = arc_length({origin, a});
      if (len > 0.0)
        for (Quat& aj : a) aj = std::sqrt(*length / len) * aj;
    }
    return from(a);
  }
};

Param make_param(const Vec3& origin, const Vec3& d, std::optional<double> length, std::optional<Vec3> normal) {
  Param p;
  p.origin = origin, p.d = d.normalized(), p.length = length;
  if (normal) {
    const Vec3 n = (*normal - normal->dot(p.d) * p.d).normalized();
    Eigen::Matrix3d R;
    R.col(0) = p.d, R.col(1) = n.cross(p.d), R.col(2) = n;
    const Eigen::Quaterniond e(R);
    p.planar = true, p.q = Quat{e.w(), e.x(), e.y(), e.z()};
  }
  return p;
}

struct LmResult {
  VecX x;
  double miss = 0.0;
  int iterations = 0;
  bool stuck = false;
};

// Damped minimum-norm Gauss-Newton (Levenberg-Marquardt) on g(P(x)), each accepted iterate projected
// (P), each step within `cap` |x| (the damping raised until it is): delta = -J^T (J J^T + mu I)^-1 g (the minimum-norm form, m < n),
// or -(J^T J + mu I)^-1 J^T g (m >= n). J by forward differences of 1e-7 |x|.
template <class G>
LmResult levenberg_marquardt(const Param& p, VecX x, const G& g, double tol, int max_iterations, double cap) {
  LmResult out;
  x = p.project(x);
  VecX r = g(x);
  double mu = 0.0;
  int slow = 0;
  for (int it = 0; it < max_iterations && r.norm() > tol; ++it) {
    out.iterations = it + 1;
    const int n = static_cast<int>(x.size()), m = static_cast<int>(r.size());
    const double h = 1e-7 * std::max(x.norm(), 1e-300);
    MatX J(m, n);
    for (int c = 0; c < n; ++c) {
      VecX y = x;
      y[c] += h;
      J.col(c) = (g(p.project(y)) - r) / h;
    }
    const double scale = std::max((J * J.transpose()).trace() / m, 1e-300);
    if (mu == 0.0) mu = 1e-10 * scale;
    bool accepted = false;
    while (!accepted && mu < 1e8 * scale) {
      VecX delta;
      if (m < n) delta = -J.transpose() * (J * J.transpose() + mu * MatX::Identity(m, m)).ldlt().solve(r);
      else delta = -(J.transpose() * J + mu * MatX::Identity(n, n)).ldlt().solve(J.transpose() * r);
      // the trust region: a step longer than the cap raises the damping (scaling a nearly singular
      // Gauss-Newton step down instead would keep its useless near-null-space direction)
      if (!delta.allFinite() || delta.norm() > cap * x.norm()) { mu = std::max(4.0 * mu, 1e-14 * scale); continue; }
      const VecX y = p.project(x + delta);
      const VecX ry = g(y);
      if (ry.allFinite() && ry.norm() < r.norm()) {
        slow = ry.norm() > (1.0 - 1e-4) * r.norm() ? slow + 1 : 0;
        x = y, r = ry, accepted = true;
        mu = std::max(mu * 0.1, 1e-14 * scale);
      } else {
        mu *= 10.0;
      }
    }
    if (!accepted || slow >= 4) {
      out.stuck = true;
      break;
    }
  }
  out.x = x, out.miss = r.norm();
  return out;
}

Vec3 gl_point(const PhCurve& c, int k) {  // r_k [3.32]
  const GaussLobattoRule& gl = gauss_lobatto_cached(5);
  Vec3 r = c.origin;
  for (int j = 0; j < k; ++j) r += 0.5 * gl.weights[j] * hodograph(c, 0.5 * (1.0 + gl.nodes[j]));
  return r;
}

}  // namespace

// The bending plane's normal: finite, nonzero, and not along the base direction (the plane must hold
// the base tangent: its part across the base direction is kept, at least 1e-9 of |normal|).
// `base_direction` is already checked finite and nonzero.
static std::optional<Error> plane_normal_error(const Vec3& normal, const Vec3& base_direction) {
  if (!normal.allFinite()) return Error{"plane_normal", format_vec(normal), "must be finite"};
  if (normal.norm() == 0.0) return Error{"plane_normal", format_vec(normal), "must be nonzero (a zero vector is no plane)"};
  const Vec3 d = base_direction.normalized();
  if ((normal - normal.dot(d) * d).norm() < 1e-9 * normal.norm())
    return Error{"plane_normal", format_vec(normal), "must not be along the base direction " + format_vec(base_direction) + " (the plane must contain it)"};
  return std::nullopt;
}

Result<PhCurve> planar_septic_fit(const std::vector<Vec3>& polygon, const Vec3& base_direction, const Vec3& normal,
                                  std::optional<double> length, double* miss) {
  if (auto e = validate_gl_polygon(polygon)) return *e;
  if (!base_direction.allFinite() || base_direction.norm() == 0.0) return Error{"base_direction", format_vec(base_direction), "must be a nonzero vector"};
  if (auto e = plane_normal_error(normal, base_direction)) return *e;
  if (length && !(std::isfinite(*length) && *length > 0.0)) return Error{"length", format_rounded(*length, 6), "must be positive"};
  const Param p = make_param(polygon[0], base_direction, length, normal);
  const Vec3 e1 = p.d, e2 = rotate(p.q, Vec3::UnitY()), n = rotate(p.q, Vec3::UnitZ());
  std::vector<Vec3> target(polygon.size());
  for (std::size_t k = 0; k < polygon.size(); ++k) target[k] = polygon[k] - (polygon[k] - polygon[0]).dot(n) * n;
  // The start: the node values w(t_k) = sqrt(c_k), c_k = (2 / w_k) (edge k) as a complex number in (e1, e2),
  // their half angles unwrapped along the arm; the cubic w by least squares through them.
  const GaussLobattoRule& gl = gauss_lobatto_cached(5);
  Eigen::Matrix<double, 5, 4> B;
  Eigen::Matrix<double, 5, 2> Z;
  double prev = 0.0;
  for (int k = 0; k < 5; ++k) {
    const Vec3 e = (2.0 / gl.weights[k]) * (target[k + 1] - target[k]);
    double th = std::atan2(e.dot(e2), e.dot(e1));
    while (th - prev > 3.14159265358979323846) th -= 2.0 * 3.14159265358979323846;
    while (th - prev < -3.14159265358979323846) th += 2.0 * 3.14159265358979323846;
    prev = th;
    const double rho = std::sqrt(std::hypot(e.dot(e1), e.dot(e2)));
    Z(k, 0) = rho * std::cos(0.5 * th), Z(k, 1) = rho * std::sin(0.5 * th);
    const double t = 0.5 * (1.0 + gl.nodes[k]);
    for (int j = 0; j < 4; ++j) B(k, j) = (j == 0 || j == 3 ? 1.0 : 3.0) * std::pow(t, j) * std::pow(1.0 - t, 3 - j);
  }
  const Eigen::Matrix<double, 4, 2> W = B.colPivHouseholderQr().solve(Z);
  VecX x(8);
  for (int j = 0; j < 4; ++j) x[2 * j] = W(j, 0), x[2 * j + 1] = W(j, 1);
  const double L = polygon_length(target);
  const auto g = [&](const VecX& y) {
    const std::vector<Vec3> q = gauss_lobatto_polygon(p.curve(y), 5);
    VecX r(15);
    for (int k = 1; k <= 5; ++k) r.segment<3>(3 * (k - 1)) = q[k] - target[k];
    return r;
  };
  const LmResult fit = levenberg_marquardt(p, x, g, 1e-13 * L, 100, 0.25);
  const PhCurve c = p.curve(fit.x);
  for (const Quat& a : c.preimage)
    if (!std::isfinite(norm(a))) return Error{"polygon", "", "no planar septic fits it (the fit diverged)"};
  if (miss) *miss = fit.miss;
  return c;
}

Result<ShapeDragResult> drag_shape(const ShapeDragRequest& req) {
  if (req.curve.preimage.size() != 4) return Error{"curve", std::to_string(req.curve.preimage.size()), "must be a septic (a cubic preimage, 4 coefficients)"};
  if (req.index < 1 || req.index > 5) return Error{"index", std::to_string(req.index), "must be 1 to 5 (r_0 is the clamped base)"};
  if (!req.target.allFinite()) return Error{"target", format_vec(req.target), "must be finite"};
  if (!req.base_direction.allFinite() || req.base_direction.norm() == 0.0) return Error{"base_direction", format_vec(req.base_direction), "must be a nonzero vector"};
  if (req.length && !(std::isfinite(*req.length) && *req.length > 0.0)) return Error{"length", format_rounded(*req.length, 6), "must be positive"};
  if (req.plane_normal)
    if (auto e = plane_normal_error(*req.plane_normal, req.base_direction)) return *e;
  if (req.tip_direction && (!req.tip_direction->allFinite() || req.tip_direction->norm() == 0.0))
    return Error{"tip_direction", format_vec(*req.tip_direction), "must be a nonzero vector"};
  if (req.tip_direction && req.index != 5) return Error{"index", std::to_string(req.index), "must be 5 (the tip) with a tip direction"};
  const Param p = make_param(req.curve.origin, req.base_direction, req.length, req.plane_normal);
  PhCurve start = req.curve;
  if (p.planar) {  // a curve not in the plane's preimage subalgebra is first replaced by the plane's fit
    double off = 0.0, size = 0.0;
    for (const Quat& a : start.preimage) {
      const Quat b = conj(p.q) * a;
      off = std::max(off, std::hypot(b.x, b.y)), size = std::max(size, norm(a));
    }
    if (off > 1e-9 * size) {
      Result<PhCurve> f = planar_septic_fit(gauss_lobatto_polygon(start, 5), req.base_direction, *req.plane_normal, req.length);
      if (!f) return f.error();
      start = *f;
    }
  }
  Vec3 target = req.target;
  Vec3 n = Vec3::Zero();
  if (p.planar) n = rotate(p.q, Vec3::UnitZ()), target -= (target - p.origin).dot(n) * n;
  // r_1 = r_0 + (w_0 / 2) p'(0) [3.32] lies on the clamped base ray: it slides along it, to the target's
  // projection (kept 1e-9 L ahead of the base)
  double off_ray = 0.0;
  if (req.index == 1) {
    const Vec3 on = p.origin + std::max((target - p.origin).dot(p.d), 1e-9 * arc_length(start)) * p.d;
    off_ray = (target - on).norm(), target = on;
  }
  const double L = req.length ? *req.length : arc_length(start);
  Vec3 D = Vec3::Zero();
  if (req.tip_direction) {
    D = req.tip_direction->normalized();
    if (p.planar) D = (D - D.dot(n) * n).norm() > 1e-12 ? Vec3((D - D.dot(n) * n).normalized()) : hodograph(start, 1.0).normalized();
  }
  // the direction's residual: the tip tangent's components across D, L (t . e1, t . e2) (two rows: a third
  // along D would make J J^T singular, |t| = 1). Its Jacobian grows like 1 / |p'(1)|: a large turn takes
  // several hundred iterations (the minimum-norm steps slow the tip to turn it; 0.4 rad: ~900, 10 ms).
  const Vec3 e1 = D.norm() > 0.0 ? D.unitOrthogonal() : Vec3::Zero(), e2 = D.cross(e1);
  const auto g = [&](const VecX& y) {
    const PhCurve c = p.curve(y);
    VecX r(req.tip_direction ? 5 : 3);
    r.head<3>() = gl_point(c, req.index) - target;
    if (req.tip_direction) {
      const Vec3 t = hodograph(c, 1.0).normalized();
      r[3] = L * t.dot(e1), r[4] = L * t.dot(e2);
    }
    return r;
  };
  const double tol = 1e-9 * L;
  const LmResult lm = levenberg_marquardt(p, p.from(start.preimage), g, tol, req.max_iterations, 0.05);
  ShapeDragResult out;
  out.curve = p.curve(lm.x);
  out.polygon = gauss_lobatto_polygon(out.curve, 5);
  out.miss = lm.miss, out.iterations = lm.iterations;
  out.reached = lm.miss <= 1e-6 * L;  // iterated to 1e-9 L; 1e-6 L (0.33 um on a 330 mm arm) is 1e-3 px: there
  for (const Quat& a : out.curve.preimage)
    if (!std::isfinite(norm(a))) return Error{"curve", "", "the drag diverged (no finite preimage)"};
  out.stopped = !out.reached && lm.stuck;
  if (out.reached && off_ray > tol) {
    out.reached = false, out.miss = std::hypot(out.miss, off_ray);
    out.reason = "GL point 1 slides along the clamped base ray (r_1 = r_0 + (w_0/2) p'(0) [3.32]); " + format_rounded(off_ray * 1e3, 3) +
                 " mm off it";
    return out;
  }
  if (!out.reached) {
    const auto mm = [](double v) { return format_rounded(v * 1e3, 3) + " mm"; };
    const double reach = (target - p.origin).norm();
    if (req.index == 5 && req.length && reach >= *req.length)
      out.stopped = true, out.reason = "out of reach: the target is " + mm(reach) + " from the base, the arm is " + mm(*req.length) + " long";
    else if (!lm.stuck)
      out.reason = "following: " + mm(lm.miss) + " to go";
    else
      out.reason = std::string(req.tip_direction ? "the tip cannot turn further" : "GL point " + std::to_string(req.index) + " cannot follow") +
                   ": this is the nearest shape" + (req.length ? " of length L" : "") + (p.planar ? " in the bending plane" : "") +
                   " clamped at the base (" + mm(lm.miss) + " off)";
  }
  return out;
}

}  // namespace ph
