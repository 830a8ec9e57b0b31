#include "core/guide.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

#include "core/planner.hpp"

namespace ph {
namespace {


struct CellArm {
  bool free = false;
  double clearance = 0.0, tip_error = 0.0;
};

// The coarse arm at a base position, facing the target, in the field at the arrival time t_a; its
// clearance against each obstacle where it is then (moving ones over [t_a - w, t_a + w] when swept,
// left out when not).
CellArm evaluate_cell(const Scene& s, const Vec3& base, double t_a, double w, bool sweep, const GuideOptions& o) {
  const PotentialField f = field_at(s, t_a);
  BackboneOptions bo = backbone_options(s, o.arc_steps);
  bo.self_avoidance.reset();  // the coarse arm leaves the arm's own points out
  const Vec3 dir = world_direction(s, facing_heading(base, f.target, s.robot.heading));
  const Backbone b = sliding_mode_backbone(base, dir, f, bo);
  CellArm c;
  c.clearance = 1e300;
  for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
    const Obstacle& ob = s.obstacles[k];
    const bool moving = ob.velocity.squaredNorm() > 0.0;
    if (moving && !sweep) continue;  // the way once the moving obstacles have passed
    const Vec3 a = ob.center_at(moving ? t_a - w : t_a), e = ob.center_at(moving ? t_a + w : t_a);
    for (const Vec3& p : b.points) c.clearance = std::min(c.clearance, segment_distance(p, a, e) - ob.radius);
  }
  c.tip_error = (b.points.back() - f.target).norm();
  c.free = c.clearance >= o.min_clearance;
  return c;
}

}  // namespace

double segment_distance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double u = d.squaredNorm() > 0.0 ? std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - a - u * d).norm();
}

double facing_heading(const Vec3& base, const Vec3& target, double fallback) {
  const double dx = target.x() - base.x(), dy = target.y() - base.y();
  return std::hypot(dx, dy) > 1e-9 ? std::atan2(dy, dx) : fallback;
}

GuideOptions guide_options(const Scene& s) {
  GuideOptions o;
  const double k = s.robot.length / 0.33;
  o.cell *= k, o.min_clearance *= k, o.preferred_clearance *= k, o.goal_error *= k;
  const double pairs = static_cast<double>(o.arc_steps + 1) * std::max<std::size_t>(6, s.obstacles.size());
  o.max_cells = static_cast<int>(std::min<double>(o.max_cells, 60000.0 * 49.0 * 6.0 / pairs));
  return o;
}

GuideRoute plan_guide(const Scene& s, const Vec3& base, double t, bool sweep, const GuideOptions& options) {
  GuideRoute r;
  GuideOptions o = options;
  const Vec3 target = field_at(s, t).target;
  // the grid: the box around the base and the target, 2 L beyond it on every side (and at least 0.5 m)
  const double margin = std::max(0.5, 2.0 * s.robot.length);
  const double x0 = std::min(base.x(), target.x()) - margin, x1 = std::max(base.x(), target.x()) + margin;
  const double y0 = std::min(base.y(), target.y()) - margin, y1 = std::max(base.y(), target.y()) + margin;
  constexpr double kMaxGrid = 250000.0;  // cells in the grid (its arrays), whatever the scene's extent
  o.cell = std::max(o.cell, std::sqrt((x1 - x0) * (y1 - y0) / kMaxGrid));
  r.cell = o.cell;
  const int i0 = static_cast<int>(std::floor((x0 - base.x()) / o.cell)), i1 = static_cast<int>(std::ceil((x1 - base.x()) / o.cell));
  const int j0 = static_cast<int>(std::floor((y0 - base.y()) / o.cell)), j1 = static_cast<int>(std::ceil((y1 - base.y()) / o.cell));
  const int ni = i1 - i0 + 1, nj = j1 - j0 + 1;
  const auto index = [&](int i, int j) { return (i - i0) * nj + (j - j0); };
  const auto position = [&](int id) {
    return Vec3(base.x() + (id / nj + i0) * o.cell, base.y() + (id % nj + j0) * o.cell, base.z());
  };
  const std::size_t n = static_cast<std::size_t>(ni) * static_cast<std::size_t>(nj);
  std::vector<double> cost(n, 1e300), length(n, 0.0);
  std::vector<int> parent(n, -1);
  std::vector<char> closed(n, 0);
  const double v = std::max(1e-6, s.robot.base_speed);
  const auto heuristic = [&](const Vec3& p) { return std::max(0.0, std::hypot(p.x() - target.x(), p.y() - target.y()) - s.robot.length); };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const int start = index(0, 0);
  cost[start] = 0.0;
  open.push({heuristic(base), start});
  int best = start, goal = -1;
  double best_error = 1e300, goal_error = 0.0;
  while (!open.empty() && r.cells_evaluated < o.max_cells) {
    const auto [f, id] = open.top();
    open.pop();
    if (closed[id]) continue;
    const Vec3 p = position(id);
    const double t_a = t + length[id] / v;
    const CellArm arm = evaluate_cell(s, p, t_a, std::min(10.0, o.window + 0.25 * (t_a - t)), sweep, o);
    ++r.cells_evaluated;
    closed[id] = 1;
    if (!arm.free && id != start) continue;  // the base's own cell is where it is, free or not
    if (arm.tip_error < best_error) best_error = arm.tip_error, best = id;
    if (arm.tip_error <= o.goal_error && arm.free) {
      goal = id, goal_error = arm.tip_error;
      break;
    }
    const double weight = 1.0 + 3.0 * std::max(0.0, (o.preferred_clearance - arm.clearance) / o.preferred_clearance);
    const int ci = id / nj + i0, cj = id % nj + j0;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj) {
        if (!di && !dj) continue;
        const int a = ci + di, b = cj + dj;
        if (a < i0 || a > i1 || b < j0 || b > j1) continue;
        const int k = index(a, b);
        if (closed[k]) continue;
        const double step = o.cell * std::hypot(di, dj);
        if (cost[id] + weight * step < cost[k]) {
          cost[k] = cost[id] + weight * step, length[k] = length[id] + step, parent[k] = id;
          open.push({cost[k] + heuristic(position(k)), k});
        }
      }
  }
  r.found = goal >= 0;
  r.exhausted = !r.found && !open.empty() && r.cells_evaluated >= o.max_cells;
  const int end = r.found ? goal : best;
  r.end_tip_error = r.found ? goal_error : best_error;
  for (int id = end; id >= 0; id = parent[id]) r.points.push_back(position(id));
  std::reverse(r.points.begin(), r.points.end());
  r.points.front() = base;
  for (std::size_t k = 1; k < r.points.size(); ++k) r.length += (r.points[k] - r.points[k - 1]).norm();
  return r;
}

}  // namespace ph
