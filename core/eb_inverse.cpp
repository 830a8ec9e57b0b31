#include "core/eb_inverse.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/LU>

#include "core/bernstein.hpp"
#include "core/quadrature.hpp"
#include "core/validation.hpp"

namespace ph {
namespace {

using Vec2 = Eigen::Vector2d;

// A Bezier curve with its arc length: composite Gauss-Legendre, kPanels panels of 12 nodes (exact for
// the polynomial speed of PH curves up to degree 23; for other curves, accurate to round-off while the
// speed is smooth).
class Bezier {
 public:
  static constexpr int kPanels = 8;
  explicit Bezier(const std::vector<Vec3>& p)
      : P_(p), D1_(bernstein_derivative(p)), D2_(bernstein_derivative(D1_)), rule_(gauss_legendre_cached(12)) {
    S_[0] = 0.0;
    for (int k = 0; k < kPanels; ++k) S_[k + 1] = S_[k] + integral(static_cast<double>(k) / kPanels, static_cast<double>(k + 1) / kPanels);
  }
  double length() const { return S_[kPanels]; }
  Vec3 point(double t) const { return de_casteljau(P_, t); }
  Vec3 d1(double t) const { return D1_.empty() ? Vec3::Zero() : de_casteljau(D1_, t); }
  Vec3 d2(double t) const { return D2_.empty() ? Vec3::Zero() : de_casteljau(D2_, t); }
  double speed(double t) const { return d1(t).norm(); }
  double arc(double t) const {
    const int k = std::clamp(static_cast<int>(t * kPanels), 0, kPanels - 1);
    return S_[k] + integral(static_cast<double>(k) / kPanels, t);
  }
  // t with arc(t) = s: Newton inside the panel holding s, safeguarded by bisection.
  double param(double s) const {
    if (s <= 0.0) return 0.0;
    if (s >= length()) return 1.0;
    int k = 0;
    while (k + 1 < kPanels && S_[k + 1] < s) ++k;
    double lo = static_cast<double>(k) / kPanels, hi = static_cast<double>(k + 1) / kPanels;
    double t = lo + (hi - lo) * (s - S_[k]) / (S_[k + 1] - S_[k]);
    for (int it = 0; it < 60; ++it) {
      const double f = S_[k] + integral(static_cast<double>(k) / kPanels, t) - s;
      if (std::abs(f) <= 1e-15 * length()) break;
      (f > 0 ? hi : lo) = t;
      const double v = speed(t), next = v > 0.0 ? t - f / v : 0.5 * (lo + hi);
      t = (next > lo && next < hi) ? next : 0.5 * (lo + hi);
    }
    return t;
  }

  // t > t0 with int_{t0}^{t} speed = ds, for a short step (a sixth of the 12-node rule's work: the
  // 6-node rule over a step of ~1/100 of the curve is exact to round-off for these polynomials).
  double advance(double t0, double ds) const {
    const QuadratureRule& r = gauss_legendre_cached(6);
    double t = t0 + ds / std::max(speed(t0), 1e-300);
    for (int it = 0; it < 30; ++it) {
      double sum = 0.0;
      for (std::size_t i = 0; i < r.nodes.size(); ++i) sum += r.weights[i] * speed(t0 + (t - t0) * r.nodes[i]);
      const double f = (t - t0) * sum - ds, v = speed(t);
      if (std::abs(f) <= 1e-15 * length() || !(v > 0.0)) break;
      t -= f / v;
    }
    return std::clamp(t, t0, 1.0);
  }

