// A finger against the cap: the planar Euler-Bernoulli rod of math-spec 6 as an inextensible chain,
// with the cap's flesh a Winkler foundation (docs/gripper.md, "Contact").
#include <algorithm>
#include <cmath>

#include "core/grasp.hpp"

namespace ph::gripper {
namespace {

using V2 = Eigen::Vector2d;

// The chain: element j has length h[j] and tangent angle theta[j] (rod frame); joint j sits at node j,
// before element j (joint 0 is the clamp). Joint j's rotational compliance is the half elements' on
// either side in series, C_j = h_{j-1} / 2K_{j-1} + h_j / 2K_j, and its rest rotation the free
// curvature over them, dtheta*_j = kappa_{j-1} h_{j-1} / 2 + kappa_j h_j / 2 (kappa = M_a / (E + p) I):
// under a moment m constant over the joint, dtheta_j = dtheta*_j + C_j m exactly, as theta' = kappa + m / K.
struct Chain {
  std::vector<double> h, compliance, rest, kappa, K;
  std::vector<int> segment;
  std::vector<double> tributary;  // node i's share of the finger's length (i = 1..N)
  std::vector<double> s;          // node i's arc length
};

Chain make_chain(const std::vector<RodSegment>& segments, double element) {
  Chain c;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const RodSegment& seg = segments[k];
    const int n = std::max(2, static_cast<int>(std::lround(seg.length / element)));
    const double K = bending_stiffness(seg), kappa = active_moment(seg)(1) / K;  // about d3: toward +y
    for (int i = 0; i < n; ++i) {
      c.h.push_back(seg.length / n);
      c.K.push_back(K);
      c.kappa.push_back(kappa);
      c.segment.push_back(static_cast<int>(k));
    }
  }
  const std::size_t N = c.h.size();
  c.s.assign(N + 1, 0.0);
  c.tributary.assign(N + 1, 0.0);
  for (std::size_t j = 0; j < N; ++j) {
    const double hp = j ? c.h[j - 1] : 0.0, Kp = j ? c.K[j - 1] : 1.0, kp = j ? c.kappa[j - 1] : 0.0;
    c.compliance.push_back(hp / (2 * Kp) + c.h[j] / (2 * c.K[j]));
    c.rest.push_back(kp * hp / 2 + c.kappa[j] * c.h[j] / 2);
    c.s[j + 1] = c.s[j] + c.h[j];
    c.tributary[j + 1] = 0.5 * (c.h[j] + (j + 1 < N ? c.h[j + 1] : 0.0));
  }
  return c;
}

constexpr double kGradient = 1e-12;  // N m: the joints' moment imbalance at a converged equilibrium

struct Contact {
  double delta = 0.0;  // penetration into the offset surface (m), > 0 in contact
  V2 normal;           // outward normal, rod frame
};

// The cap's bounding box in (rho, z): nodes farther from it than t/2 cannot touch.
struct Box {
  V2 lo, hi;
  explicit Box(const CapProfile* cap) : lo(V2::Constant(INFINITY)), hi(V2::Constant(-INFINITY)) {
    if (!cap) return;
    for (const V2& p : cap->meridian) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    lo.x() = 0.0;
  }
  double distance(const V2& q) const { return (q - q.cwiseMax(lo).cwiseMin(hi)).norm(); }
};

// Node x (rod frame) against the cap: (u, w) = (base_u - y, -x), the cap's section in this plane centred
// at u = shift, its surface receded by the creep.
Contact contact_at(const ContactInput& in, const Box& box, const V2& x) {
  const double u = in.base_u - x.y(), w = -x.x(), r = u - in.cap_shift;
  const double far = box.distance(V2(std::abs(r), w)) + in.creep - 0.5 * in.thickness;
  if (far > 0) return {-far, V2::Zero()};  // out of reach: delta < 0, no normal needed
  V2 n;
  const double d = cap_distance(*in.cap, V2(std::abs(r), w), &n) + in.creep;
  const double nu = r < 0 ? -n.x() : n.x();
  return {0.5 * in.thickness - d, V2(-n.y(), -nu)};
}

std::vector<V2> positions(const Chain& c, const std::vector<double>& theta) {
  std::vector<V2> x(theta.size() + 1, V2::Zero());
  for (std::size_t j = 0; j < theta.size(); ++j) x[j + 1] = x[j] + c.h[j] * V2(std::cos(theta[j]), std::sin(theta[j]));
  return x;
}

double energy(const Chain& c, const ContactInput& in, const Box& box, const std::vector<double>& theta) {
  double E = 0.0;
  for (std::size_t j = 0; j < theta.size(); ++j) {
    const double r = theta[j] - (j ? theta[j - 1] : 0.0) - c.rest[j];
    E += 0.5 * r * r / c.compliance[j];
  }
  const std::vector<V2> x = positions(c, theta);
  for (std::size_t i = 1; i < x.size(); ++i) {
    if (in.cap) {
      const double d = contact_at(in, box, x[i]).delta;
      if (d > 0) E += 0.5 * in.contact_stiffness * c.tributary[i] * d * d;
    }
  }
  return E - in.tip_force.head<2>().dot(x.back());
}

// The gradient and the Gauss-Newton Hessian (exact for the bending and the tip force).
void derivatives(const Chain& c, const ContactInput& in, const Box& box, const std::vector<double>& theta, Eigen::VectorXd& g, Eigen::MatrixXd& H) {
  const std::size_t N = theta.size();
  g = Eigen::VectorXd::Zero(N);
  H = Eigen::MatrixXd::Zero(N, N);
  for (std::size_t j = 0; j < N; ++j) {
    const double r = theta[j] - (j ? theta[j - 1] : 0.0) - c.rest[j], k = 1.0 / c.compliance[j];
    g(j) += r * k;
    H(j, j) += k;
    if (j) {
      g(j - 1) -= r * k;
      H(j - 1, j - 1) += k;
      H(j, j - 1) -= k;
      H(j - 1, j) -= k;
    }
  }
  const std::vector<V2> x = positions(c, theta);
  std::vector<V2> nrm(N);  // dx_i / dtheta_j = h_j n_j for j < i
  for (std::size_t j = 0; j < N; ++j) nrm[j] = c.h[j] * V2(-std::sin(theta[j]), std::cos(theta[j]));
  const V2 F = in.tip_force.head<2>();
  for (std::size_t j = 0; j < N; ++j) {
    g(j) -= F.dot(nrm[j]);
    H(j, j) += F.dot(c.h[j] * V2(std::cos(theta[j]), std::sin(theta[j])));
  }
  if (!in.cap) return;
  Eigen::VectorXd row(N);
  for (std::size_t i = 1; i <= N; ++i) {
    const Contact ct = contact_at(in, box, x[i]);
    if (ct.delta <= 0) continue;
    const double kw = in.contact_stiffness * c.tributary[i];
    row.setZero();
    for (std::size_t j = 0; j < i; ++j) row(j) = -ct.normal.dot(nrm[j]);  // d delta_i / d theta_j
    g += kw * ct.delta * row;
    H.noalias() += kw * row * row.transpose();
  }
}

}  // namespace

