#pragma once
// The three-finger gripper of thesis chapter 5 (math-spec 7), first part: the mushroom cap, and each
// finger's desired shape for a form-enclosure grasp with its conformity error and phalange pressures.
//
// Frames. The gripper's axis is the world z axis, the palm at z = 0, the fingers hanging down (base
// tangent -z). The cap is axisymmetric about the same axis, below the palm. Each finger bends in the
// vertical plane through the axis at its azimuth: in-plane coordinates (u, w) = (distance from the
// axis, height).
//
// The construction (docs: the header is the reference until the gripper's document exists):
//   1. The cap's meridian (rho, z), from its top (rho = 0) down its outside past its widest point to
//      its rim (a mushroom cap curls in under its widest point).
//   2. The contact path: the meridian offset outward by half the finger's thickness, from the widest
//      point down to the rim, continued straight along the rim's tangent; above it, a vertical segment
//      from the finger's base, which sits at the widest offset radius (the grasp's opening).
//   3. The desired shape: a planar PH septic of length exactly L from the base pose, p'(xi) = w(xi)^2
//      with w a complex cubic fitted (least squares, w(0) fixed by the base tangent) to
//      sqrt(L) exp(i theta / 2), theta the contact path's tangent angle at s = L xi. Its conformity
//      error is its distance to the contact path over the part that touches the cap (mean, max). It
//      must not come closer to the cap than half the finger's thickness: where it would, the path is
//      offset by a margin until it does not. (The quintic Hermite interpolant of the end poses alone
//      misses the path by 13-29 mm; this septic by 1-2 mm.)
//   4. The pressures: the inverse Euler-Bernoulli model per phalange (core/eb_inverse).
#include <array>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "core/eb_inverse.hpp"
#include "core/ikm.hpp"
#include "core/result.hpp"

namespace ph::gripper {

// An index of a cap's boundary for cap_distance (index_cap): a grid of 1 mm cells over the cap and 20 mm
// around it, each with the boundary segments that can be nearest to a point in it, and horizontal bands
// with the segments a ray from a point in it can cross. The answers are the brute force's, exactly.
struct CapIndex {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double h = 1e-3;
  int nx = 0, ny = 0;
  std::vector<int> cell_start, cell_segments;  // cell k's candidates: cell_segments[cell_start[k] .. cell_start[k + 1])
  std::vector<int> band_start, band_segments;  // band j's (rows of cells) segments for the inside test
};

struct CapProfile {
  std::vector<Eigen::Vector2d> meridian;  // (rho, z) from the top (rho = 0) to the rim, m
  std::shared_ptr<const CapIndex> index;  // built by index_cap for the meridian as it is (none: brute force)
};
// Builds cap.index for its meridian (a few ms; a grasp does it once).
void index_cap(CapProfile& cap);
// A spherical cap: radius R, centre height zc, from the top to the polar angle theta_rim (> pi/2: the
// rim curls under the widest point).
CapProfile spherical_cap(double R, double zc, double theta_rim, int samples = 96);
// A flatter, ellipsoidal cap: semi-axes a (radial) and c (vertical).
CapProfile ellipsoidal_cap(double a, double c, double zc, double theta_rim, int samples = 96);
// A contour as an image pipeline would give it: (rho, z) points, top first; refused when it does not
// start on the axis, is not finite, or repeats a point (one that crosses itself is not detected).
Result<CapProfile> contour_cap(const std::vector<Eigen::Vector2d>& points);

// The widest point of the meridian (largest rho): its index.
std::size_t widest(const CapProfile& cap);

// The signed distance from q = (rho, z), rho >= 0, to the cap's surface: negative inside (the region the
// meridian, the chord from its rim to the axis and the axis bound; the chord is the cap's underside). `normal`, when given, receives the
// outward unit normal of the surface at its closest point, in (rho, z).
double cap_distance(const CapProfile& cap, const Eigen::Vector2d& q, Eigen::Vector2d* normal = nullptr);
// The closest approach of a Bezier curve in (u, w, 0) to the cap, less half the finger's thickness
// (negative: the finger cuts into the cap), over 201 samples of its arc length `length`; |u| is the
// distance from the axis (a finger that crosses it meets the cap's far side).
double curve_clearance(const CapProfile& cap, const std::vector<Vec3>& control_points, double length, double thickness);

// A planar PH septic p'(xi) = w(xi)^2 in the plane's complex coordinates u + i w, w a cubic in
// Bernstein form: its control points from p_0, its exact length int |w|^2, its signed curvature
// kappa = 2 Im(conj(w) w') / |w|^4 (positive: turning counter-clockwise in (u, w)).
using Preimage = std::array<std::complex<double>, 4>;
std::vector<Vec3> septic_control_points(const Vec3& base, const Preimage& w);
double septic_length(const Preimage& w);
double septic_curvature(const Preimage& w, double xi);

// The goal's least clearance: 10 um (its 201 arc-length samples are ~0.4 mm apart: between two the
// curve can dip by h^2 kappa / 8 < 1 um).
constexpr double kGoalClearance = 1e-5;

struct FingerGoal {
  double length = 0.0;
  double base_u = 0.0;               // the base's distance from the axis (the widest offset radius)
  std::vector<Eigen::Vector2d> path; // the contact path (u, w) by arc length from the base, to length L
  double contact_start = 0.0;        // arc length where the path meets the cap
  std::vector<Vec3> control_points;  // the desired PH septic in the plane's (u, w, 0) coordinates
  Preimage preimage{};  // its w (u + i w coordinates): p'(xi) = w(xi)^2, Bernstein form
  double conformity_mean = 0.0, conformity_max = 0.0;  // m, over the contact part
  double clearance = 0.0;            // the closest approach of the centreline to the cap minus t/2 (m), >= kGoalClearance
  double margin = 0.0;               // the extra offset of the path that made it so (m)
  InverseSolution pressures;         // per phalange
  std::vector<Vec3> rod_control_points;  // the same shape in the rod frame of core/rod.hpp
};

// The finger of `segments` (its phalanges; the thickness t is the cross-section's height, given) on
// `cap`. Refuses a finger shorter than the way down to the cap, a cap whose offset path has no
// point at arc length L, or a PH curve the IKM cannot build.
Result<FingerGoal> finger_goal(const CapProfile& cap, const std::vector<RodSegment>& segments, double thickness);

}  // namespace ph::gripper
