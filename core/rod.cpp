#include "core/rod.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/LU>

#include "core/validation.hpp"

namespace ph {

RodSegment passive_segment(double length, double E, double I) {
  RodSegment s;
  s.length = length, s.E = E, s.I = I;
  return s;
}

RodSegment single_chamber_segment(double length, double E, double I, double moment_arm, double pressure) {
  RodSegment s;
  s.length = length, s.E = E, s.I = I;
  s.chambers = {Chamber{kRodPi, moment_arm, pressure}};
  return s;
}

double mean_pressure(const RodSegment& s) {
  if (s.chambers.empty()) return 0.0;
  double p = 0.0;
  for (const Chamber& c : s.chambers) p += c.pressure;
  return p / static_cast<double>(s.chambers.size());
}

double bending_stiffness(const RodSegment& s) { return (s.E + mean_pressure(s)) * s.I; }  // [4.6]

Eigen::Vector2d active_moment(const RodSegment& s) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const Chamber& c : s.chambers) m += c.moment_arm * c.pressure * Eigen::Vector2d(std::sin(c.angle), -std::cos(c.angle));
  return m;
}

const char* moment_model_name(MomentModel m) { return m == MomentModel::local ? "local" : "cumulative"; }

std::optional<Error> validate_segments(const std::vector<RodSegment>& seg) {
  if (seg.empty()) return Error{"segments", "[]", "must hold at least one segment"};
  for (std::size_t i = 0; i < seg.size(); ++i) {
    const RodSegment& g = seg[i];
    const std::string path = "segments[" + std::to_string(i) + "]";
    if (!(g.length >= 1e-6) || !std::isfinite(g.length)) return Error{path + ".length", format_number(g.length), "must be a finite length of at least 1e-6 m"};
    if (!(g.E > 0.0) || !std::isfinite(g.E)) return Error{path + ".E", format_number(g.E), "must be a finite Young's modulus > 0 (Pa)"};
    if (!(g.I > 0.0) || !std::isfinite(g.I)) return Error{path + ".I", format_number(g.I), "must be a finite second moment > 0 (m^4)"};
    if (!(g.poisson > -1.0 && g.poisson < 0.5)) return Error{path + ".poisson", format_number(g.poisson), "must lie in (-1, 0.5)"};
    if (!std::isfinite(g.pressure_min) || !(g.E + g.pressure_min > 0.0))
      return Error{path + ".pressure_range[0]", format_number(g.pressure_min), "must be finite and above -E = " + format_number(-g.E) + " Pa (the stiffness (E + p) I must stay positive)"};
    if (!(g.pressure_max > g.pressure_min) || !std::isfinite(g.pressure_max))
      return Error{path + ".pressure_range[1]", format_number(g.pressure_max), "must be finite and above the lower limit " + format_number(g.pressure_min) + " (Pa)"};
    for (std::size_t j = 0; j < g.chambers.size(); ++j) {
      const Chamber& c = g.chambers[j];
      const std::string cp = path + ".chambers[" + std::to_string(j) + "]";
      if (!std::isfinite(c.angle)) return Error{cp + ".angle", format_number(c.angle), "must be finite (rad)"};
      if (!(c.moment_arm > 0.0) || !std::isfinite(c.moment_arm)) return Error{cp + ".moment_arm", format_number(c.moment_arm), "must be a finite Psi > 0 (m^3)"};
      if (!std::isfinite(c.pressure)) return Error{cp + ".pressure", format_number(c.pressure), "must be finite (Pa)"};
    }
    if (!(g.E + mean_pressure(g) > 0.0))
      return Error{path + (g.chambers.size() > 1 ? ".pressures" : ".pressure"), format_number(mean_pressure(g)) + (g.chambers.size() > 1 ? " (their mean)" : ""),
                   "must be above -E = " + format_number(-g.E) + " Pa (the stiffness (E + p) I must stay positive)"};
  }
  return std::nullopt;
}

