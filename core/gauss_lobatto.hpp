#pragma once
// Gauss-Lobatto quadrature and the Gauss-Lobatto control polygon of a PH curve
// (math-spec 4, thesis 3.3, [3.30]-[3.35]).
#include <vector>

#include "core/ph_curve.hpp"

namespace ph {

// The m-node Gauss-Lobatto rule on [-1, 1] (m >= 2): end nodes -1 and +1, interior nodes the roots of
// P'_{m-1}, weights 2 / (m (m - 1) P_{m-1}(x_k)^2); the weights sum to 2. Nodes increase.
struct GaussLobattoRule {
  std::vector<double> nodes;
  std::vector<double> weights;
};
GaussLobattoRule gauss_lobatto(int m);
const GaussLobattoRule& gauss_lobatto_cached(int m);  // immutable after first use

// The GL polygon [3.32]: r_0 = p(0), r_{k+1} = r_k + (w_k / 2) p'((1 + x_k) / 2), k = 0..m-1
// (m edges, m + 1 points). For a PH curve of degree 2n + 1 and m >= n + 2 it is rectifying: r_m = p(1)
// and its length equals the arc length.
std::vector<Vec3> gauss_lobatto_polygon(const PhCurve& curve, int m);

double polygon_length(const std::vector<Vec3>& polygon);

}  // namespace ph
