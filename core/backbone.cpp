#include "core/backbone.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/bernstein.hpp"
#include <Eigen/Dense>

#include "core/gauss_lobatto.hpp"

namespace ph {
namespace {

// Rodrigues: v turned by angle a about the unit axis k.
Vec3 turned(const Vec3& v, const Vec3& k, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return c * v + s * k.cross(v) + (1.0 - c) * k.dot(v) * k;
}

// The chord of a circular piece of length ds turning by a, from direction t about k.
Vec3 chord(const Vec3& t, const Vec3& k, double a, double ds) {
  if (a < 1e-8) return ds * turned(t, k, 0.5 * a);  // sinc(a / 2) = 1 to round-off
  return (2.0 * std::sin(0.5 * a) / a * ds) * turned(t, k, 0.5 * a);
}

}  // namespace

double BackboneOptions::kappa_at(double s) const {
  if (kappa_profile.size() < 2) return kappa_max;
  const double x = std::clamp(s / length, 0.0, 1.0) * (kappa_profile.size() - 1);
  const std::size_t j = std::min(static_cast<std::size_t>(x), kappa_profile.size() - 2);
  return kappa_profile[j] + (x - j) * (kappa_profile[j + 1] - kappa_profile[j]);
}

Backbone sliding_mode_backbone(const Vec3& base, const Vec3& direction, const PotentialField& field,
                               const BackboneOptions& o) {
  Backbone b;
  const int n = o.steps;
  b.length = o.length, b.ds = o.length / n;
  b.points.reserve(n + 1), b.tangents.reserve(n + 1), b.axis.reserve(n), b.turn.reserve(n);
  Vec3 p = base, T = direction.normalized();
  const auto gradient = [&](const Vec3& x, int i) {  // the field, plus the arm's own points (if asked)
    Vec3 gr = potential_gradient(x, field);
    if (o.self_avoidance) {
      const SelfAvoidance& sa = *o.self_avoidance;
      const int gap = std::max(1, static_cast<int>(std::ceil(3.0 * (2.0 * sa.radius + sa.influence) / b.ds)));
      for (int j = 0; j + gap <= i; j += 4)
        gr += repulsive_gradient(x, Obstacle{b.points[j], 2.0 * sa.radius, sa.influence, Vec3::Zero()}, o.k_rep);
    }
    return gr;
  };
  Vec3 g = gradient(p, 0);
  int holds = 0, checked = 0;
  const bool constant = o.kappa_profile.size() < 2;
  const double turn0 = o.kappa_max * b.ds;
  const double sin_half_max = std::sin(0.5 * turn0), cos_half_max = std::cos(0.5 * turn0);
  const auto rotated = [](const Vec3& v, const Vec3& k, double c, double sn) {  // Rodrigues, given cos and sin
    return Vec3(c * v + sn * k.cross(v) + (1.0 - c) * k.dot(v) * k);
  };
  for (int i = 0;; ++i) {
    b.points.push_back(p), b.tangents.push_back(T);
    const double kappa = constant ? o.kappa_max : o.kappa_at((i + 0.5) * b.ds);
    const double max_turn = kappa * b.ds;
    const double gn = g.norm();
    const Vec3 sigma = gn * T + g;  // [3.53]
    b.sigma.push_back(sigma.norm()), b.lyapunov.push_back(sigma.squaredNorm());
    if (i == n) break;
    // turn toward T_d = -g / |g| by at most kappa_max ds [3.54]
    Vec3 axis = Vec3::UnitZ().cross(T);
    double a = 0.0;
    if (gn > 0.0) {
      const Vec3 td = -g / gn;
      const Vec3 c = T.cross(td);
      const double angle = std::atan2(c.norm(), T.dot(td));
      if (c.norm() > 1e-15) axis = c.normalized();
      else if (angle > 1.0) axis = T.unitOrthogonal();  // antiparallel: any normal turns it
      a = std::min(max_turn, angle);
    }
    if (axis.norm() < 0.5) axis = T.unitOrthogonal();
    else axis.normalize();
    b.axis.push_back(axis), b.turn.push_back(a);
    b.max_curvature = std::max(b.max_curvature, a / b.ds);
    // the arc of angle a: one sincos of a / 2 per step (and none where the turn saturates at kappa_max ds)
    const bool saturated = constant && a == max_turn;
    const double s2 = saturated ? sin_half_max : std::sin(0.5 * a), c2 = saturated ? cos_half_max : std::cos(0.5 * a);
    const Vec3 bisector = rotated(T, axis, c2, s2);
    p += (a < 1e-8 ? b.ds : 2.0 * s2 / a * b.ds) * bisector;
    T = rotated(T, axis, 1.0 - 2.0 * s2 * s2, 2.0 * s2 * c2).normalized();
    const Vec3 g_next = gradient(p, i + 1);
    // [3.56] with Psi from the change of grad Phi over the step
    const Vec3 psi = ((g_next.norm() - gn) / b.ds) * b.tangents.back() + (g_next - g) / b.ds;
    ++checked;
    if (gn * kappa > psi.norm()) ++holds;
    else if (!b.existence_fails_at) b.existence_fails_at = i * b.ds;
    g = g_next;
  }
  b.existence_fraction = checked ? static_cast<double>(holds) / checked : 1.0;
  return b;
}

namespace {
void locate(const Backbone& b, double s, int& i, double& u) {
  const int n = static_cast<int>(b.turn.size());
  const double x = std::clamp(s / b.ds, 0.0, static_cast<double>(n));
  i = std::min(static_cast<int>(x), n - 1);
  u = x - i;
}
}  // namespace

Vec3 backbone_tangent(const Backbone& b, double s) {
  int i;
  double u;
  locate(b, s, i, u);
  return turned(b.tangents[i], b.axis[i], u * b.turn[i]);
}

Vec3 backbone_point(const Backbone& b, double s) {
  int i;
  double u;
  locate(b, s, i, u);
  return b.points[i] + chord(b.tangents[i], b.axis[i], u * b.turn[i], u * b.ds);
}

namespace {

// The arc length s(xi) of a curve (Bernstein coefficients, math-spec 2) and its inverse by safeguarded
// Newton (s is increasing), reusing the coefficients across calls.
struct ArcLength {
  std::vector<double> sigma, cum;
  PowerPoly<double> speed, length;
  explicit ArcLength(const PhCurve& c) : sigma(speed_coefficients(c.preimage)), cum(cumulative(sigma)), speed(sigma), length(cum) {}
  static std::vector<double> cumulative(const std::vector<double>& sig) {
    std::vector<double> cum{0.0};
    for (double v : sig) cum.push_back(cum.back() + v / sig.size());
    return cum;
  }
  double parameter(double s, double start) const {
    double lo = 0.0, hi = 1.0, xi = start >= 0.0 ? start : s / cum.back();
    for (int it = 0; it < 50; ++it) {
      const double f = length(xi) - s;
      if (std::abs(f) <= 1e-14 * cum.back()) return xi;  // at round-off
      if (f > 0.0) hi = xi;
      else lo = xi;
      const double d = speed(xi);
      double next = d > 0.0 ? xi - f / d : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (std::abs(next - xi) <= 4e-16) return next;
      xi = next;
    }
    return xi;
  }
};
}  // namespace

double parameter_at_arc_length(const PhCurve& c, double s, double start) { return ArcLength(c).parameter(s, start); }

namespace {

// The septic PH curve of length L nearest the backbone: Levenberg-Marquardt over the 16 coefficients of
// its cubic preimage on the residuals p(xi_s) - p_backbone(L xi_s), xi_s = s / 16, s = 1..16 (p(0) is the
// base by construction), from `start`. Fitting at xi = s / L also asks for a nearly uniform speed, which
// keeps the curve from wiggling between the samples. After every step A is rescaled by sqrt(L / length)
// (the length is quadratic in A), so the curve has length L exactly.
// In closed form: the hodograph's Bernstein coefficients are h_k = sum_{i+j=k} c_ij A_i * A_j with
// c_ij = C(3,i) C(3,j) / C(6,k) and * the symmetric product [A.6], the control points P_{k+1} = P_k + h_k / 7,
// so p(xi) = p_0 + sum_{i,j} c_ij W_{i+j}(xi) A_i * A_j, W_k(xi) = (1/7) sum_{m>k} B^7_m(xi): the Jacobian
// column of component e_c of A_m is 2 sum_j c_mj W_{m+j}(xi) e_c * A_j. The length is (1/7) sum c_ij <A_i, A_j>.
constexpr int kFitSamples = 16;
// The curvature bound [3.46] on the fitted curve: at xi_m = m / (kBoundSamples - 1) the hodograph is
// h(xi) = sum_{i,j} c_ij B^6_{i+j}(xi) A_i * A_j and h'(xi) likewise with B^6'_{i+j}; kappa = |h x h'| / |h|^3.
constexpr int kBoundSamples = 33;
struct FitTables {
  double G[kFitSamples][4][4];  // c_ij W_{i+j}(xi_s)
  double c[4][4];
  double H1[kBoundSamples][4][4], H2[kBoundSamples][4][4];  // c_ij B^6_{i+j}(xi_m), c_ij B^6'_{i+j}(xi_m)
  double B6[kBoundSamples][7], D6[kBoundSamples][7];         // B^6_k(xi_m), B^6_k'(xi_m)
};
const FitTables& fit_tables() {
  static const FitTables t = [] {
    FitTables f{};
    const double C3[4] = {1, 3, 3, 1}, C6[7] = {1, 6, 15, 20, 15, 6, 1};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) f.c[i][j] = C3[i] * C3[j] / C6[i + j];
    for (int s = 0; s < kFitSamples; ++s) {
      const double xi = (s + 1.0) / kFitSamples;
      double W[7];
      for (int k = 0; k < 7; ++k) {
        W[k] = 0.0;
        for (int m = k + 1; m <= 7; ++m) W[k] += bernstein(7, m, xi) / 7.0;
      }
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) f.G[s][i][j] = f.c[i][j] * W[i + j];
    }
    for (int m = 0; m < kBoundSamples; ++m) {
      const double xi = static_cast<double>(m) / (kBoundSamples - 1);
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          const int k = i + j;  // d/dxi B^6_k = 6 (B^5_{k-1} - B^5_k)
          const double d = 6.0 * ((k > 0 ? bernstein(5, k - 1, xi) : 0.0) - (k < 6 ? bernstein(5, k, xi) : 0.0));
          f.H1[m][i][j] = f.c[i][j] * bernstein(6, k, xi), f.H2[m][i][j] = f.c[i][j] * d;
          f.B6[m][k] = bernstein(6, k, xi), f.D6[m][k] = d;
        }
    }
    return f;
  }();
  return t;
}