ContactState solve_contact(const ContactInput& in, const FingerSpec& finger, const std::vector<double>& start) {
  const Chain c = make_chain(in.segments, in.element);
  const Box box(in.cap);
  const std::size_t N = c.h.size();
  std::vector<double> theta(N);
  if (start.size() == N) {
    theta = start;
  } else if (!in.cap) {  // the free shape
    double acc = 0.0;
    for (std::size_t j = 0; j < N; ++j) theta[j] = acc += c.rest[j];
  }  // else the straight finger, off the cap: the free shape may lie through it, a second minimum
  ContactState st;
  double E = energy(c, in, box, theta);
  Eigen::VectorXd g;
  Eigen::MatrixXd H;
  for (st.iterations = 0; st.iterations < 100; ++st.iterations) {
    derivatives(c, in, box, theta, g, H);
    if (g.lpNorm<Eigen::Infinity>() < kGradient) {
      st.converged = true;
      break;
    }
    Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
    Eigen::VectorXd step = ldlt.solve(-g);
    if (ldlt.info() != Eigen::Success || !step.allFinite() || step.dot(g) >= 0) step = -g / H.diagonal().maxCoeff();
    double a = 1.0, En = E;
    std::vector<double> trial(N);
    for (int ls = 0; ls < 40; ++ls, a *= 0.5) {
      for (std::size_t j = 0; j < N; ++j) trial[j] = theta[j] + a * step(j);
      En = energy(c, in, box, trial);
      if (En <= E + 1e-4 * a * step.dot(g)) break;
    }
    const double moved = a * step.lpNorm<Eigen::Infinity>();
    theta = trial;
    E = En;
    if (moved < 1e-13) {  // no progress: converged only if the gradient says so
      derivatives(c, in, box, theta, g, H);
      st.converged = g.lpNorm<Eigen::Infinity>() < 1e3 * kGradient;
      break;
    }
  }
  // what the sensors and the cap see
  const std::vector<V2> x = positions(c, theta);
  st.theta = theta;
  st.energy = energy(c, in, box, theta);
  st.s = c.s;
  st.force.assign(N + 1, 0.0);
  for (std::size_t i = 0; i <= N; ++i) {
    st.nodes.emplace_back(in.base_u - x[i].y(), -x[i].x());
    if (i == 0 || !in.cap) continue;
    const Contact ct = contact_at(in, box, x[i]);
    if (ct.delta <= 0) continue;
    st.force[i] = in.contact_stiffness * c.tributary[i] * ct.delta;
    st.max_penetration = std::max(st.max_penetration, ct.delta);
    st.on_cap -= st.force[i] * V2(-ct.normal.y(), -ct.normal.x());  // the rod frame's normal back in (u, w)
    if (std::abs(c.s[i] - finger.fsr_at) <= 0.5 * finger.fsr_diameter) st.fsr += st.force[i];
  }
  // the bend sensors: each element's rotation is its half of the two joints about it, (h / 2)(kappa + m / K)
  // with the joint's moment m = (dtheta - dtheta*) / C; the free tip carries none
  std::vector<double> rotation(in.segments.size(), 0.0);
  for (std::size_t j = 0; j < N; ++j) {
    const double m0 = (theta[j] - (j ? theta[j - 1] : 0.0) - c.rest[j]) / c.compliance[j];
    const double m1 = j + 1 < N ? (theta[j + 1] - theta[j] - c.rest[j + 1]) / c.compliance[j + 1] : 0.0;
    rotation[c.segment[j]] += 0.5 * c.h[j] * (2 * c.kappa[j] + (m0 + m1) / c.K[j]);
  }
  for (std::size_t k = 0; k < in.segments.size(); ++k) st.bend.push_back(rotation[k] / in.segments[k].length);
  return st;
}

}  // namespace ph::gripper