std::optional<Error> validate_loads(const RodLoads& l) {
  const auto finite = [](const Vec3& v) { return v.allFinite(); };
  if (!finite(l.tip_force)) return Error{"tip_force", "", "must be finite (N)"};
  if (!finite(l.tip_moment)) return Error{"tip_moment", "", "must be finite (N m)"};
  if (!finite(l.gravity)) return Error{"gravity", "", "must be finite (m/s^2)"};
  if (!(l.line_density >= 0.0) || !std::isfinite(l.line_density))
    return Error{"line_density", format_number(l.line_density), "must be finite and >= 0 (kg/m)"};
  return std::nullopt;
}

namespace {

const Error kNoConvergence{"loads", "", "the shooting on the base moment did not converge (the loads or pressures may be beyond what this rod carries)"};

// Active moment of every segment on (d2, d3), by model.
std::vector<Eigen::Vector2d> active_moments(const std::vector<RodSegment>& seg, MomentModel model) {
  std::vector<Eigen::Vector2d> a(seg.size());
  for (std::size_t i = seg.size(); i-- > 0;) {
    a[i] = active_moment(seg[i]);
    if (model == MomentModel::cumulative && i + 1 < seg.size()) a[i] += a[i + 1];
  }
  return a;
}

double total_length(const std::vector<RodSegment>& seg) {
  double L = 0.0;
  for (const RodSegment& g : seg) L += g.length;
  return L;
}

// The moment scale the shooting residual is measured against.
double moment_scale(const RodLoads& l, double L) {
  const Vec3 w = l.line_density * l.gravity;
  return l.tip_moment.norm() + L * l.tip_force.norm() + L * L * w.norm() + 1e-300;
}

// ---------------------------------------------------------------- planar ----------------------------------

// The tangent is carried as the unit vector (c, s) = (cos theta, sin theta), rotated by the curvature:
// (c, s)' = kappa (-s, c). No trigonometry in the inner loop; theta is integrated alongside
// (theta' = kappa) for the output, and (c, s) renormalised after each step.
struct Planar {
  double x, y, c, s, theta, m, mi;  // mi = int m ds
};
Planar add(const Planar& a, const Planar& d, double h) {
  return {a.x + h * d.x, a.y + h * d.y, a.c + h * d.c, a.s + h * d.s, a.theta + h * d.theta, a.m + h * d.m, a.mi + h * d.mi};
}
Planar rk4(const Planar& x, const Planar& a1, const Planar& a2, const Planar& a3, const Planar& a4, double h) {
  const auto comb = [&](double v, double d1, double d2, double d3, double d4) { return v + h / 6 * (d1 + 2 * d2 + 2 * d3 + d4); };
  return {comb(x.x, a1.x, a2.x, a3.x, a4.x), comb(x.y, a1.y, a2.y, a3.y, a4.y), comb(x.c, a1.c, a2.c, a3.c, a4.c),
          comb(x.s, a1.s, a2.s, a3.s, a4.s), comb(x.theta, a1.theta, a2.theta, a3.theta, a4.theta), comb(x.m, a1.m, a2.m, a3.m, a4.m),
          comb(x.mi, a1.mi, a2.mi, a3.mi, a4.mi)};
}

struct PlanarProblem {
  const std::vector<RodSegment>& seg;
  std::vector<double> active, EI;
  double L;
  Vec3 F, w;
  double M_tip;
};

// Integrates from m(0) = m0 with the variational equations d(c, s, m)/dm0 alongside:
// (dc, ds)' = kappa (-ds, dc) + (dm / EI)(-s, c), dm' = -(dc N_y - ds N_x).
// Returns m(L) - M_tip; its slope in `slope`; the samples in `out` when given.
double integrate_planar(const PlanarProblem& p, double m0, int steps, double& slope, RodSolution* out) {
  Planar st{0.0, 0.0, 1.0, 0.0, 0.0, m0, 0.0}, dv{0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0};
  double at = 0.0;
  if (out) {
    *out = RodSolution{};
    out->points.reserve(p.seg.size() * steps + 1), out->theta.reserve(p.seg.size() * steps + 1), out->s.reserve(p.seg.size() * steps + 1);
    out->points = {Vec3::Zero()}, out->theta = {0.0}, out->s = {0.0};
    out->base_moment = Vec3(0.0, 0.0, m0);
  }
  for (std::size_t i = 0; i < p.seg.size(); ++i) {
    const double EI = p.EI[i], h = p.seg[i].length / steps, theta_start = st.theta, mi_start = st.mi;
    const auto f = [&](const Planar& q, const Planar& d, double where, Planar& dd) {
      const Vec3 N = p.F + (p.L - where) * p.w;  // the force of the loads distal to s
      const double kappa = (q.m + p.active[i]) / EI;
      dd = Planar{0.0, 0.0, -kappa * d.s - d.m / EI * q.s, kappa * d.c + d.m / EI * q.c, d.m / EI, -(d.c * N.y() - d.s * N.x()), 0.0};
      return Planar{q.c, q.s, -kappa * q.s, kappa * q.c, kappa, -(q.c * N.y() - q.s * N.x()), q.m};
    };
    for (int k = 0; k < steps; ++k) {  // RK4 on the state and its variation together
      Planar d1, d2, d3, d4;
      const Planar k1 = f(st, dv, at, d1);
      const Planar k2 = f(add(st, k1, 0.5 * h), add(dv, d1, 0.5 * h), at + 0.5 * h, d2);
      const Planar k3 = f(add(st, k2, 0.5 * h), add(dv, d2, 0.5 * h), at + 0.5 * h, d3);
      const Planar k4 = f(add(st, k3, h), add(dv, d3, h), at + h, d4);
      st = rk4(st, k1, k2, k3, k4, h), dv = rk4(dv, d1, d2, d3, d4, h);
      const double n = std::sqrt(st.c * st.c + st.s * st.s);
      st.c /= n, st.s /= n;
      at += h;
      if (out) out->points.push_back({st.x, st.y, 0.0}), out->theta.push_back(st.theta), out->s.push_back(at);
    }
    if (out) {
      out->segment_curvature.push_back(Vec3(0.0, 0.0, (st.theta - theta_start) / p.seg[i].length));
      out->segment_load_moment.push_back(Vec3(0.0, 0.0, (st.mi - mi_start) / p.seg[i].length));
    }
  }
  slope = dv.m;
  return st.m - p.M_tip;  // the free-end condition m(L) = M_tip
}

// Damped Newton on a scalar shooting residual: halve the step until |r| falls.
template <class F>
std::optional<double> newton_1d(const F& residual, double x, double tol, int& iterations, double max_step = INFINITY, int max_iterations = 100) {
  double slope = 0.0, r = residual(x, slope);
  for (iterations = 0; iterations < max_iterations; ++iterations) {
    if (std::abs(r) <= tol) return x;
    if (!(slope != 0.0) || !std::isfinite(slope) || !std::isfinite(r)) return std::nullopt;
    double step = std::clamp(-r / slope, -max_step, max_step), trial_slope = 0.0, trial = residual(x + step, trial_slope);
    for (int halvings = 0; !(std::abs(trial) < std::abs(r)) && halvings < 30; ++halvings) {
      step *= 0.5;
      trial = residual(x + step, trial_slope);
    }
    if (!(std::abs(trial) < std::abs(r))) return std::nullopt;
    x += step, r = trial, slope = trial_slope;
  }
  return std::nullopt;
}

// A chamber moment about d3 only (to round-off: sin(pi) is 1.2e-16, not 0).
bool about_z(const Eigen::Vector2d& a) { return std::abs(a.x()) <= 1e-12 * a.norm(); }

// Steps of the coarse pre-solve: the fine Newton then starts within the coarse grid's discretisation
// error (O(h^4)) of its root and needs one or two iterations.
int coarse_steps(int fine) { return std::max(8, fine / 8); }

// Under a large load the curvature concentrates near the base (kappa ~ |m(0)| / EI); the coarse grid
// must still turn the tangent by at most 0.2 rad per step there or its shooting finds another branch.
int coarse_for_moment(const std::vector<RodSegment>& seg, const std::vector<double>& active_abs, double m0_abs, int coarse, int fine) {
  double need = coarse;
  for (std::size_t i = 0; i < seg.size(); ++i) need = std::max(need, std::ceil((m0_abs + active_abs[i]) / bending_stiffness(seg[i]) * seg[i].length / 0.2));
  return static_cast<int>(std::min<double>(need, fine));
}

double magnitude(double x) { return std::abs(x); }
double magnitude(const Vec3& x) { return x.norm(); }

// Load continuation: the coarse shooting is solved at growing load factors lambda, from the dimensionless
// load alpha = (moment scale) L / min EI. Up to alpha = 2 one solve from the unloaded shape (where Newton
// converges in a few iterations; from alpha ~ 5 it needs hundreds of damped steps, and from ~ 11 it can
// land on another branch); beyond, it starts at alpha = 2 and each stage starts from the secant through the last two roots, with Newton
// steps capped at the predicted change and the root refused if it strays from the prediction by more
// than half the predicted change (then the
// load step is halved). The step grows while the prediction is good. Plain Newton from the straight
// rod lands on looped, unstable equilibria above alpha ~ 11 (review of issue 5).
// `stage(lambda, guess, cap)` runs the coarse Newton at load factor lambda.
template <class X, class Stage, class Straight>
std::optional<X> continue_load(double alpha, double scale, const X& zero, const Stage& stage, const Straight& straight_guess) {
  X m0 = zero, m_prev = zero;
  double done = 0.0, done_prev = 0.0, lambda = alpha > 2.0 ? 2.0 / alpha : 1.0, growth = 2.0;
  for (int failures = 0;;) {
    const X guess = done > 0.0 ? X(m0 + (m0 - m_prev) * ((lambda - done) / (done - done_prev))) : straight_guess(lambda);
    const double predicted = done > 0.0 ? magnitude(guess - m0) : INFINITY;
    std::optional<X> root = stage(lambda, guess, done > 0.0 ? std::max(predicted, 1e-6 * scale) : INFINITY);
    if (root && done > 0.0 && magnitude(*root - guess) > 0.5 * predicted + 1e-9 * scale) root.reset();
    if (!root) {
      if (++failures > 40) return std::nullopt;
      lambda = done + 0.5 * (lambda - done);
      growth = 1.25;
      continue;
    }
    const double miss = done > 0.0 ? magnitude(*root - guess) / std::max(predicted, 1e-300) : 0.0;
    m_prev = m0, done_prev = done, m0 = *root, done = lambda;
    if (done >= 1.0) return m0;
    growth = miss < 0.05 ? std::min(1.5 * growth, 4.0) : miss < 0.2 ? growth : std::max(1.25, growth / 1.5);
    lambda = std::min(1.0, done * growth);
  }
}

double load_parameter(const std::vector<RodSegment>& seg, const RodLoads& l, double L) {
  double ei = INFINITY;
  for (const RodSegment& g : seg) ei = std::min(ei, bending_stiffness(g));
  const Vec3 w = l.line_density * l.gravity;
  return (l.tip_moment.norm() + L * l.tip_force.norm() + 0.5 * L * L * w.norm()) * L / ei;
}

// The force part of the load parameter, (L |F| + L^2 |w| / 2) L / min EI: single shooting keeps the
// stable branch up to about 66 (a unit cantilever under a tip load, checked against an independent
// continuation); beyond, the branches' base moments differ by less than the shooting resolves.
constexpr double kMaxForceParameter = 50.0;
double force_parameter(const std::vector<RodSegment>& seg, const RodLoads& l, double L) {
  double ei = INFINITY;
  for (const RodSegment& g : seg) ei = std::min(ei, bending_stiffness(g));
  const Vec3 w = l.line_density * l.gravity;
  return (L * l.tip_force.norm() + 0.5 * L * L * w.norm()) * L / ei;
}
std::optional<Error> beyond_validated_range(const std::vector<RodSegment>& seg, const RodLoads& l, double L) {
  const double a = force_parameter(seg, l, L);
  if (a <= kMaxForceParameter) return std::nullopt;
  return Error{"loads", "(L |F| + L^2 |w| / 2) L / EI = " + format_rounded(a, 4),
               "bend the rod beyond the solver's validated range (at most " + format_number(kMaxForceParameter) +
                   "): beyond it the shooting can no longer tell the stable equilibrium from looped ones"};
}

// The largest turn of the tangent over one step of the solution (rad).
double max_turn_per_step(const RodSolution& r) {
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < r.frames.size(); ++k) {
    const Vec3 a = rotate(r.frames[k], Vec3::UnitX()), b = rotate(r.frames[k + 1], Vec3::UnitX());
    worst = std::max(worst, std::atan2(a.cross(b).norm(), a.dot(b)));
  }
  return worst;
}

