#pragma once
// A spatial PH curve from its quaternion preimage of any degree n (math-spec section 2):
//   A(xi) = sum_j A_j B_j^n(xi),  p'(xi) = A(xi) i A*(xi) [3.4],  degree 2n + 1.
#include <vector>

#include "core/quaternion.hpp"

namespace ph {

enum class EnergyKind {
  bending,  // E = 1/2 int kappa^2 ds [3.45] (default)
  darboux,  // E = 1/2 int (kappa^2 + tau^2) ds [1.1, 3.28]
};

struct PhCurve {
  Vec3 origin = Vec3::Zero();  // p(0)
  std::vector<Quat> preimage;  // A_0 .. A_n, n >= 0
};

inline int preimage_degree(const PhCurve& c) { return static_cast<int>(c.preimage.size()) - 1; }
inline int curve_degree(const PhCurve& c) { return 2 * preimage_degree(c) + 1; }

// Bernstein coefficients d_0 .. d_2n of the hodograph:
//   d_k = sum_j C(n,j) C(n,k-j) / C(2n,k) A_j i A_{k-j}*.
std::vector<Vec3> hodograph_coefficients(const std::vector<Quat>& preimage);
// Bernstein coefficients sigma_0 .. sigma_2n of the parametric speed |A(xi)|^2 [3.9, A.5].
std::vector<double> speed_coefficients(const std::vector<Quat>& preimage);

// Bezier control points p_0 .. p_{2n+1}: p_0 = origin, p_{k+1} = p_k + d_k / (2n + 1) ([3.26] for n = 2).
std::vector<Vec3> control_points(const PhCurve& c);
// Exact arc length (1 / (2n + 1)) sum_k sigma_k.
double arc_length(const PhCurve& c);

// Preimage and its derivatives at xi.
Quat preimage_at(const PhCurve& c, double xi);

Vec3 point(const PhCurve& c, double xi);
Vec3 hodograph(const PhCurve& c, double xi);     // p'(xi) [3.4]
double parametric_speed(const PhCurve& c, double xi);  // sigma(xi) = |A(xi)|^2 = |p'(xi)|

struct Derivatives {
  Vec3 d1, d2, d3;  // p', p'', p''' [3.27]
};
Derivatives derivatives(const PhCurve& c, double xi);

// Curvature and torsion [3.29]. kappa = +infinity at a singular point (A = 0, hence p' = p'' = 0: a cusp).
// tau is 0 where |p' x p''| <= 1e-12 |p'| |p''| (straight or inflection points, where it is 0/0): never NaN.
double curvature(const Derivatives& d);
double torsion(const Derivatives& d);
double curvature(const PhCurve& c, double xi);
double torsion(const PhCurve& c, double xi);

// Energy functional  bending: 1/2 int_0^1 kappa^2 sigma dxi,  darboux: 1/2 int_0^1 (kappa^2 + tau^2) sigma dxi
// (units 1/length; +infinity if the curve has a singular point at a node).
// With `nodes`: one Gauss-Legendre rule of that many points on [0, 1]. Without: adaptive (see
// adaptive_energy) to `rel_tol`, which resolves the torsion spikes of darboux near inflections and the
// curvature peaks of nearly straight arms that a single rule misses.
double energy(const PhCurve& c, EnergyKind kind, int nodes);
double energy(const PhCurve& c, EnergyKind kind, double rel_tol = 1e-12);

const char* energy_name(EnergyKind kind);

// Fast path for solvers: the energy straight from the hodograph's Bernstein coefficients
// d_0..d_N (any frame; the energy has units 1 / length of d), with the Bernstein values of degrees
// N, N-1, N-2 at the Gauss-Legendre nodes tabulated once per (N, nodes) and shared.
constexpr int kMaxTabulatedDegree = 16;  // hodograph degree (preimage degree 8)
struct EnergyTable {
  int degree = 0;  // N, the hodograph's degree (2n)
  std::vector<double> w;
  std::vector<double> b1, b2, b3;  // node-major: B^N_k, B^{N-1}_k, B^{N-2}_k at each node
};
const EnergyTable& energy_table(int hodograph_degree, int nodes);  // 1 <= degree <= 16; immutable, cached
double hodograph_energy(const Vec3* d, const EnergyTable& t, EnergyKind kind);

// A composite Gauss-Legendre rule: `nodes` points on each panel [breaks[i], breaks[i+1]] of [0, 1].
struct CompositeRule {
  std::vector<double> breaks{0.0, 1.0};
  int nodes = 16;
};
EnergyTable energy_table(int hodograph_degree, const CompositeRule& rule);  // built on demand

// Adaptive quadrature of the energy of hodograph d_0..d_N: a panel is split in two while its energy and
// the sum over its halves differ by more than rel_tol of the total (each panel evaluated on the
// hodograph's Bernstein coefficients restricted to it). Returns the energy (the sum over the accepted
// panels' halves) and the rule of the accepted panels, itself accurate to about rel_tol, which a
// solver can hold fixed while it moves its parameters.
struct AdaptiveEnergy {
  double energy = 0.0;
  CompositeRule rule;
};
AdaptiveEnergy adaptive_energy(const Vec3* d, int hodograph_degree, EnergyKind kind, double rel_tol,
                               int nodes = 16, int max_panels = 256);

}  // namespace ph
