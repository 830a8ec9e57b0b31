#pragma once
// The global guide of the default planner (issue 18, docs/planner.md "The guided planner"): a best-first
// search (A*) over a grid of the ground plane for the holonomic base. A cell is a base position; the arm
// there is the sliding-mode backbone [3.52-3.54] from the base turned to face the target, so a cell is
// free when *that arm* keeps a clearance from every obstacle where the obstacle will be when the base
// arrives (moving obstacles swept over a time window around the arrival). Goal cells are those whose
// arm ends within `goal_error` of the target. The thesis's base law [3.50] feels only the field at the
// base; the guide judges each base position by the whole arm, which is what escapes APF's local minima.
#include <vector>

#include "core/backbone.hpp"
#include "core/potential.hpp"

namespace ph {

struct Scene;

// Lengths for the thesis's arm (L = 0.33 m); guide_options scales them with the scene's L.
struct GuideOptions {
  double cell = 0.02;                 // grid spacing (m); coarser where the grid would exceed 250 000 cells
  double min_clearance = 0.006;       // a cell is free when its coarse arm keeps this from every obstacle
  double preferred_clearance = 0.04;  // below this, a cell costs more (the route keeps away when it can)
  double goal_error = 0.02;           // a goal cell's coarse arm ends this close to the target
  int arc_steps = 48;                 // the coarse arm's steps (the planner's own arm uses scene arc_steps)
  double window = 0.6;                // a moving obstacle is swept over arrival -+ (window + 0.25 ahead), at most 10 s
  int max_cells = 60000;              // search budget (cells evaluated; fewer with many obstacles)
};
// The options above scaled by L / 0.33 m, and the budget cut so that a search evaluates at most about
// 1.8e7 arm-point / obstacle distances (60 000 cells of 49 points and 6 obstacles).
GuideOptions guide_options(const Scene& scene);

struct GuideRoute {
  bool found = false;           // a goal cell was reached
  bool waits_on_moving = false; // no route with the moving obstacles' sweeps, one without them
  std::vector<Vec3> points;     // base positions (ground plane) from the current base to the goal (or to
                                // the reachable cell whose arm ends nearest the target when not found)
  double length = 0.0;          // along points
  double end_tip_error = 0.0;   // the coarse arm's tip error at the last point
  double cell = 0.0;            // the grid spacing searched
  int cells_evaluated = 0;
  bool exhausted = false;       // the search stopped at its budget (max_cells), not at the grid's end
};

// Distance from x to the segment a-b.
double segment_distance(const Vec3& x, const Vec3& a, const Vec3& b);

// The heading at which the base faces the target (the guided planner's heading law).
double facing_heading(const Vec3& base, const Vec3& target, double fallback);

// The search from `base` at time t. A cell reached after a route of length g is judged at its arrival
// t_a = t + g / v_d. Moving obstacles: when `sweep_moving`, the cell's arm must clear each over
// [t_a - w, t_a + w], w = min(10 s, window + 0.25 (t_a - t)); otherwise they are left out (the way once
// they have passed, which the planner waits for).
GuideRoute plan_guide(const Scene& scene, const Vec3& base, double t, bool sweep_moving, const GuideOptions& options);

}  // namespace ph