// The curvature residuals: w L^2 max(0, kappa(xi_m) - kappa_b(L xi_m)) at the bound's samples (a squared
// hinge: zero, with zero Jacobian rows, where the bound holds), with their Jacobian in closed form:
// d kappa = n.(dh x h' + h x dh') / (|n| |h|^3) - 3 kappa (h.dh) / |h|^2, n = h x h', and
// d h / d(e_c of A_q) = 2 sum_j H1_qj e_c * A_j (likewise h' with H2).
constexpr double kBoundWeight = 3.0;
constexpr double kLengthWeight = 10.0;
struct BoundResiduals {
  Eigen::Matrix<double, kBoundSamples, 1> r = Eigen::Matrix<double, kBoundSamples, 1>::Zero();
  bool active = false;
};
BoundResiduals bound_residuals(const std::vector<Quat>& a, const Vec3 (&st)[4][4], const double* kappa_b, double L,
                               Eigen::Matrix<double, kBoundSamples, 16>* J) {
  const FitTables& T = fit_tables();
  BoundResiduals out;
  const Quat basis[4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  Vec3 e_star[4][4];
  if (J) {
    J->setZero();
    for (int c = 0; c < 4; ++c)
      for (int j = 0; j < 4; ++j) e_star[c][j] = star(basis[c], a[j]);
  }
  Vec3 hk[7];  // the hodograph's Bernstein coefficients h_k = sum_{i+j=k} c_ij A_i * A_j
  for (Vec3& v : hk) v = Vec3::Zero();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) hk[i + j] += T.c[i][j] * st[i][j];
  for (int m = 0; m < kBoundSamples; ++m) {
    Vec3 h = Vec3::Zero(), h2 = Vec3::Zero();
    for (int k = 0; k < 7; ++k) h += T.B6[m][k] * hk[k], h2 += T.D6[m][k] * hk[k];
    const Vec3 n = h.cross(h2);
    const double hn = h.norm(), nn = n.norm();
    if (hn < 1e-300 || nn < 1e-300) continue;
    const double kappa = nn / (hn * hn * hn);
    if (kappa <= kappa_b[m]) continue;
    out.active = true;
    out.r(m) = kBoundWeight * L * L * (kappa - kappa_b[m]);
    if (!J) continue;
    for (int q = 0; q < 4; ++q)
      for (int c = 0; c < 4; ++c) {
        Vec3 dh = Vec3::Zero(), dh2 = Vec3::Zero();
        for (int j = 0; j < 4; ++j) dh += (2.0 * T.H1[m][q][j]) * e_star[c][j], dh2 += (2.0 * T.H2[m][q][j]) * e_star[c][j];
        const double dk = n.dot(dh.cross(h2) + h.cross(dh2)) / (nn * hn * hn * hn) - 3.0 * kappa * h.dot(dh) / (hn * hn);
        (*J)(m, 4 * q + c) = kBoundWeight * L * L * dk;
      }
  }
  return out;
}

