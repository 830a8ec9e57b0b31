#pragma once
// Inverse kinematics: the length-constrained spatial PH quintic Hermite interpolant
// (math-spec section 3, thesis section 3.2, [3.17]-[3.26]).
//
// Given the base pose (p_s, d_s), the tip pose (p_f, d_f) and the arm length L > |p_f - p_s|,
// every interpolant is fixed by two free angles (psi0, psi2) (psi1 = 0 fixes the gauge), with mu^2
// the smaller root of the biquadratic [3.20] (the larger one misses the length: docs/ikm.md).
// solve_ikm searches the whole torus [-pi, pi)^2 for the local minima of the chosen energy
// ("branches") and returns the lowest; solve_ikm_warm follows one branch while the tip moves.
#include <optional>
#include <string>
#include <vector>

#include "core/ph_curve.hpp"
#include "core/result.hpp"

namespace ph {

struct Pose {
  Vec3 point = Vec3::Zero();
  Vec3 direction = Vec3::UnitX();  // any non-zero length; normalised by the solver
};

struct IkmProblem {
  Pose base;            // p_s, d_s
  Pose tip;             // p_f, d_f
  double length = 0.0;  // L
  EnergyKind energy = EnergyKind::bending;
};

// Which positive root mu^2 of c2 mu^4 + c1 mu^2 + c0 = 0 [3.20]. The smaller one gives the length L;
// the larger one interpolates the end poses but not the length (kept for study, never a branch).
enum class RootSheet { smaller, larger };
const char* root_name(RootSheet r);

// One local minimum of the energy over the torus of free angles.
struct IkmBranch {
  double psi0 = 0.0, psi2 = 0.0;  // in [-pi, pi); psi1 = 0
  RootSheet root = RootSheet::smaller;
  double mu = 0.0;      // sqrt of the root of [3.20], canonical frame (chord = 1)
  double energy = 0.0;  // chosen functional, physical units (1/m)
  CompositeRule rule;   // the quadrature `energy` converged with (warm starts begin with it)
};

struct IkmSolution {
  PhCurve curve;                     // physical frame; preimage A_0, A_1, A_2 (psi1 = 0)
  std::vector<Vec3> control_points;  // p_0 .. p_5, generated from curve.preimage [3.26]
  IkmBranch branch;                  // the branch this solution lies on
  double length = 0.0;               // achieved arc length (exact from the preimage)
  std::vector<IkmBranch> branches;   // every local minimum found, lowest energy first
  bool straight = false;             // L equals the chord: the straight segment, the only interpolant
  Quat frame{1, 0, 0, 0};            // canonical frame B of the angles (B i B* = chord direction)
  bool branch_switched = false;      // warm start only: the solution left the previous branch
  std::string switch_reason;         // why, when branch_switched
};

struct IkmOptions {
  int grid = 24;                  // coarse samples per angle over [-pi, pi)
  int search_nodes = 16;          // Gauss-Legendre nodes for the grid and the first refinement
  // A branch's energy is converged when the adaptive quadrature (panels split until halving changes
  // nothing beyond this, relative) agrees with the rule the minimum was refined with; else the minimum
  // is refined again with the adapted rule.
  double energy_tolerance = 1e-10;
  int max_panels = 256;
  double angle_tolerance = 1e-9;  // Newton stops when its step is below this (rad)
  int max_candidates = 24;        // grid minima refined, lowest first
  int extra_starts = 4;           // further starts at low grid points away from those minima
};

struct IkmWarmOptions {
  IkmOptions search;
  bool rescan = false;     // also run the global search and switch if another branch is lower by
  double hysteresis = 0.02;  // more than this fraction of the current energy
  double max_jump = 0.35;  // a refined angle moving more than this (rad) means the branch was lost
};

// The refusal for invalid input (non-finite numbers, zero directions, coincident end points,
// a length not longer than the chord), or nullopt when the problem is well posed.
std::optional<Error> validate(const IkmProblem& problem);

// Full global search (cold start).
Result<IkmSolution> solve_ikm(const IkmProblem& problem, const IkmOptions& options = {});

// Warm start: continue `previous`'s branch on the (slightly changed) problem; see the header comment.
Result<IkmSolution> solve_ikm_warm(const IkmProblem& problem, const IkmSolution& previous,
                                   const IkmWarmOptions& options = {});

// The interpolant for explicit free angles [3.22]-[3.24], or nullopt where [3.20] has no positive
// root on that sheet. The problem must be valid (see validate) and not straight (L > chord).
std::optional<PhCurve> hermite_interpolant(const IkmProblem& problem, double psi0, double psi1,
                                           double psi2, RootSheet root = RootSheet::smaller);

// Energy of the interpolant at (psi0, psi2) with psi1 = 0, +infinity where infeasible;
// the function the solver minimises (exposed for tests and plots of the landscape).
double ikm_energy(const IkmProblem& problem, double psi0, double psi2, RootSheet root, int nodes);

}  // namespace ph
