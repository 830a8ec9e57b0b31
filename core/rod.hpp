#pragma once
// The Euler-Bernoulli rod of math-spec 6 [4.7]-[4.15], [5.7]-[5.9]: inextensible, unshearable, clamped
// at the origin pointing along +x, loaded by chamber pressures, a tip force, a tip moment and its own
// weight. Two solvers, both by shooting on the base moment:
//   - planar: bending in the xy-plane, state (x, y, tangent, m);
//   - spatial: a Kirchhoff rod with a rotation-frame state (position, unit quaternion, moment), no
//     polar/azimuth angles (those of [4.11]-[4.13] are singular for a straight arm).
//
// Body frame: d1 = tangent (+x at the base), d2 = +y and d3 = +z at the base, carried along by the
// rotation. A chamber sits in the cross-section at angle phi from d2 toward d3; its pressure pushes
// its centroid's layer to extend, so its moment is Psi p (sin phi, -cos phi) on (d2, d3) (math-spec 6:
// M = Psi p). A chamber at phi = pi (the -y side) bends the rod toward +y, about +z.
#include <optional>
#include <string>
#include <vector>

#include "core/quaternion.hpp"
#include "core/result.hpp"

namespace ph {

constexpr double kRodPi = 3.14159265358979323846;

struct Chamber {
  double angle = kRodPi;    // phi: direction of the chamber's centroid in the cross-section (rad)
  double moment_arm = 0.0;  // Psi = chamber area x centroid distance from the neutral layer (m^3) [4.1, 5.4]
  double pressure = 0.0;    // gauge pressure (Pa)
};

struct RodSegment {
  double length = 0.0;  // m
  double E = 0.0;       // Young's modulus (Pa)
  double I = 0.0;       // second moment of area about the neutral axis (m^4)
  std::vector<Chamber> chambers;  // none: a passive segment
  double poisson = 0.45;           // nu: torsional stiffness G J = E I / (1 + nu) (J = 2 I, G = E / 2(1 + nu))
  double pressure_min = 0.0;       // the actuator's range (Pa), used by the inverse model
  double pressure_max = 2.5e5;
};

// A segment without chambers.
RodSegment passive_segment(double length, double E, double I);
// A segment with one chamber on the -y side (bends toward +y in the xy-plane): the planar finger.
RodSegment single_chamber_segment(double length, double E, double I, double moment_arm, double pressure);

// Mean chamber pressure, the p of the stiffening (E + p) I [4.6] (one chamber: its pressure).
double mean_pressure(const RodSegment& s);
// Bending stiffness under pressure (E + mean p) I [4.6].
double bending_stiffness(const RodSegment& s);
// Active moment on (d2, d3): sum Psi_j p_j (sin phi_j, -cos phi_j).
Eigen::Vector2d active_moment(const RodSegment& s);

enum class MomentModel {
  local,       // a chamber bends only its own segment (physical; the default)
  cumulative,  // the thesis's [4.24]: distal active moments add into the proximal segments
};
const char* moment_model_name(MomentModel m);

struct RodLoads {
  Vec3 tip_force = Vec3::Zero();   // N
  Vec3 tip_moment = Vec3::Zero();  // N m
  double line_density = 0.0;       // kg / m (self-weight rho_lin g)
  Vec3 gravity = Vec3::Zero();     // m / s^2
};

struct RodOptions {
  int steps_per_segment = 200;  // RK4 steps of the final integration
  MomentModel model = MomentModel::local;
  // A base moment known to lie near the wanted equilibrium (a solution of a nearby problem): the
  // shooting starts from it instead of the load continuation from the straight rod.
  std::optional<Vec3> initial_base_moment;
};

struct RodSolution {
  std::vector<Vec3> points;   // backbone samples, base first
  std::vector<Quat> frames;   // body frame (d1, d2, d3) at each sample as a unit quaternion
  std::vector<double> s;      // arc length at each sample
  std::vector<double> theta;  // planar solver only: tangent angle at each sample
  // Mean body curvature (twist, about d2, about d3) of each segment, (1/l) int u ds: what the inverse
  // model's equivalent curvature means.
  std::vector<Vec3> segment_curvature;
  // Mean body components of the internal moment of the loads, (1/l) int R^T m ds, per segment: with
  // the active moment M_a, segment_curvature = K^-1 (segment_load_moment + M_a) (constant K per segment).
  std::vector<Vec3> segment_load_moment;
  Vec3 base_moment = Vec3::Zero();  // the shooting unknown m(0)
  int iterations = 0;               // Newton iterations of the final (fine) shooting
};

// Validation shared by both solvers (and the inverse model): names the field, value and reason.
std::optional<Error> validate_segments(const std::vector<RodSegment>& segments);
std::optional<Error> validate_loads(const RodLoads& loads);

// The planar rod (xy-plane). Per unit length: x' = cos theta, y' = sin theta,
// theta' = (m + M_a(s)) / ((E + p) I), m' = -(cos theta N_y - sin theta N_x), with N(s) = F_tip +
// rho g (L - s) the force of the loads distal to s and M_a the active moment about z (the segment's own,
// or also every distal one, by `model`). Refuses out-of-plane loads or chamber moments.
Result<RodSolution> solve_planar_rod(const std::vector<RodSegment>& segments, const RodLoads& loads,
                                     const RodOptions& options = {});

// The spatial Kirchhoff rod: r' = R d1, R' = R [u]x, m' = -r' x N(s), with the body curvature
// u = K^-1 (R^T m + M_a), K = diag(G J, (E + p) I, (E + p) I). Shooting on m(0) in R^3 by damped Newton
// with the variational equations Phi' = R K^-1 R^T (Dm + [m]x Phi), Dm' = -[N]x [R d1]x Phi.
Result<RodSolution> solve_spatial_rod(const std::vector<RodSegment>& segments, const RodLoads& loads,
                                      const RodOptions& options = {});

// True when the planar solver applies: every chamber moment is about z and every load in the xy-plane.
bool is_planar_problem(const std::vector<RodSegment>& segments, const RodLoads& loads);
// The planar solver where it applies, else the spatial one.
Result<RodSolution> solve_rod(const std::vector<RodSegment>& segments, const RodLoads& loads,
                              const RodOptions& options = {});

}  // namespace ph
