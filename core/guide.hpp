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

struct GuideOptions {
  double cell = 0.02;                 // grid spacing (m)
  double min_clearance = 0.006;       // a cell is free when its coarse arm keeps this from every obstacle
  double preferred_clearance = 0.04;  // below this, a cell costs more (the route keeps away when it can)
  double goal_error = 0.02;           // a goal cell's coarse arm ends this close to the target
  int arc_steps = 48;                 // the coarse arm's steps (the planner's own arm uses scene arc_steps)
  double window = 0.6;                // a moving obstacle is swept over arrival -+ (window + 0.25 ahead)
  int max_cells = 60000;              // search budget (cells evaluated)
};

struct GuideRoute {
  bool found = false;           // a goal cell was reached
  bool waits_on_moving = false; // no route with the moving obstacles' sweeps, one without them
  std::vector<Vec3> points;     // base positions (ground plane) from the current base to the goal (or to
                                // the reachable cell whose arm ends nearest the target when not found)
  double length = 0.0;          // along points
  double end_tip_error = 0.0;   // the coarse arm's tip error at the last point
  int cells_evaluated = 0;
};

// The heading at which the base faces the target (the guided planner's heading law).
double facing_heading(const Vec3& base, const Vec3& target, double fallback);

// The search from `base` at time t. Moving obstacles: when `sweep_moving`, a cell reached after a route of
// length g (at the base speed, arrival t + g / v_d) is free only if the arm clears each moving obstacle over
// [arrival - w, arrival + w], w = window + 0.25 (g / v_d); otherwise they count where they are at t.
GuideRoute plan_guide(const Scene& scene, const Vec3& base, double t, bool sweep_moving, const GuideOptions& options = {});

}  // namespace ph