std::vector<Quat> fit_septic(const Backbone& b, std::vector<Quat> a, const BackboneOptions& bound) {
  const FitTables& T = fit_tables();
  const double L = b.length;
  Vec3 target[kFitSamples];
  for (int s = 0; s < kFitSamples; ++s) target[s] = backbone_point(b, L * (s + 1) / kFitSamples) - b.points.front();
  double kappa_b[kBoundSamples];  // at s = L xi: the fit asks for a nearly uniform speed
  for (int m = 0; m < kBoundSamples; ++m) kappa_b[m] = bound.kappa_at(L * m / (kBoundSamples - 1.0));
  const auto rescale = [&](std::vector<Quat>& x) {
    double len = 0.0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) len += T.c[i][j] * dot(x[i], x[j]) / 7.0;
    if (len > 0.0)
      for (Quat& q : x) q = std::sqrt(L / len) * q;
  };
  constexpr int kRows = 3 * kFitSamples + kBoundSamples;
  using Residual = Eigen::Matrix<double, kRows, 1>;
  const auto products = [](const std::vector<Quat>& x, Vec3 (&st)[4][4]) {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) st[i][j] = star(x[i], x[j]);
  };
  const auto residual = [&](const std::vector<Quat>& x, Eigen::Matrix<double, kBoundSamples, 16>* Jb) {
    Vec3 st[4][4];
    products(x, st);
    Residual r;
    for (int s = 0; s < kFitSamples; ++s) {
      Vec3 p = -target[s];
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) p += T.G[s][i][j] * st[i][j];
      r.segment<3>(3 * s) = p;
    }
    r.tail<kBoundSamples>() = bound_residuals(x, st, kappa_b, L, Jb).r;
    return r;
  };
  const Quat basis[4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  rescale(a);
  Residual r = residual(a, nullptr);
  double mu = 1e-4;
  for (int it = 0; it < 12; ++it) {  // from the previous step's curve it converges in a few
    Vec3 e_star[4][4];  // e_c * A_j
    for (int c = 0; c < 4; ++c)
      for (int j = 0; j < 4; ++j) e_star[c][j] = star(basis[c], a[j]);
    Eigen::Matrix<double, 3 * kFitSamples, 16> J;  // the positions' rows
    for (int s = 0; s < kFitSamples; ++s)
      for (int m = 0; m < 4; ++m)
        for (int c = 0; c < 4; ++c) {
          Vec3 d = Vec3::Zero();
          for (int j = 0; j < 4; ++j) d += (2.0 * T.G[s][m][j]) * e_star[c][j];
          J.block<3, 1>(3 * s, 4 * m + c) = d;
        }
    Eigen::Matrix<double, kBoundSamples, 16> Jb;
    Vec3 st[4][4];
    products(a, st);
    const bool bound_active = bound_residuals(a, st, kappa_b, L, &Jb).active;
    // The length's gradient, d len / d(e_c of A_m) = (2/7) sum_j c_mj (A_j)_c, as a stiff row of the normal
    // equations: the step keeps the length to first order, so the rescaling after it (which shrinks or
    // grows the curve and with it every curvature) does not undo what the step did for the bound.
    Eigen::Matrix<double, 1, 16> Jl;
    for (int m = 0; m < 4; ++m) {
      Quat g{};
      for (int j = 0; j < 4; ++j) g = g + (2.0 / 7.0 * T.c[m][j]) * a[j];
      Jl.segment<4>(4 * m) << g.w, g.x, g.y, g.z;
    }
    // the bound's rows only where it is active (their rows and residuals are zero elsewhere)
    Eigen::Matrix<double, 16, 16> H = J.transpose().lazyProduct(J) +
                                      (kLengthWeight * kLengthWeight) * Jl.transpose() * Jl;
    Eigen::Matrix<double, 16, 1> grad = J.transpose() * r.head<3 * kFitSamples>();
    if (bound_active)
      for (int m = 0; m < kBoundSamples; ++m)
        if (r(3 * kFitSamples + m) != 0.0) H += Jb.row(m).transpose() * Jb.row(m), grad += Jb.row(m).transpose() * r(3 * kFitSamples + m);
    bool improved = false, converged = false;
    for (int tries = 0; tries < 6 && !improved; ++tries) {
      const Eigen::Matrix<double, 16, 1> step =
          -(H + mu * (H.diagonal().maxCoeff() + 1e-300) * Eigen::Matrix<double, 16, 16>::Identity()).ldlt().solve(grad);
      std::vector<Quat> trial = a;
      for (int j = 0; j < 4; ++j) trial[j] = trial[j] + Quat{step(4 * j), step(4 * j + 1), step(4 * j + 2), step(4 * j + 3)};
      rescale(trial);
      const Residual rt = residual(trial, nullptr);
      if (rt.squaredNorm() < r.squaredNorm()) {
        // converged when |r|^2 fell by less than 1e-4 of itself (|r| by less than 5e-5): on the presets the
        // largest ROM error moves by under 0.01 mm against 1e-6, in 32 % fewer iterations (docs/planner.md)
        converged = r.squaredNorm() - rt.squaredNorm() <= 1e-4 * r.squaredNorm();
        a = trial, r = rt, mu = std::max(mu * 0.3, 1e-10), improved = true;
      } else {
        mu *= 10.0;
      }
    }
    if (!improved || converged) break;
  }
  return a;
}

}  // namespace

