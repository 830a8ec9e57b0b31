#pragma once
// Gauss-Legendre quadrature on [0, 1], used for the bending-energy integrals (math-spec section 2).
#include <vector>

namespace ph {

struct QuadratureRule {
  std::vector<double> nodes;    // in (0, 1), increasing
  std::vector<double> weights;  // sum to 1
};

// The n-point Gauss-Legendre rule mapped to [0, 1] (exact for polynomials of degree 2n - 1).
// Nodes are Newton-refined roots of P_n; n >= 1.
QuadratureRule gauss_legendre(int n);

// A cached rule for the sizes the solvers use on their hot paths (immutable after first use).
const QuadratureRule& gauss_legendre_cached(int n);

}  // namespace ph
