// The approach of a finger to its form-enclosure goal: the APF of [5.18] on the control points of the
// PH septic, with the curvature bound [5.17] (docs/gripper.md, "The approach").
#include <algorithm>
#include <cmath>
#include <complex>

#include "core/grasp.hpp"

namespace ph::gripper {
namespace {

using C = std::complex<double>;

// dp_k / dw_i (k = 1..7, i = 0..3) of p_k = p_0 + (1/7) sum_{m<k} h_m, h_m = sum_{i+j=m} c_ij w_i w_j:
// dh_m / dw_i = 2 c_{i, m-i} w_{m-i}. The map is complex-analytic in w.
Eigen::Matrix<C, 7, 4> control_point_jacobian(const Preimage& w) {
  static const double c3[] = {1, 3, 3, 1}, c6[] = {1, 6, 15, 20, 15, 6, 1};
  Eigen::Matrix<C, 7, 4> D = Eigen::Matrix<C, 7, 4>::Zero();
  for (int k = 1; k <= 7; ++k)
    for (int m = 0; m < k; ++m)
      for (int i = 0; i <= 3; ++i) {
        const int j = m - i;
        if (j < 0 || j > 3) continue;
        D(k - 1, i) += 2.0 * c3[i] * c3[j] / c6[m] * w[j] / 7.0;
      }
  return D;
}

// The contact path's largest curvature: the hat's (offset) [5.17]; turning angle over the mean of the
// two segments at each vertex.
double path_curvature(const std::vector<Eigen::Vector2d>& p) {
  double k = 0.0;
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const Eigen::Vector2d a = p[i] - p[i - 1], b = p[i + 1] - p[i];
    if (a.norm() < 1e-9 || b.norm() < 1e-9) continue;
    const double turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    k = std::max(k, std::abs(turn) / (0.5 * (a.norm() + b.norm())));
  }
  return k;
}

double max_curvature(const Preimage& w) {
  double k = 0.0;
  for (int i = 0; i <= 128; ++i) k = std::max(k, std::abs(septic_curvature(w, i / 128.0)));
  return k;
}

Preimage scaled_to_length(Preimage w, double L) {
  const double s = std::sqrt(L / septic_length(w));
  for (C& x : w) x *= s;
  return w;
}

// The approach's unknowns: |w0| (w0's phase is the base tangent's) and w1..w3, 7 reals.
using Params = Eigen::Matrix<double, 7, 1>;
Preimage to_preimage(const Params& x, C phase) { return {x(0) * phase, C(x(1), x(2)), C(x(3), x(4)), C(x(5), x(6))}; }
Params to_params(const Preimage& w, C phase) {
  Params x;
  x << (w[0] / phase).real(), w[1].real(), w[1].imag(), w[2].real(), w[2].imag(), w[3].real(), w[3].imag();
  return x;
}

// The closest approach of the septic to the cap less t/2, over 97 samples uniform in xi: about 1 mm
// apart, so the curve can dip between two by h^2 kappa / 8 < 5 um (kSampling). The approach keeps this
// above kSampling + 1 um, so the curve itself clears the cap (checked against arc-length samples).
constexpr double kSampling = 5e-6;
double septic_clearance(const CapProfile& cap, const std::vector<Vec3>& P, double thickness) {
  double best = INFINITY;
  for (int i = 0; i <= 96; ++i) {
    const double x = i / 96.0;
    double b = std::pow(1 - x, 7);  // B_0^7, then B_k^7 = B_{k-1}^7 (8 - k) / k x / (1 - x)
    Eigen::Vector2d q = b * P[0].head<2>();
    for (int k = 1; k <= 7; ++k) {
      b = x < 1 ? b * (8 - k) / k * x / (1 - x) : (k == 7 ? 1.0 : 0.0);
      q += b * P[k].head<2>();
    }
    best = std::min(best, cap_distance(cap, Eigen::Vector2d(std::abs(q.x()), q.y())) - 0.5 * thickness);
  }
  return best;
}

// The constraints of the approach, g(x) <= 0 after the scaling to length L: the peak curvature under
// kappa_max [5.17], and the finger off the cap (the cap is in the obstacle set, 5.4).
struct Constraints {
  C phase;
  double L, kappa_max, thickness;
  const CapProfile* cap;
  Eigen::Vector2d operator()(const Params& x) const {
    const Preimage w = scaled_to_length(to_preimage(x, phase), L);
    return {max_curvature(w) - kappa_max, kSampling + 1e-6 - septic_clearance(*cap, septic_control_points(base, w), thickness)};
  }
  Vec3 base;
};

// The sliding mode on the constraints: where a step would violate one, the velocity's component that
// drives it further is removed (and, past it, a part that brings it back added), so the curve slides
// along the constraint's surface. With both active, the projection is onto their common tangent.
Params bounded_velocity(const Constraints& g, const Params& x, Params v, double dt) {
  const Eigen::Vector2d after = g(x + dt * v);
  if ((after.array() <= 0).all()) return v;
  const Eigen::Vector2d g0 = g(x);
  const double eps = 1e-7 * std::max(1.0, x.norm());
  Eigen::Matrix<double, 7, 2> G;
  for (int i = 0; i < 7; ++i) {
    Params y = x;
    y(i) += eps;
    G.row(i) = ((g(y) - g0) / eps).transpose();
  }
  // the active set: those the step would violate, with the wanted rate of each (0, or back to the margin)
  std::vector<int> active;
  for (int c = 0; c < 2; ++c)
    if (after(c) > 0 && G.col(c).squaredNorm() > 0) active.push_back(c);
  if (active.empty()) return v;
  Eigen::MatrixXd A(7, active.size());
  Eigen::VectorXd r(active.size());
  const double margin[2] = {1e-3 * g.kappa_max, 1e-6};  // aim just inside each bound
  for (std::size_t a = 0; a < active.size(); ++a) {
    A.col(a) = G.col(active[a]);
    const double want = -(g0(active[a]) + margin[active[a]]) / dt;  // the rate that lands just inside
    r(a) = std::max(0.0, A.col(a).dot(v) - want);
  }
  // the smallest change dv with A^T (v - dv) <= want on the active constraints: dv = A (A^T A)^-1 r
  const Eigen::MatrixXd AtA = A.transpose() * A;
  return v - A * AtA.ldlt().solve(r);
}

ApproachFrame frame_of(const std::vector<Vec3>& P, const std::vector<Vec3>& targets, const Preimage& w, const CapProfile& cap, double thickness, double t) {
  ApproachFrame f;
  f.t = t;
  f.control_points = P;
  f.preimage = w;
  for (std::size_t k = 1; k < P.size(); ++k) {
    f.potential += apf_potential(targets, k, P[k]);
    f.max_error = std::max(f.max_error, (P[k] - targets[k]).norm());
  }
  f.max_curvature = max_curvature(w);
  f.clearance = septic_clearance(cap, P, thickness) - kSampling;  // a lower bound
  return f;
}

}  // namespace