CurvatureCheck rom_curvature(const PhCurve& c, const BackboneOptions& bound, double tolerance) {
  const std::vector<Vec3> h = hodograph_coefficients(c.preimage);
  const PowerPoly<Vec3> d1(h), d2(bernstein_derivative(h));
  const ArcLength arc(c);
  CurvatureCheck out;
  constexpr int kSamples = 128;
  for (int i = 0; i <= kSamples; ++i) {
    const double xi = static_cast<double>(i) / kSamples;
    const Vec3 a = d1(xi), b = d2(xi);
    const double sp = a.norm();
    const double kappa = sp > 0.0 ? a.cross(b).norm() / sp / sp / sp : std::numeric_limits<double>::infinity();
    out.max_curvature = std::max(out.max_curvature, kappa);
    out.worst_ratio = std::max(out.worst_ratio, kappa / bound.kappa_at(std::min(arc.length(xi), bound.length)));
  }
  out.ok = out.worst_ratio <= tolerance;
  return out;
}

Rom reduced_order_model(const Backbone& b, const RomHistory& previous, const BackboneOptions& bound) {
  const GaussLobattoRule& gl = gauss_lobatto_cached(5);
  Rom rom;
  rom.polygon.push_back(b.points.front());
  for (int k = 0; k < 5; ++k) {
    const double sk = b.length * 0.5 * (1.0 + gl.nodes[k]);
    rom.polygon.push_back(rom.polygon.back() + (0.5 * gl.weights[k] * b.length) * backbone_tangent(b, sk));
  }
  for (double a : b.turn) rom.backbone_energy += 0.5 * (a / b.ds) * (a / b.ds) * b.ds;
  double S = 0.0;
  for (int k = 0; k < 5; ++k) {
    S += 0.5 * gl.weights[k] * b.length;
    rom.polygon_error = std::max(rom.polygon_error, (rom.polygon[k + 1] - backbone_point(b, S)).norm());
  }
  const auto rom_error = [&](const PhCurve& c) {
    const ArcLength arc(c);
    const PowerPoly<Vec3> position(control_points(c));
    double e = 0.0, xi = 0.0;
    for (std::size_t i = 0; i < b.points.size(); ++i) {
      if (i > 0) xi = std::min(1.0, xi + b.ds / std::max(arc.speed(xi), 1e-300));  // predictor
      xi = arc.parameter(i * b.ds, xi);
      e = std::max(e, (position(xi) - b.points[i]).norm());
    }
    return e;
  };
  // The exact septic: continued from the previous step's when that was exact, else (it fails on most
  // steps of a planar backbone, and a cold solve is the dearest part of a step) a cold solve on the
  // first step and every 10th step after, the exact solution nearest the backbone.
  std::optional<SepticSolution> septic;
  if (previous.septic && previous.kind == RomKind::exact) {
    const Result<GlContinuation> g = gl_inverse_continue(rom.polygon, *previous.septic);
    if (g.ok() && g->solution) septic = *g->solution;
  } else if (!previous.septic || previous.steps_since_exact_try + 1 >= 10) {
    rom.tried_exact = true;
    GlInverseOptions fast;
    fast.fit_when_not_exact = false;  // a least-squares phase fit is not a ROM: the fitted septic below is
    const Result<GlInverse> all = gl_inverse(rom.polygon, fast);
    if (all.ok() && all->exact) {
      double best = std::numeric_limits<double>::infinity();
      for (const SepticSolution& s : all->solutions)
        if (const double e = rom_error(s.curve); e < best) best = e, septic = s;
    }
  }
  if (previous.kind == RomKind::exact) rom.tried_exact = true;
  // The septic is kept unless it bends far more than the backbone it models (10 % of the full bend's
  // energy as slack) or, being more than 0.25 % L off the backbone, the fit is closer.
  const double slack = 0.1 * 0.5 * std::pow(b.max_curvature, 2) * b.length + 1e-12 / b.length;
  rom.septic_exact = septic.has_value();
  double septic_error = std::numeric_limits<double>::infinity();
  std::optional<CurvatureCheck> septic_curvature;
  if (septic && septic->energy <= 2.0 * rom.backbone_energy + slack && (septic_curvature = rom_curvature(septic->curve, bound))->ok) {
    septic_error = rom_error(septic->curve);
    rom.curve = septic->curve, rom.control_points = septic->control_points, rom.energy = septic->energy;
    rom.error = septic_error;
    rom.max_curvature = septic_curvature->max_curvature, rom.curvature_ok = true;
    if (septic_error <= 2.5e-3 * b.length) return rom;
  }
  // Else the fitted septic (fit_septic), from the previous step's curve, or on the first step from the
  // length-constrained quintic through the backbone's end poses (the IKM of thesis 3.2). A fit that
  // bends far more than the backbone is refused like a septic would be, and that quintic is the ROM.
  const auto quintic = [&] {
    IkmProblem p;
    p.base = {b.points.front(), b.tangents.front()};
    p.tip = {b.points.back(), b.tangents.back()};
    p.length = b.length;
    const Result<IkmSolution> q = solve_ikm(p);
    return q ? elevate_preimage(q->curve.preimage)
             : elevate_preimage({star_sqrt(b.length * b.tangents.front()), Quat{}, Quat{}});  // straight
  };
  // The fit from the previous step's curve is kept when it bends no more than the backbone allows (its
  // energy, and kappa_max(s) within kRomCurvatureTolerance). Otherwise the fit from the quintic and the
  // quintic itself are tried too, and the closest to the backbone of those that do is the ROM; if none
  // does, the one least beyond the bound.
  struct Candidate {
    PhCurve curve;
    double energy = 0.0, error = 0.0;
    CurvatureCheck curvature;
    bool acceptable = false;
  };
  const auto candidate = [&](std::vector<Quat> preimage) {
    Candidate c;
    c.curve = PhCurve{b.points.front(), std::move(preimage)};
    c.energy = energy(c.curve, EnergyKind::bending, 1e-10);
    c.curvature = rom_curvature(c.curve, bound);
    c.acceptable = c.energy <= 2.0 * rom.backbone_energy + slack && c.curvature.ok;
    c.error = rom_error(c.curve);
    return c;
  };
  Candidate best = candidate(fit_septic(b, previous.septic ? *previous.septic : quintic(), bound));
  if (!best.acceptable) {
    const std::vector<Quat> q = quintic();
    for (Candidate c : {candidate(fit_septic(b, q, bound)), candidate(q)}) {
      const bool better = c.acceptable ? (!best.acceptable || c.error < best.error)
                                       : (!best.acceptable && c.curvature.worst_ratio < best.curvature.worst_ratio);
      if (better) best = c;
    }
  }
  const PhCurve& fitted = best.curve;
  const double fitted_energy = best.energy, fitted_error = best.error;
  const CurvatureCheck& fitted_curvature = best.curvature;
  if (fitted_error >= septic_error || (std::isfinite(septic_error) && !fitted_curvature.ok)) return rom;  // the septic, within the bound
  rom.curve = fitted;
  rom.error = fitted_error;
  rom.kind = RomKind::fit;
  rom.control_points = control_points(rom.curve);
  rom.energy = fitted_energy;
  rom.max_curvature = fitted_curvature.max_curvature, rom.curvature_ok = fitted_curvature.ok;
  return rom;
}

}  // namespace ph