 private:
  double integral(double a, double b) const {
    double sum = 0.0;
    for (std::size_t i = 0; i < rule_.nodes.size(); ++i) sum += rule_.weights[i] * speed(a + (b - a) * rule_.nodes[i]);
    return (b - a) * sum;
  }
  std::vector<Vec3> P_, D1_, D2_;
  const QuadratureRule& rule_;
  double S_[kPanels + 1];
};

// The unwrapped turn of the planar tangent over [a, b] (8 sub-steps, each well below pi).
double planar_turn(const Bezier& c, double a, double b) {
  double turn = 0.0;
  Vec3 prev = c.d1(a);
  for (int k = 1; k <= 8; ++k) {
    const Vec3 next = c.d1(a + (b - a) * k / 8.0);
    turn += std::atan2(prev.x() * next.y() - prev.y() * next.x(), prev.x() * next.x() + prev.y() * next.y());
    prev = next;
  }
  return turn;
}

struct Sample {
  double s;
  Vec3 r, t, kb;  // point, unit tangent, curvature vector kappa b
  Vec3 d2;        // rotation-minimising frame vector (d3 = t x d2)
};

Sample sample_at(const Bezier& c, double s, double u) {
  const Vec3 v = c.d1(u), a = c.d2(u);
  const double sp = v.norm();
  return {s, c.point(u), v / sp, v.cross(a) / (sp * sp * sp), Vec3::Zero()};
}

// Samples at equal arc length in each segment (joints shared), the frame carried by double reflection
// (W. Wang, B. Juttler, D. Zheng, Y. Liu, "Computation of rotation minimizing frames", ACM TOG 27(1),
// 2008: fourth order).
std::vector<Sample> sample_shape(const Bezier& c, const std::vector<RodSegment>& seg, int n, std::vector<std::size_t>& begin) {
  std::vector<Sample> out;
  double s0 = 0.0, u = 0.0;
  begin.clear();
  for (const RodSegment& g : seg) {
    begin.push_back(out.empty() ? 0 : out.size() - 1);
    for (int k = out.empty() ? 0 : 1; k <= n; ++k) {
      const double s = s0 + g.length * k / n;
      u = k == 0 ? 0.0 : c.advance(u, s - out.back().s);
      out.push_back(sample_at(c, s, u));
    }
    s0 += g.length;
  }
  begin.push_back(out.size() - 1);
  out[0].d2 = Vec3::UnitY();
  for (std::size_t k = 0; k + 1 < out.size(); ++k) {
    const Vec3 v1 = out[k + 1].r - out[k].r;
    const double c1 = v1.squaredNorm();
    if (c1 == 0.0) {
      out[k + 1].d2 = out[k].d2;
      continue;
    }
    const Vec3 rL = out[k].d2 - (2.0 / c1) * v1.dot(out[k].d2) * v1, tL = out[k].t - (2.0 / c1) * v1.dot(out[k].t) * v1;
    const Vec3 v2 = out[k + 1].t - tL;
    const double c2 = v2.squaredNorm();
    out[k + 1].d2 = c2 == 0.0 ? rL : Vec3(rL - (2.0 / c2) * v2.dot(rL) * v2);
  }
  return out;
}

// Simpson mean over the segment's samples [b, e] (an even number of equal intervals).
template <class F>
Vec2 simpson_mean(std::size_t b, std::size_t e, const F& f) {
  Vec2 sum = f(b) + f(e);
  for (std::size_t k = b + 1; k < e; ++k) sum += ((k - b) % 2 == 1 ? 4.0 : 2.0) * f(k);
  return sum / (3.0 * static_cast<double>(e - b));
}

// Mean body moment of the loads along the sampled shape (see the header).
std::vector<Vec2> load_moments(const std::vector<Sample>& x, const std::vector<std::size_t>& begin, const RodLoads& l) {
  const double L = x.back().s;
  const Vec3 w = l.line_density * l.gravity, rL = x.back().r;
  std::vector<Vec3> m(x.size()), G(x.size(), Vec3::Zero());  // G(s) = int_s^L r dt
  for (std::size_t k = x.size() - 1; k-- > 0;) {  // trapezoid with its end correction (r' = t is exact): O(h^4)
    const double h = x[k + 1].s - x[k].s;
    G[k] = G[k + 1] + 0.5 * h * (x[k].r + x[k + 1].r) + h * h / 12.0 * (x[k].t - x[k + 1].t);
  }
  for (std::size_t k = 0; k < x.size(); ++k) m[k] = l.tip_moment + (rL - x[k].r).cross(l.tip_force) + (G[k] - (L - x[k].s) * x[k].r).cross(w);
  std::vector<Vec2> out;
  for (std::size_t i = 0; i + 1 < begin.size(); ++i)
    out.push_back(simpson_mean(begin[i], begin[i + 1], [&](std::size_t k) {
      return Vec2(m[k].dot(x[k].d2), m[k].dot(x[k].t.cross(x[k].d2)));
    }));
  return out;
}

std::string pa(double p) { return format_rounded(p, 6) + " Pa (" + format_rounded(p / 1e5, 4) + " bar)"; }
std::string curv(const Vec2& k, bool planar) {  // append, not operator+: GCC 12's -Wrestrict false positive (PR 105329)
  if (planar) return format_rounded(k.y(), 6).append(" 1/m");
  return std::string(1, '(').append(format_rounded(k.x(), 6)).append(", ").append(format_rounded(k.y(), 6)).append(") 1/m");
}

// The forward balance at pressures p: kappa = (M_active + m) / ((E + mean p) I).
Vec2 forward_curvature(const RodSegment& g, const std::vector<double>& p, const Vec2& m) {
  RodSegment s = g;
  for (std::size_t j = 0; j < p.size(); ++j) s.chambers[j].pressure = p[j];
  return (active_moment(s) + m) / bending_stiffness(s);
}

struct SolveContext {
  std::string name;
  bool planar;
  double L;
};

// One chamber: p along its bending axis a^ = (sin phi, -cos phi); the other component must be what the
// loads alone hold.
void solve_one(const RodSegment& g, const Vec2& k, const Vec2& m, SegmentInverse& out, std::vector<std::string>& msg, const SolveContext& c) {
  const Chamber& ch = g.chambers[0];
  const Vec2 a(std::sin(ch.angle), -std::cos(ch.angle)), perp(-a.y(), a.x());
  const double ka = k.dot(a), ma = m.dot(a), D = ch.moment_arm - g.I * ka;
  double p = g.pressure_max;
  if (D > 0.0) {
    p = (g.E * g.I * ka - ma) / D;  // [4.24], cleaned up: p = (E I kappa - m) / (Psi - I kappa)
    out.required = {p};
  }
  const double pc = std::clamp(p, g.pressure_min, g.pressure_max);
  out.pressures = {pc};
  out.achievable_curvature = forward_curvature(g, out.pressures, m);
  const double off = k.dot(perp) - m.dot(perp) / ((g.E + pc) * g.I);  // what the chamber cannot bend
  // Tolerances: the sampled equivalent curvature is good to ~2e-8 relative (docs/mechanics.md), so an
  // off-axis part below 1e-6 (|kappa| + 1/L) is round-off; a pressure within 1e-9 of the range's span
  // outside it is on the limit.
  const bool bent_off_axis = std::abs(off) > 1e-6 * (k.norm() + 1.0 / c.L);
  const bool in_range = std::abs(p - pc) <= 1e-9 * (g.pressure_max - g.pressure_min);
  out.reachable = D > 0.0 && in_range && !bent_off_axis;
  if (out.reachable) return;
  std::string why;
  if (bent_off_axis)
    why = "its curvature " + curv(k, false) + " has a component " + format_rounded(k.dot(perp), 6) +
          " 1/m about the axis perpendicular to the chamber's bending axis, which one chamber cannot produce";
  else if (D <= 0.0)
    why = "curvature " + curv(k, c.planar) + " is beyond what any pressure reaches (Psi / I = " + format_rounded(ch.moment_arm / g.I, 6) + " 1/m as p grows)";
  else
    why = "curvature " + curv(k, c.planar) + " needs " + pa(p) + ", " + (p < g.pressure_min ? "below the lower limit " + pa(g.pressure_min) : "above the limit " + pa(g.pressure_max));
  msg.push_back(c.name + ": " + why + "; achievable: " + curv(out.achievable_curvature, c.planar) + " at " + pa(pc));
}

// Three chambers: (A - I kappa 1^T / 3) p = E I kappa - m, two equations in three pressures. The
// solutions are p* + c nu (nu the null vector). The common mode c is the smallest that keeps every
// pressure at or above the lower limit, so the smallest sits at it: c >= (p_min - p*_j) / nu_j where
// nu_j > 0, c <= that where nu_j < 0 (a layout whose chambers do not all rise together), and a chamber
// with nu_j = 0 is fixed by the equations. Empty when no c keeps them all above the lower limit.
std::vector<double> three_chamber_pressures(const RodSegment& g, const Vec2& k, const Vec2& m) {
  Eigen::Matrix<double, 2, 3> M;
  for (int j = 0; j < 3; ++j) {
    const Chamber& ch = g.chambers[j];
    M.col(j) = ch.moment_arm * Vec2(std::sin(ch.angle), -std::cos(ch.angle)) - g.I * k / 3.0;
  }
  const Vec2 b = g.E * g.I * k - m;
  Vec3 nu = Vec3(M.row(0).transpose()).cross(Vec3(M.row(1).transpose()));
  if (!(nu.norm() > 0.0)) return {};
  nu.normalize();
  if (nu.sum() < 0.0) nu = -nu;
  const Eigen::Matrix2d MMt = M * M.transpose();
  const Vec3 p0 = M.transpose() * MMt.ldlt().solve(b);  // least-norm particular solution
  const double span = std::max(1.0, g.pressure_max - g.pressure_min), tiny = 1e-12;
  double lo = -INFINITY, hi = INFINITY;
  for (int j = 0; j < 3; ++j) {
    const double bound = (g.pressure_min - p0[j]) / nu[j];
    if (nu[j] > tiny) lo = std::max(lo, bound);
    else if (nu[j] < -tiny) hi = std::min(hi, bound);
    else if (p0[j] < g.pressure_min - 1e-9 * span) return {};
  }
  if (!(lo <= hi + 1e-9 * span) || !std::isfinite(lo)) return {};
  const Vec3 p = p0 + lo * nu;
  return {p[0], p[1], p[2]};
}

void solve_three(const RodSegment& g, const Vec2& k, const Vec2& m, SegmentInverse& out, std::vector<std::string>& msg, const SolveContext& c) {
  const auto maxp = [](const std::vector<double>& p) { return *std::max_element(p.begin(), p.end()); };
  const double tol = 1e-9 * (g.pressure_max - g.pressure_min);
  const auto clamp_all = [&](std::vector<double> p) {
    for (double& x : p) x = std::clamp(x, g.pressure_min, g.pressure_max);
    return p;
  };
  out.required = three_chamber_pressures(g, k, m);
  if (!out.required.empty() && maxp(out.required) <= g.pressure_max + tol) {
    out.pressures = clamp_all(out.required);
    out.achievable_curvature = k;
    return;
  }
  // The largest fraction t of the curvature (same direction) that the range allows, by bisection.
  std::vector<double> best = three_chamber_pressures(g, Vec2::Zero(), m);
  if (best.empty() && m.norm() == 0.0) {
    out.reachable = false;
    out.pressures = {g.pressure_min, g.pressure_min, g.pressure_min};
    out.achievable_curvature = forward_curvature(g, out.pressures, m);
    msg.push_back(c.name + ": no pressures within the range hold even the straight shape with this chamber layout; left at the lower limit");
    return;
  }
  double lo = 0.0, hi = 1.0;
  if (best.empty() || maxp(best) > g.pressure_max + tol) {
    best = {g.pressure_min, g.pressure_min, g.pressure_min};
    hi = 0.0;
  }
  for (int it = 0; it < 60 && hi > 0.0; ++it) {
    const double t = 0.5 * (lo + hi);
    const std::vector<double> p = three_chamber_pressures(g, t * k, m);
    if (!p.empty() && maxp(p) <= g.pressure_max + tol) lo = t, best = p;
    else hi = t;
  }
  out.reachable = false;
  out.pressures = clamp_all(best);
  out.achievable_curvature = forward_curvature(g, out.pressures, m);
  const std::string need = out.required.empty() ? "is beyond what the chambers reach within their range"
                                                : "needs up to " + pa(maxp(out.required)) + ", above the limit " + pa(g.pressure_max);
  msg.push_back(c.name + ": curvature " + curv(k, false) + " " + need + "; achievable: " + curv(out.achievable_curvature, false));
}

void solve_passive(const RodSegment& g, const Vec2& k, const Vec2& m, SegmentInverse& out, std::vector<std::string>& msg, const SolveContext& c) {
  out.achievable_curvature = m / (g.E * g.I);
  out.reachable = (k - out.achievable_curvature).norm() <= 1e-9 * (k.norm() + 1.0 / c.L);
  if (!out.reachable)
    msg.push_back(c.name + ": a passive segment cannot take curvature " + curv(k, c.planar) + "; under the loads it takes " + curv(out.achievable_curvature, c.planar));
}

std::optional<Error> check_shape(const std::vector<Vec3>& P, const Bezier& c, double L) {
  if (P.size() < 2) return Error{"control_points", std::to_string(P.size()) + " points", "must hold at least 2 points"};
  for (std::size_t i = 0; i < P.size(); ++i)
    if (!P[i].allFinite()) return Error{"control_points[" + std::to_string(i) + "]", "", "must be finite"};
  if (P[0].norm() > 1e-9 * L) return Error{"control_points[0]", format_vec(P[0]), "must be the rod's base, the origin"};
  if (!(c.length() > 0.0)) return Error{"control_points", "", "describe a single point (a curve of zero length)"};
  const Vec3 d = P[1] - P[0];
  if (!(d.norm() > 0.0) || d.normalized().dot(Vec3::UnitX()) < 1.0 - 5e-13)
    return Error{"control_points[1]", format_vec(P[1]), "must lie on the +x axis beyond the base (the clamp's tangent is +x)"};
  // no cusp or stationary point: the speed's minimum stays positive. Sampled, then each sampled local
  // minimum refined by golden section (a cusp between samples is a sharp dip that sampling alone misses).
  constexpr int n = 32;
  std::array<double, n + 1> v;
  for (int k = 0; k <= n; ++k) v[k] = c.speed(double(k) / n);
  const double vmax = *std::max_element(v.begin(), v.end());
  for (int k = 0; k <= n; ++k) {
    if ((k > 0 && v[k] > v[k - 1]) || (k < n && v[k] > v[k + 1]) || v[k] > 0.25 * vmax) continue;  // a deep dip only
    double a = std::max(0.0, double(k - 1) / n), b = std::min(1.0, double(k + 1) / n), vmin = v[k], at = double(k) / n;
    for (int it = 0; it < 30; ++it) {
      const double x1 = b - 0.618033988749895 * (b - a), x2 = a + 0.618033988749895 * (b - a), f1 = c.speed(x1), f2 = c.speed(x2);
      if (f1 < f2) b = x2;
      else a = x1;
      if (std::min(f1, f2) < vmin) vmin = std::min(f1, f2), at = f1 < f2 ? x1 : x2;
    }
    if (vmin <= 1e-6 * vmax)
      return Error{"control_points", "zero speed near t = " + format_rounded(at, 3), "must describe a regular curve (no cusp or stationary point)"};
  }
  if (std::abs(c.length() - L) > 1e-6 * L)
    return Error{"control_points", "arc length " + format_rounded(c.length()) + " m",
                 "must equal the segments' total length " + format_rounded(L) + " m (to 1e-6 relative)"};
  return std::nullopt;
}

// Pressures of every segment from its equivalent curvature and load moment, from the tip: the
// cumulative model adds the distal segments' commanded active moments.
void solve_pressures(const std::vector<RodSegment>& seg, MomentModel model, double L, InverseSolution& sol) {
  sol.messages.clear();
  sol.achievable = true;
  Vec2 distal = Vec2::Zero();
  for (std::size_t i = seg.size(); i-- > 0;) {
    SegmentInverse& out = sol.segments[i];
    out.required.clear(), out.pressures.clear(), out.reachable = true;
    const SolveContext ctx{"segments[" + std::to_string(i) + "]", sol.planar, L};
    const Vec2 m = out.load_moment + (model == MomentModel::cumulative ? distal : Vec2::Zero());
    switch (seg[i].chambers.size()) {
      case 0: solve_passive(seg[i], out.equivalent_curvature, m, out, sol.messages, ctx); break;
      case 1: solve_one(seg[i], out.equivalent_curvature, m, out, sol.messages, ctx); break;
      default: solve_three(seg[i], out.equivalent_curvature, m, out, sol.messages, ctx); break;
    }
    sol.achievable = sol.achievable && out.reachable;
    RodSegment commanded = seg[i];
    for (std::size_t j = 0; j < out.pressures.size(); ++j) commanded.chambers[j].pressure = out.pressures[j];
    distal += active_moment(commanded);
  }
  std::reverse(sol.messages.begin(), sol.messages.end());  // base first
}

// The load moment along the desired shape is a first guess: under the commanded pressures the rod
// bends differently and carries a different load moment. Solve for the load moments x (each segment's
// mean body moment, about d3 only for a planar shape) with x = m_rod(pressures(x)), the forward rod's
// RodSolution::segment_load_moment, by Newton with a forward-difference Jacobian and a halving line
// search. (A plain fixed-point iteration diverges: under a heavy arm's own weight its gain exceeds 1.)
// At the root the forward model reproduces every equivalent curvature exactly, loads included.
void compensate_along_the_rod(const std::vector<RodSegment>& seg, const RodLoads& loads, const InverseOptions& o, double L,
                              InverseSolution& sol) {
  const Vec3 w = loads.line_density * loads.gravity;
  const double scale = loads.tip_moment.norm() + L * loads.tip_force.norm() + L * L * w.norm();
  const int per = sol.planar ? 1 : 2, n = per * static_cast<int>(seg.size());
  RodOptions fo;
  fo.model = o.model;
  fo.steps_per_segment = o.forward_steps;
  std::string failure;
  const auto set = [&](const Eigen::VectorXd& x) {
    for (std::size_t i = 0; i < seg.size(); ++i)
      sol.segments[i].load_moment = sol.planar ? Vec2(0.0, x[i]) : Vec2(x[2 * i], x[2 * i + 1]);
    solve_pressures(seg, o.model, L, sol);
  };
  const auto F = [&](const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    set(x);
    ++sol.load_iterations;
    Result<RodSolution> rod = solve_rod(with_pressures(seg, sol), loads, fo);
    if (!rod && fo.initial_base_moment) {  // the warm start missed: from scratch
      fo.initial_base_moment.reset();
      rod = solve_rod(with_pressures(seg, sol), loads, fo);
    }
    if (!rod) {
      failure = rod.error().message();
      return false;
    }
    fo.initial_base_moment = rod->base_moment;  // the next solves are small perturbations of this one
    f.resize(n);
    for (std::size_t i = 0; i < seg.size(); ++i) {
      const Vec3& m = rod->segment_load_moment[i];
      if (sol.planar) f[i] = m.z() - x[i];
      else f[2 * i] = m.y() - x[2 * i], f[2 * i + 1] = m.z() - x[2 * i + 1];
    }
    return true;
  };
  Eigen::VectorXd x(n), f, g;
  for (std::size_t i = 0; i < seg.size(); ++i) {
    if (sol.planar) x[i] = sol.segments[i].load_moment.y();
    else x[2 * i] = sol.segments[i].load_moment.x(), x[2 * i + 1] = sol.segments[i].load_moment.y();
  }
  const double tol = 1e-10 * scale, h = 1e-6 * scale;
  bool ok = F(x, f);
  const bool evaluated = ok;  // f is the residual at x from here on (a failed trial leaves both as they were)
  for (int it = 0; ok && f.lpNorm<Eigen::Infinity>() > tol && it < o.load_iterations; ++it) {
    Eigen::MatrixXd J(n, n);
    for (int k = 0; k < n && ok; ++k) {
      Eigen::VectorXd xk = x;
      xk[k] += h;
      ok = F(xk, g);
      if (ok) J.col(k) = (g - f) / h;
    }
    if (!ok) break;
    Eigen::VectorXd step = J.fullPivLu().solve(-f);
    if (!step.allFinite()) break;
    bool better = false;
    for (int halvings = 0; halvings < 20 && ok; ++halvings, step *= 0.5) {
      ok = F(x + step, g);
      if (ok && g.norm() < f.norm()) {
        x += step, f = g, better = true;
        break;
      }
    }
    if (!better) break;
  }
  set(x);  // the state of the best iterate (a Jacobian column may have been the last evaluation)
  // Judged after the last step too: a root reached by the last allowed step is converged.
  sol.load_converged = evaluated && f.lpNorm<Eigen::Infinity>() <= tol;
  sol.load_compensation = sol.load_converged ? LoadCompensation::converged : LoadCompensation::not_converged;
  if (sol.load_converged) return;
  if (!failure.empty() && !ok) {
    sol.messages.push_back("load compensation: the forward model failed (" + failure + "); the pressures compensate the load along the best shape found");
  } else {
    sol.messages.push_back("load compensation: the rod's load moment did not settle (residual " + format_rounded(f.lpNorm<Eigen::Infinity>()) +
                           " N m after " + std::to_string(sol.load_iterations) + " forward solves); the best iterate is used");
  }
}

}  // namespace

Result<InverseSolution> inverse_pressures(const std::vector<Vec3>& P, const std::vector<RodSegment>& seg, const RodLoads& loads,
                                          const InverseOptions& o) {
  if (auto e = validate_segments(seg)) return *e;
  if (auto e = validate_loads(loads)) return *e;
  for (std::size_t i = 0; i < seg.size(); ++i)
    if (seg[i].chambers.size() == 2 || seg[i].chambers.size() > 3)
      return Error{"segments[" + std::to_string(i) + "].chambers", std::to_string(seg[i].chambers.size()) + " chambers",
                   "the inverse model takes 0, 1 or 3 chambers per segment"};
  if (o.load_iterations < 0) return Error{"load_iterations", std::to_string(o.load_iterations), "must be >= 0"};
  if (o.samples_per_segment < 2 || o.samples_per_segment % 2)
    return Error{"samples_per_segment", std::to_string(o.samples_per_segment), "must be even and >= 2"};
  double L = 0.0;
  for (const RodSegment& g : seg) L += g.length;
  if (P.size() < 2) return Error{"control_points", std::to_string(P.size()) + " points", "must hold at least 2 points"};
  const Bezier c(P);
  if (auto e = check_shape(P, c, L)) return *e;

  InverseSolution sol;
  sol.length = c.length();
  sol.segments.resize(seg.size());
  bool planar = true;
  for (const Vec3& p : P) planar = planar && std::abs(p.z()) <= 1e-12 * L;
  const bool loaded = o.compensate_load && (loads.tip_force.norm() > 0 || loads.tip_moment.norm() > 0 || loads.line_density * loads.gravity.norm() > 0);
  const Vec3 w = loads.line_density * loads.gravity;
  const bool in_plane_loads = loads.tip_force.z() == 0.0 && w.z() == 0.0 && loads.tip_moment.x() == 0.0 && loads.tip_moment.y() == 0.0;
  // A planar problem: the shape in the xy-plane and (when they count) the loads too; only then is every
  // curvature and load moment about z alone.
  sol.planar = planar && (!loaded || in_plane_loads);
  if (planar && !loaded) {  // exact: the mean signed curvature is the tangent's turn over the arc
    double s0 = 0.0, u0 = 0.0;
    for (std::size_t i = 0; i < seg.size(); ++i) {
      const double u1 = i + 1 == seg.size() ? 1.0 : c.param(s0 + seg[i].length);
      sol.segments[i].equivalent_curvature = Vec2(0.0, planar_turn(c, u0, u1) / seg[i].length);
      s0 += seg[i].length, u0 = u1;
    }
  } else {
    std::vector<std::size_t> begin;
    const std::vector<Sample> x = sample_shape(c, seg, o.samples_per_segment, begin);
    for (std::size_t i = 0; i < seg.size(); ++i)
      sol.segments[i].equivalent_curvature = simpson_mean(begin[i], begin[i + 1], [&](std::size_t k) {
        return Vec2(x[k].kb.dot(x[k].d2), x[k].kb.dot(x[k].t.cross(x[k].d2)));
      });
    if (loaded) {
      const std::vector<Vec2> m = load_moments(x, begin, loads);
      for (std::size_t i = 0; i < seg.size(); ++i) sol.segments[i].load_moment = m[i];
    }
  }
  solve_pressures(seg, o.model, L, sol);
  if (!o.compensate_load) {
    sol.load_compensation = LoadCompensation::off;
  } else if (!loaded) {  // no load: its moment is zero along every shape, the compensation's root exactly
    sol.load_compensation = LoadCompensation::no_load;
    sol.load_converged = true;
  } else if (o.load_iterations == 0) {
    sol.load_compensation = LoadCompensation::one_pass;
  } else {
    compensate_along_the_rod(seg, loads, o, L, sol);
    if (!sol.load_converged) sol.achievable = false;  // the pressures do not give the shape under the loads
  }
  return sol;
}

const char* load_compensation_name(LoadCompensation c) {
  switch (c) {
    case LoadCompensation::off: return "off";
    case LoadCompensation::no_load: return "no_load";
    case LoadCompensation::one_pass: return "one_pass";
    case LoadCompensation::converged: return "converged";
    case LoadCompensation::not_converged: return "not_converged";
  }
  return "off";
}

std::vector<Vec3> bezier_points_at_arc_lengths(const std::vector<Vec3>& P, const std::vector<double>& s) {
  std::vector<Vec3> out;
  if (P.empty()) return out;
  const Bezier c(P);
  out.reserve(s.size());
  for (double x : s) out.push_back(c.point(c.param(x)));
  return out;
}

std::vector<RodSegment> with_pressures(std::vector<RodSegment> seg, const InverseSolution& inv) {
  for (std::size_t i = 0; i < seg.size() && i < inv.segments.size(); ++i)
    for (std::size_t j = 0; j < seg[i].chambers.size() && j < inv.segments[i].pressures.size(); ++j)
      seg[i].chambers[j].pressure = inv.segments[i].pressures[j];
  return seg;
}

}  // namespace ph