double apf_potential(const std::vector<Vec3>& targets, std::size_t k, const Vec3& p) {
  double sum = 0.0;
  for (std::size_t j = 0; j < targets.size(); ++j)
    if (j != k) sum += 1.0 / (targets[j] - p).norm();
  return (targets[k] - p).norm() * sum;  // [5.18]
}

// grad Phi = e S + |p_dk - p| sum_j (p_dj - p) / |p_dj - p|^3, with e = (p - p_dk) / |p - p_dk|, S = sum_j 1 / |p_dj - p|.
Vec3 apf_gradient(const std::vector<Vec3>& targets, std::size_t k, const Vec3& p) {
  const Vec3 d = p - targets[k];
  const double r = d.norm();
  double S = 0.0;
  Vec3 rep = Vec3::Zero();
  for (std::size_t j = 0; j < targets.size(); ++j) {
    if (j == k) continue;
    const Vec3 q = targets[j] - p;
    const double n = q.norm();
    S += 1.0 / n;
    rep += q / (n * n * n);
  }
  return (r > 0 ? Vec3(d / r * S) : Vec3::Zero()) + r * rep;
}

Approach approach_finger(const FingerGoal& goal, const CapProfile& cap, double thickness, const ApproachSpec& spec) {
  const double L = goal.length;
  const std::vector<Vec3>& targets = goal.control_points;
  const C phase = goal.preimage[0] / std::abs(goal.preimage[0]);  // the base tangent's half angle
  Approach a;
  a.kappa_max = std::max((1.0 + spec.kappa_headroom) * max_curvature(goal.preimage), path_curvature(goal.path));  // [5.17]
  const Constraints limits{phase, L, a.kappa_max, thickness, &cap, targets.front()};
  // the straight finger at rest: w constant, p' = w0^2 = L along the base tangent
  Preimage w;
  w.fill(std::sqrt(L) * phase);
  std::vector<Vec3> P = septic_control_points(targets.front(), w);
  a.frames.push_back(frame_of(P, targets, w, cap, thickness, 0.0));
  double t = 0.0;
  for (int step = 0; step < spec.max_steps && a.frames.back().max_error > spec.tolerance; ++step) {
    // the sliding-mode velocity of each control point: -V sat(|e_k| / boundary) along -grad Phi_k
    Eigen::VectorXd v(14);
    for (int k = 1; k <= 7; ++k) {
      const Vec3 g = apf_gradient(targets, k, P[k]);
      const double e = (P[k] - targets[k]).norm();
      const Vec3 vk = g.norm() > 0 ? Vec3(-spec.speed * std::min(1.0, e / spec.boundary) * g / g.norm()) : Vec3::Zero();
      v(2 * (k - 1)) = vk.x(), v(2 * (k - 1) + 1) = vk.y();
    }
    // the preimage's velocity: least squares through the Jacobian; unknowns |w0| (its phase is the base
    // tangent's) and w1..w3
    const Eigen::Matrix<C, 7, 4> D = control_point_jacobian(w);
    Eigen::MatrixXd A(14, 7);
    for (int k = 0; k < 7; ++k) {
      const C cols[7] = {D(k, 0) * phase, D(k, 1), C(0, 1) * D(k, 1), D(k, 2), C(0, 1) * D(k, 2), D(k, 3), C(0, 1) * D(k, 3)};
      for (int c = 0; c < 7; ++c) A(2 * k, c) = cols[c].real(), A(2 * k + 1, c) = cols[c].imag();
    }
    Eigen::MatrixXd N = A.transpose() * A;
    N.diagonal().array() += 1e-9 * N.trace() / 7.0;
    const Params x = to_params(w, phase);
    const Params v_free = N.ldlt().solve(A.transpose() * v);
    const Params vel = bounded_velocity(limits, x, v_free, spec.dt);
    if (vel != v_free) ++a.constrained_steps;
    // the step (halved if the bound's linearisation was not enough)
    double h = spec.dt;
    Eigen::Vector2d g = vel == v_free ? Eigen::Vector2d(-1, -1) : limits(x + h * vel);  // unconstrained: checked already
    for (int halving = 0; halving < 10 && !(g.array() <= 0).all(); ++halving) {
      h *= 0.5;
      g = limits(x + h * vel);
    }
    if (!(g.array() <= 0).all()) break;  // the constraints admit no step: stalled
    const Preimage next = scaled_to_length(to_preimage(x + h * vel, phase), L);
    w = next;
    t += h;
    P = septic_control_points(targets.front(), w);
    a.frames.push_back(frame_of(P, targets, w, cap, thickness, t));
  }
  a.converged = a.frames.back().max_error <= spec.tolerance;
  a.min_clearance = INFINITY;
  for (const ApproachFrame& f : a.frames) a.min_clearance = std::min(a.min_clearance, f.clearance);
  return a;
}

}  // namespace ph::gripper