constexpr double kMaxTurn = 0.05;          // rad per RK4 step: (h kappa)^4 / 120 ~ 5e-8 relative per step
constexpr int kMaxStepsPerSegment = 20000;

// Runs `solve(steps)` and refines the grid until no step turns the tangent by more than kMaxTurn.
template <class Solve>
Result<RodSolution> resolved(const Solve& solve, int steps) {
  for (;;) {
    Result<RodSolution> r = solve(steps);
    if (!r && steps < kMaxStepsPerSegment) {  // a boundary layer the coarse grid misses: refine and retry
      steps = std::min(kMaxStepsPerSegment, 4 * steps);
      continue;
    }
    if (!r) return r;
    const double turn = max_turn_per_step(*r);
    if (turn <= kMaxTurn) return r;
    const double factor = std::ceil(1.25 * turn / kMaxTurn);
    if (steps >= kMaxStepsPerSegment || !std::isfinite(turn))
      return Error{"segments", "", "bend more than the solver resolves (" + format_rounded(turn, 3) + " rad per step at " + std::to_string(steps) +
                                       " RK4 steps per segment): the curvature is beyond this model's range"};
    steps = static_cast<int>(std::min<double>(kMaxStepsPerSegment, steps * factor));
  }
}

}  // namespace

bool is_planar_problem(const std::vector<RodSegment>& seg, const RodLoads& l) {
  for (const RodSegment& g : seg)
    if (!about_z(active_moment(g))) return false;
  const Vec3 w = l.line_density * l.gravity;
  return l.tip_force.z() == 0.0 && w.z() == 0.0 && l.tip_moment.x() == 0.0 && l.tip_moment.y() == 0.0;
}

