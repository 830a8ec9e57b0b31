#pragma once
// The sliding-mode backbone along the arc and its reduced-order model (math-spec 5, thesis 3.4.1-3.4.2).
#include <optional>
#include <vector>

#include "core/potential.hpp"
#include "core/ikm.hpp"
#include "core/septic.hpp"

namespace ph {

// The arm's own points as obstacles (thesis 3.4.1: "the obstacles set may include the own manipulator
// points"): backbone points further back along the arc than 3 (2 radius + influence) repel the point
// being integrated like spheres of radius 2 radius (two arm sections touch when their centre lines are
// 2 radius apart), every 4th sample.
struct SelfAvoidance {
  double radius = 0.01;     // the arm's cross-section radius
  double influence = 0.02;  // rho0 of the self-repulsion
};

struct BackboneOptions {
  double length = 0.33;     // L
  double kappa_max = 2.0;   // the curvature bound kappa_max [3.46] when kappa_profile is empty
  int steps = 256;          // arc steps: Delta s = L / steps
  // kappa_max(s) [3.46] (a thicker base bends less): values at s_j = j L / (n - 1), linear in between
  std::vector<double> kappa_profile;
  std::optional<SelfAvoidance> self_avoidance;
  double k_rep = 2.0;       // gain of the self-repulsion
  double kappa_at(double s) const;
};

// The backbone, integrated along s in [0, L] (not in time) [3.52-3.54]: dp/ds = T and T turned toward
// T_d = -grad Phi / |grad Phi| by min(kappa_max Delta s, angle(T, T_d)) each step (the discrete sliding
// mode without chattering). Between samples it is a circular arc about `axis[i]` through `turn[i]`.
struct Backbone {
  double length = 0.0, ds = 0.0;
  std::vector<Vec3> points;    // p(s_i), s_i = i ds, i = 0..steps
  std::vector<Vec3> tangents;  // T(s_i), unit
  std::vector<Vec3> axis;      // rotation axis of step i (unit; arbitrary when turn[i] = 0)
  std::vector<double> turn;    // angle turned in step i, <= kappa_max ds
  std::vector<double> sigma;   // |sigma(s_i)|, sigma = |grad Phi| T + grad Phi [3.53]
  std::vector<double> lyapunov;  // V = |sigma|^2 (thesis Fig. 3.8)
  double max_curvature = 0.0;  // max_i turn[i] / ds
  // [3.56] |grad Phi| kappa_max > |Psi|, Psi = d|grad Phi|/ds T + d grad Phi/ds (finite differences),
  // checked at every step: the fraction of steps where it holds, and the first s where it fails.
  double existence_fraction = 1.0;
  std::optional<double> existence_fails_at;
};

Backbone sliding_mode_backbone(const Vec3& base, const Vec3& direction, const PotentialField& field,
                               const BackboneOptions& options);

Vec3 backbone_tangent(const Backbone& b, double s);  // T(s) on the circular pieces
Vec3 backbone_point(const Backbone& b, double s);    // p(s) on the circular pieces

// The reduced-order model: the septic PH curve through the backbone's GL polygon
// Delta r_k = (w_k / 2) L T(s_k), s_k = L t_k (length exactly L), continued from the previous step's
// curve. A planar or nearly planar backbone's polygon is often not realizable (docs/gl.md: a planar
// polygon is realizable only on one side of a fold), and an exact septic can wiggle about the backbone
// with a bending energy far above the backbone's own. Then the ROM is the septic fitted to the polygon
// to the backbone's positions at length exactly L (Levenberg-Marquardt on the preimage), marked `fit`.
enum class RomKind { exact, fit };
struct Rom {
  RomKind kind = RomKind::exact;
  std::vector<Vec3> polygon;          // the GL polygon of the backbone
  PhCurve curve;                      // cubic preimage
  std::vector<Vec3> control_points;   // 8
  double energy = 0.0;                // bending energy of the ROM curve
  double backbone_energy = 0.0;       // 1/2 sum (turn / ds)^2 ds of the backbone
  double error = 0.0;  // max_i |p_PH(s_i) - p(s_i)| at equal arc length over the backbone's samples
  bool septic_exact = false;          // the GL polygon was realizable
  // max_k |r_k - p(S_k)|, S_k = sum_{j<k} (w_j / 2) L: how far the polygon's own vertices are from the
  // backbone. A sliding-mode backbone's curvature jumps between 0 and kappa_max, and the 5-node rule
  // integrates such a tangent only to ~1e-2 L, which bounds what any curve through the polygon can do.
  double polygon_error = 0.0;
  bool tried_exact = false;  // a cold exact solve (or a continuation of an exact curve) was attempted
  // The curvature of the ROM curve itself against the bound kappa_max(s) [3.46] (rom_curvature below):
  // the curve the planner reports and the studio draws is judged, not the backbone.
  double max_curvature = 0.0;
  bool curvature_ok = true;
};

// The curvature of a PH curve against kappa_max(s) [3.46], sampled at 129 parameters uniform in xi, with
// s the arc length there: its largest curvature and largest kappa / kappa_max(s); `ok` while that ratio
// is at most `tolerance` (the planner's 1.05: the fit constrains the curvature at 33 samples, and a
// septic's curvature can peak a little between them).
struct CurvatureCheck {
  double max_curvature = 0.0, worst_ratio = 0.0;
  bool ok = true;
};
constexpr double kRomCurvatureTolerance = 1.05;
CurvatureCheck rom_curvature(const PhCurve& c, const BackboneOptions& bound, double tolerance = kRomCurvatureTolerance);
struct RomHistory {
  std::optional<std::vector<Quat>> septic;  // the previous ROM curve's preimage
  RomKind kind = RomKind::fit;
  int steps_since_exact_try = 0;
};
// `bound` gives kappa_max(s): an exact septic beyond it is not kept, and the fit is constrained to it.
Rom reduced_order_model(const Backbone& b, const RomHistory& previous, const BackboneOptions& bound);

// xi with arc length s along the curve (0 <= s <= its length), by Newton on the polynomial arc length.
double parameter_at_arc_length(const PhCurve& c, double s, double start = -1.0);

}  // namespace ph