Result<RodSolution> solve_planar_rod(const std::vector<RodSegment>& seg, const RodLoads& loads, const RodOptions& o) {
  if (auto e = validate_segments(seg)) return *e;
  if (auto e = validate_loads(loads)) return *e;
  if (o.steps_per_segment < 1) return Error{"steps_per_segment", std::to_string(o.steps_per_segment), "must be >= 1"};
  for (std::size_t i = 0; i < seg.size(); ++i)
    if (!about_z(active_moment(seg[i])))
      return Error{"segments[" + std::to_string(i) + "].chambers", "", "bend the rod out of the xy-plane: use the spatial solver"};
  const Vec3 w = loads.line_density * loads.gravity;
  if (loads.tip_force.z() != 0.0 || w.z() != 0.0 || loads.tip_moment.x() != 0.0 || loads.tip_moment.y() != 0.0)
    return Error{"loads", "", "have out-of-plane components: use the spatial solver"};
  if (auto e = beyond_validated_range(seg, loads, total_length(seg))) return *e;
  PlanarProblem p{seg, {}, {}, total_length(seg), loads.tip_force, w, loads.tip_moment.z()};
  for (const Eigen::Vector2d& a : active_moments(seg, o.model)) p.active.push_back(a.y());
  for (const RodSegment& g : seg) p.EI.push_back(bending_stiffness(g));
  const double scale = moment_scale(loads, p.L);
  const double alpha = load_parameter(seg, loads, p.L);
  const auto solve = [&](int steps) -> Result<RodSolution> {
    // coarse continuation in the load factor, then the fine grid
    int iterations = 0, coarse = coarse_steps(steps);
    std::vector<double> active_abs;
    for (double a : p.active) active_abs.push_back(std::abs(a));
    const auto stage = [&](double lambda, double guess, double cap) {
      PlanarProblem q = p;
      q.F *= lambda, q.w *= lambda, q.M_tip *= lambda;
      coarse = coarse_for_moment(seg, active_abs, std::abs(guess), coarse, steps);
      const auto r = [&](double m, double& slope) { return integrate_planar(q, m, coarse, slope, nullptr); };
      return newton_1d(r, guess, 1e-9 * scale * lambda, iterations, cap, 12);  // more: the stage is too big
    };
    // first guess: the loads' base moment on the shape the pressures give without them (exact for small loads)
    double unloaded = p.M_tip;
    {
      PlanarProblem q = p;
      q.F = Vec3::Zero(), q.w = Vec3::Zero(), q.M_tip = 0.0;
      RodSolution shape;
      double slope = 0.0;
      integrate_planar(q, 0.0, coarse, slope, &shape);
      for (std::size_t k = 0; k + 1 < shape.points.size(); ++k) {  // m(0) = M + int t x N ds, midpoint rule
        const double s_mid = 0.5 * (shape.s[k] + shape.s[k + 1]);
        const Vec3 t = shape.points[k + 1] - shape.points[k], N = p.F + (p.L - s_mid) * p.w;
        unloaded += t.x() * N.y() - t.y() * N.x();
      }
    }
    const auto straight = [&](double lambda) { return lambda * unloaded; };
    const std::optional<double> start = o.initial_base_moment ? std::optional<double>(o.initial_base_moment->z())
                                                              : continue_load(alpha, scale, 0.0, stage, straight);
    if (!start) return kNoConvergence;
    const double m0 = *start;
    RodSolution sol;
    const auto r_fine = [&](double m, double& slope) { return integrate_planar(p, m, steps, slope, &sol); };
    const auto root = newton_1d(r_fine, m0, 1e-12 * scale, iterations);
    if (!root) return kNoConvergence;
    if (sol.s.empty() || sol.base_moment.z() != *root) {  // newton_1d ends on its root; kept as a guard
      double slope = 0.0;
      integrate_planar(p, *root, steps, slope, &sol);
    }
    sol.iterations = iterations;
    sol.frames.reserve(sol.theta.size());
    for (double t : sol.theta) sol.frames.push_back(Quat{std::cos(0.5 * t), 0.0, 0.0, std::sin(0.5 * t)});
    return sol;
  };
  return resolved(solve, o.steps_per_segment);
}

namespace {

// ---------------------------------------------------------------- spatial ---------------------------------

using Mat3 = Eigen::Matrix3d;

// The rotation of q / |q| (RK4's stage quaternions are not unit: no stretch of r' = R d1 from them).
Mat3 rotation_matrix(const Quat& q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z, k = 2.0 / norm2(q);
  Mat3 R;
  R << 1 - k * (y * y + z * z), k * (x * y - w * z), k * (x * z + w * y),
       k * (x * y + w * z), 1 - k * (x * x + z * z), k * (y * z - w * x),
       k * (x * z - w * y), k * (y * z + w * x), 1 - k * (x * x + y * y);
  return R;
}
Mat3 hat(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Position, frame, moment, the variations Phi = d(frame rotation)/dm0 and Dm = dm/dm0, and U = int u ds.
struct Spatial {
  Vec3 r;
  Quat q;
  Vec3 m;
  Mat3 Phi, Dm;
  Vec3 U, Mb;  // int u ds, int R^T m ds
};
Spatial add(const Spatial& a, const Spatial& d, double h) {
  return {a.r + h * d.r, a.q + h * d.q, a.m + h * d.m, a.Phi + h * d.Phi, a.Dm + h * d.Dm, a.U + h * d.U, a.Mb + h * d.Mb};
}

struct SpatialProblem {
  const std::vector<RodSegment>& seg;
  std::vector<Eigen::Vector2d> active;
  std::vector<Vec3> Kinv;  // 1 / (G J, (E + p) I, (E + p) I) per segment
  double L;
  Vec3 F, w, M_tip;
};

Spatial spatial_rate(const SpatialProblem& p, std::size_t i, const Spatial& x, double where) {
  const Mat3 R = rotation_matrix(x.q);
  const Vec3 N = p.F + (p.L - where) * p.w;
  const Vec3 load = R.transpose() * x.m;
  const Vec3 u = p.Kinv[i].cwiseProduct(load + Vec3(0.0, p.active[i].x(), p.active[i].y()));
  const Vec3 t = R.col(0);
  const Mat3 C = R * p.Kinv[i].asDiagonal() * R.transpose();
  Spatial d;
  d.r = t;
  d.q = 0.5 * (x.q * pure(u));
  d.m = -t.cross(N);
  d.Phi = C * (x.Dm + hat(x.m) * x.Phi);
  d.Dm = -hat(N) * hat(t) * x.Phi;
  d.U = u;
  d.Mb = load;
  return d;
}

// Integrates from m(0) = m0; returns m(L) - M_tip, its Jacobian, and the samples in `out` when given.
Vec3 integrate_spatial(const SpatialProblem& p, const Vec3& m0, int steps, Mat3& J, RodSolution* out) {
  Spatial x{Vec3::Zero(), Quat{1, 0, 0, 0}, m0, Mat3::Zero(), Mat3::Identity(), Vec3::Zero(), Vec3::Zero()};
  double at = 0.0;
  if (out) {
    *out = RodSolution{};
    out->points.reserve(p.seg.size() * steps + 1), out->frames.reserve(p.seg.size() * steps + 1), out->s.reserve(p.seg.size() * steps + 1);
    out->points = {Vec3::Zero()}, out->frames = {x.q}, out->s = {0.0};
    out->base_moment = m0;
  }
  for (std::size_t i = 0; i < p.seg.size(); ++i) {
    const double h = p.seg[i].length / steps;
    const Vec3 U_start = x.U, Mb_start = x.Mb;
    for (int k = 0; k < steps; ++k) {
      const Spatial k1 = spatial_rate(p, i, x, at);
      const Spatial k2 = spatial_rate(p, i, add(x, k1, 0.5 * h), at + 0.5 * h);
      const Spatial k3 = spatial_rate(p, i, add(x, k2, 0.5 * h), at + 0.5 * h);
      const Spatial k4 = spatial_rate(p, i, add(x, k3, h), at + h);
      x.r += h / 6 * (k1.r + 2 * k2.r + 2 * k3.r + k4.r);
      x.q = x.q + (h / 6) * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
      x.q = x.q / std::sqrt(norm2(x.q));
      x.m += h / 6 * (k1.m + 2 * k2.m + 2 * k3.m + k4.m);
      x.Phi += h / 6 * (k1.Phi + 2 * k2.Phi + 2 * k3.Phi + k4.Phi);
      x.Dm += h / 6 * (k1.Dm + 2 * k2.Dm + 2 * k3.Dm + k4.Dm);
      x.U += h / 6 * (k1.U + 2 * k2.U + 2 * k3.U + k4.U);
      x.Mb += h / 6 * (k1.Mb + 2 * k2.Mb + 2 * k3.Mb + k4.Mb);
      at += h;
      if (out) out->points.push_back(x.r), out->frames.push_back(x.q), out->s.push_back(at);
    }
    if (out) {
      out->segment_curvature.push_back((x.U - U_start) / p.seg[i].length);
      out->segment_load_moment.push_back((x.Mb - Mb_start) / p.seg[i].length);
    }
  }
  J = x.Dm;
  return x.m - p.M_tip;  // the free-end condition m(L) = M_tip
}

// Damped Newton on the 3-vector shooting residual.
template <class F>
std::optional<Vec3> newton_3d(const F& residual, Vec3 x, double tol, int& iterations, double max_step = INFINITY, int max_iterations = 100) {
  Mat3 J, trial_J;
  Vec3 r = residual(x, J);
  for (iterations = 0; iterations < max_iterations; ++iterations) {
    if (r.norm() <= tol) return x;
    if (!r.allFinite() || !J.allFinite()) return std::nullopt;
    const Eigen::FullPivLU<Mat3> lu(J);
    if (!lu.isInvertible()) return std::nullopt;
    Vec3 step = -lu.solve(r);
    if (step.norm() > max_step) step *= max_step / step.norm();
    Vec3 trial = residual(x + step, trial_J);
    for (int halvings = 0; !(trial.norm() < r.norm()) && halvings < 30; ++halvings) {
      step *= 0.5;
      trial = residual(x + step, trial_J);
    }
    if (!(trial.norm() < r.norm())) return std::nullopt;
    x += step, r = trial, J = trial_J;
  }
  return std::nullopt;
}

}  // namespace

Result<RodSolution> solve_spatial_rod(const std::vector<RodSegment>& seg, const RodLoads& loads, const RodOptions& o) {
  if (auto e = validate_segments(seg)) return *e;
  if (auto e = validate_loads(loads)) return *e;
  if (o.steps_per_segment < 1) return Error{"steps_per_segment", std::to_string(o.steps_per_segment), "must be >= 1"};
  if (auto e = beyond_validated_range(seg, loads, total_length(seg))) return *e;
  SpatialProblem p{seg, active_moments(seg, o.model), {}, total_length(seg), loads.tip_force, loads.line_density * loads.gravity, loads.tip_moment};
  for (const RodSegment& g : seg) {
    const double EI = bending_stiffness(g);
    p.Kinv.push_back(Vec3((1.0 + g.poisson) / EI, 1.0 / EI, 1.0 / EI));  // G J = E I / (1 + nu)
  }
  const double scale = moment_scale(loads, p.L);
  const double alpha = load_parameter(seg, loads, p.L);
  const auto solve = [&](int steps) -> Result<RodSolution> {
    int iterations = 0, coarse = coarse_steps(steps);
    std::vector<double> active_abs;
    for (const Eigen::Vector2d& a : p.active) active_abs.push_back(a.norm());
    const auto stage = [&](double lambda, const Vec3& guess, double cap) {
      SpatialProblem q = p;
      q.F *= lambda, q.w *= lambda, q.M_tip *= lambda;
      coarse = coarse_for_moment(seg, active_abs, guess.norm(), coarse, steps);
      const auto r = [&](const Vec3& m, Mat3& J) { return integrate_spatial(q, m, coarse, J, nullptr); };
      return newton_3d(r, guess, 1e-9 * scale * lambda, iterations, cap, 12);
    };
    // first guess: the loads' base moment on the shape the pressures give without them (exact for small loads)
    Vec3 unloaded = p.M_tip;
    {
      SpatialProblem q = p;
      q.F = Vec3::Zero(), q.w = Vec3::Zero(), q.M_tip = Vec3::Zero();
      RodSolution shape;
      Mat3 J;
      integrate_spatial(q, Vec3::Zero(), coarse, J, &shape);
      for (std::size_t k = 0; k + 1 < shape.points.size(); ++k) {
        const double s_mid = 0.5 * (shape.s[k] + shape.s[k + 1]);
        unloaded += (shape.points[k + 1] - shape.points[k]).cross(p.F + (p.L - s_mid) * p.w);
      }
    }
    const auto straight = [&](double lambda) { return Vec3(lambda * unloaded); };
    const std::optional<Vec3> start = o.initial_base_moment ? o.initial_base_moment : continue_load(alpha, scale, Vec3(Vec3::Zero()), stage, straight);
    if (!start) return kNoConvergence;
    const Vec3 m0 = *start;
    RodSolution sol;
    const auto r_fine = [&](const Vec3& m, Mat3& J) { return integrate_spatial(p, m, steps, J, &sol); };
    const auto root = newton_3d(r_fine, m0, 1e-12 * scale, iterations);
    if (!root) return kNoConvergence;
    if (sol.s.empty() || sol.base_moment != *root) {  // newton_3d ends on its root; kept as a guard
      Mat3 J;
      integrate_spatial(p, *root, steps, J, &sol);
    }
    sol.iterations = iterations;
    return sol;
  };
  return resolved(solve, o.steps_per_segment);
}

Result<RodSolution> solve_rod(const std::vector<RodSegment>& seg, const RodLoads& loads, const RodOptions& o) {
  return is_planar_problem(seg, loads) ? solve_planar_rod(seg, loads, o) : solve_spatial_rod(seg, loads, o);
}

}  // namespace ph
