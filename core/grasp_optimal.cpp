// The thesis's future work (section 5.6), "an optimal distribution of actuation inputs along the length of
// the soft fingers": the phalanges' pressures chosen so that each finger's equilibrium under the cap's
// contact is as close as possible to its form-enclosure goal, with its FSR at the set point, every
// pressure in its range and the cap in its equilibrium (docs/gripper.md, "The optimal pressures").
//
// One engine for both problems (a finger alone against the centred cap; the whole grasp, the cap's shift
// a variable and its equilibrium a constraint, and optionally each finger's FSR set point a variable with
// their mean fixed): minimise |r(x)|^2 subject to c(x) = 0 and bounds on x,
// by Gauss-Newton steps tangent to the constraints (Levenberg-damped, the components at a bound they
// would cross held), each followed by a restoration to c = 0 (minimum-norm Newton steps); a step is kept
// only when the constraints are met again and |r|^2 fell. Derivatives by forward differences.
#include <algorithm>
#include <cmath>
#include <iterator>

#include "core/grasp.hpp"

namespace ph::gripper {
namespace {

using V2 = Eigen::Vector2d;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// The goal as a fine polyline (its arc length sampled every L / 200).
std::vector<V2> goal_polyline(const FingerGoal& goal) {
  std::vector<double> s;
  for (int i = 0; i <= 200; ++i) s.push_back(goal.length * i / 200.0);
  std::vector<V2> out;
  for (const Vec3& p : bezier_points_at_arc_lengths(goal.control_points, s)) out.push_back(p.head<2>());
  return out;
}

// q minus its closest point on the polyline: its segments in runs of 8, a run skipped when its bounding
// box is farther than the best so far (the same answer as every segment's). `hint`, a segment index
// where the closest point is likely (a node's share of the length: node and goal have the same length
// L), is tried first, so that the runs far from it are skipped from the start.
V2 offset_to(const std::vector<V2>& line, const V2& q, std::size_t hint = 0) {
  constexpr std::size_t kRun = 8;
  V2 best = q - line[0];
  double best2 = best.squaredNorm();
  const auto segment = [&](std::size_t i) {
    const V2 a = line[i - 1], ab = line[i] - a;
    const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-30), 0.0, 1.0);
    const V2 d = q - (a + t * ab);
    if (d.squaredNorm() < best2) best = d, best2 = d.squaredNorm();
  };
  if (hint >= 1 && hint < line.size()) segment(hint);
  for (std::size_t start = 1; start < line.size(); start += kRun) {
    const std::size_t end = std::min(start + kRun, line.size());
    V2 lo = line[start - 1], hi = lo;
    for (std::size_t i = start; i < end; ++i) lo = lo.cwiseMin(line[i]), hi = hi.cwiseMax(line[i]);
    if ((q - q.cwiseMax(lo).cwiseMin(hi)).squaredNorm() >= best2) continue;
    for (std::size_t i = start; i < end; ++i) segment(i);
  }
  return best;
}

// The hint for node i of n on a polyline of m points: the segment at the node's share of the length.
std::size_t node_hint(std::size_t i, std::size_t n, std::size_t m) { return n < 2 || m < 2 ? 0 : 1 + (i * (m - 2) + (n - 1) / 2) / (n - 1); }

double max_distance(const std::vector<V2>& line, const ContactState& c) {
  double worst = 0.0;
  for (std::size_t i = 0; i < c.nodes.size(); ++i) worst = std::max(worst, offset_to(line, c.nodes[i], node_hint(i, c.nodes.size(), line.size())).norm());
  return worst;
}

// The objective is the q-norm of the nodes' distances: a smooth stand-in for the largest one (the
// reported measure), each distance in units of a scale (the whole grasp: its finger's bound, so that
// the fingers are traded by the verdict's measure; a finger alone: kScale), each node weighted by its
// share of the length.
// Gauss-Newton on a high power converges slowly from afar, so q rises by continuation, each stage
// starting from the last's optimum.
constexpr double kScale = 1e-3;
constexpr double kNorms[] = {2.0, 6.0, 16.0};

void shape_residual(const std::vector<V2>& line, const ContactState& c, double q, double scale, VectorXd& r, Index at) {
  const std::size_t n = c.nodes.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double share = i == 0 || i + 1 == n ? 0.5 : 1.0;
    const V2 d = offset_to(line, c.nodes[i], node_hint(i, n, line.size()));
    r.segment<2>(at + static_cast<Index>(2 * i)) = std::sqrt(share / static_cast<double>(n - 1)) * d * std::pow(d.norm() / scale, 0.5 * (q - 2));
  }
}

// The variables: every finger's pressures in bar, then (whole grasp) the cap's shift in mm, then (free set
// points) every finger's FSR set point in N.
constexpr double kPressureUnit = 1e5, kShiftUnit = 1e-3;
// free set points: each within this range of their mean (x mean), so that every finger keeps a sure and
// gentle contact
constexpr double kSetpointRange[] = {0.5, 2.0};
// Forward differences of 20 Pa and 1 um: the contact's energy is C1 in both; its solver converges to
// 1e-12 N m, far below what either changes.
constexpr double kDp = 20.0, kDd = 1e-6;

struct Eval {
  std::vector<ContactState> contacts;
  VectorXd r, c;
  double objective = 0.0;
  bool converged = true;
};

struct Grasp {
  const std::vector<FingerSpec>& fingers;
  const std::vector<const FingerGoal*>& goals;
  const CapProfile& cap;
  double contact_stiffness, stem_stiffness;
  std::vector<double> setpoints, creep;
  V2 push = V2::Zero();
  bool cap_free = false;  // the whole grasp: the cap's shift is a variable, its equilibrium a constraint
  // free set points: each finger's set point a variable within kSetpointRange of `mean`, their mean `mean`
  bool free_setpoints = false;
  double mean = 0.0;
  double q = 2.0;         // the objective's norm
  std::vector<std::vector<V2>> lines;
  std::vector<double> scales;  // each finger's distance unit (m)
  std::vector<Index> first;    // finger f's first variable
  Index shift_at = -1, setpoint_at = -1;  // the first shift and set point variables
  Index n = 0, m = 0;          // variables, constraints
  VectorXd lo, hi;

  Grasp(const std::vector<FingerSpec>& fs, const std::vector<const FingerGoal*>& gs, const CapProfile& c, double k, double k_stem)
      : fingers(fs), goals(gs), cap(c), contact_stiffness(k), stem_stiffness(k_stem) {}

  void setup(bool free_cap, bool free_sp = false) {
    cap_free = free_cap;
    free_setpoints = free_sp;
    for (std::size_t f = 0; f < fingers.size(); ++f) {
      lines.push_back(goal_polyline(*goals[f]));
      first.push_back(n);
      n += static_cast<Index>(fingers[f].segments.size());
    }
    if (scales.size() != fingers.size()) scales.assign(fingers.size(), kScale);
    m = static_cast<Index>(fingers.size());
    if (cap_free) shift_at = n, n += 2, m += 2;
    if (free_setpoints) setpoint_at = n, n += static_cast<Index>(fingers.size()), m += 1;
    lo = VectorXd::Constant(n, -INFINITY);
    hi = VectorXd::Constant(n, INFINITY);
    if (free_setpoints) {
      lo.segment(setpoint_at, static_cast<Index>(fingers.size())).setConstant(kSetpointRange[0] * mean);
      hi.segment(setpoint_at, static_cast<Index>(fingers.size())).setConstant(kSetpointRange[1] * mean);
    }
    for (std::size_t f = 0; f < fingers.size(); ++f)
      for (std::size_t k = 0; k < fingers[f].segments.size(); ++k) {
        lo(first[f] + static_cast<Index>(k)) = fingers[f].segments[k].pressure_min / kPressureUnit;
        hi(first[f] + static_cast<Index>(k)) = fingers[f].segments[k].pressure_max / kPressureUnit;
      }
  }
  V2 shift(const VectorXd& x) const { return cap_free ? V2(V2(x(shift_at), x(shift_at + 1)) * kShiftUnit) : V2(V2::Zero()); }
  double setpoint(const VectorXd& x, std::size_t f) const { return free_setpoints ? x(setpoint_at + static_cast<Index>(f)) : setpoints[f]; }
  Index balance_row() const { return static_cast<Index>(fingers.size()); }
  V2 radial(std::size_t f) const { return V2(std::cos(fingers[f].azimuth), std::sin(fingers[f].azimuth)); }

  ContactState contact(const VectorXd& x, std::size_t f, const V2& d, const std::vector<double>& theta) const {
    ContactInput in;
    in.segments = fingers[f].segments;
    for (std::size_t k = 0; k < in.segments.size(); ++k)
      for (Chamber& ch : in.segments[k].chambers) ch.pressure = x(first[f] + static_cast<Index>(k)) * kPressureUnit;
    in.base_u = goals[f]->base_u;
    in.thickness = fingers[f].thickness;
    in.cap = &cap;
    in.cap_shift = cap_free ? d.dot(radial(f)) : 0.0;
    in.creep = creep[f];
    in.contact_stiffness = contact_stiffness;
    return solve_contact(in, fingers[f], theta);
  }

  // r and c from the contacts
  void measure(Eval& e, const VectorXd& x) const {
    const V2 d = shift(x);
    Index rows = 0;
    for (const ContactState& c : e.contacts) rows += static_cast<Index>(2 * c.nodes.size());
    e.r.resize(rows);
    e.c.resize(m);
    Index at = 0;
    V2 balance = push - stem_stiffness * d;
    e.converged = true;
    for (std::size_t f = 0; f < e.contacts.size(); ++f) {
      shape_residual(lines[f], e.contacts[f], q, scales[f], e.r, at);
      at += static_cast<Index>(2 * e.contacts[f].nodes.size());
      e.c(static_cast<Index>(f)) = e.contacts[f].fsr - setpoint(x, f);
      balance += e.contacts[f].on_cap.x() * radial(f);
      e.converged = e.converged && e.contacts[f].converged;
    }
    if (cap_free) e.c.segment<2>(balance_row()) = balance;
    if (free_setpoints) {
      double sum = 0.0;
      for (std::size_t f = 0; f < fingers.size(); ++f) sum += setpoint(x, f);
      e.c(m - 1) = sum - mean * static_cast<double>(fingers.size());
    }
    e.objective = e.r.squaredNorm();
  }

  Eval evaluate(const VectorXd& x, const Eval* warm) const {
    Eval e;
    const V2 d = shift(x);
    for (std::size_t f = 0; f < fingers.size(); ++f) e.contacts.push_back(contact(x, f, d, warm ? warm->contacts[f].theta : std::vector<double>{}));
    measure(e, x);
    return e;
  }

  // dr/dx and dc/dx by forward differences: a pressure moves its own finger only, the shift every one.
  void jacobians(const VectorXd& x, const Eval& e, MatrixXd& Jr, MatrixXd& Jc, int& evaluations) const {
    Jr = MatrixXd::Zero(e.r.size(), n);
    Jc = MatrixXd::Zero(m, n);
    const V2 d = shift(x);
    for (std::size_t f = 0; f < fingers.size(); ++f)
      for (std::size_t k = 0; k < fingers[f].segments.size(); ++k) {
        const Index j = first[f] + static_cast<Index>(k);
        VectorXd y = x;
        const double h = (y(j) * kPressureUnit + kDp <= hi(j) * kPressureUnit ? kDp : -kDp) / kPressureUnit;
        y(j) += h;
        Eval moved = e;
        moved.contacts[f] = contact(y, f, d, e.contacts[f].theta);
        ++evaluations;
        measure(moved, y);
        if (moved.r.size() == e.r.size()) Jr.col(j) = (moved.r - e.r) / h;
        Jc.col(j) = (moved.c - e.c) / h;
      }
    if (free_setpoints)  // c is linear in the set points: FSR_f - s_f and sum_f s_f - N mean
      for (std::size_t f = 0; f < fingers.size(); ++f) {
        Jc(static_cast<Index>(f), setpoint_at + static_cast<Index>(f)) = -1.0;
        Jc(m - 1, setpoint_at + static_cast<Index>(f)) = 1.0;
      }
    if (!cap_free) return;
    for (Index a = 0; a < 2; ++a) {
      const Index j = shift_at + a;
      VectorXd y = x;
      const double h = kDd / kShiftUnit;
      y(j) += h;
      Eval moved = evaluate(y, &e);
      evaluations += static_cast<int>(fingers.size());
      if (moved.r.size() == e.r.size()) Jr.col(j) = (moved.r - e.r) / h;
      Jc.col(j) = (moved.c - e.c) / h;
    }
  }

  // the FSRs to 0.1 % of their set points (free ones: of their mean), the cap's balance to 10 uN, the free
  // set points' sum to 0.1 % of their mean
  double tolerance(Index i) const {
    if (i < balance_row()) return 1e-3 * (free_setpoints ? mean : setpoints[static_cast<std::size_t>(i)]);
    return free_setpoints && i == m - 1 ? 1e-3 * mean : 1e-5;
  }
  bool met(const Eval& e) const {
    for (Index i = 0; i < m; ++i)
      if (std::abs(e.c(i)) > tolerance(i)) return false;
    return true;
  }
  double violation(const Eval& e) const {
    double v = 0.0;
    for (Index i = 0; i < m; ++i) v = std::max(v, std::abs(e.c(i)) / tolerance(i));
    return v;
  }
  // components at a bound that a step of sign `dir` in them would cross
  bool at_bound(const VectorXd& x, Index j, double dir) const { return (dir > 0 && x(j) >= hi(j) - 1e-9) || (dir < 0 && x(j) <= lo(j) + 1e-9); }
  VectorXd clamp(const VectorXd& x) const { return x.cwiseMax(lo).cwiseMin(hi); }
};

// Restoration to c = 0: minimum-norm Newton steps dx = -C^T (C C^T + damping)^-1 c over the free
// components, halved until the violation falls. True when every constraint is met.
// `chord`, when given, is a Jacobian of c from nearby, used until a step fails to lower the violation
// within two halvings (then a fresh one, with twelve): a chord's step that fails at full length rarely
// succeeds shorter, and its twelve halvings were a third of the 60 mm preset's contact solves.
bool restore(const Grasp& g, VectorXd& x, Eval& e, int& evaluations, const MatrixXd* chord = nullptr) {
  bool fresh = chord == nullptr;
  MatrixXd Jr, C0;
  if (chord) C0 = *chord;
  for (int it = 0; it < 15 && !g.met(e); ++it) {
    if (fresh) g.jacobians(x, e, Jr, C0, evaluations);
    MatrixXd C = C0;
    VectorXd dx = VectorXd::Zero(g.n);
    for (int pass = 0; pass < 3; ++pass) {
      const MatrixXd CCt = C * C.transpose();
      dx = -C.transpose() * (CCt + 1e-12 * std::max(CCt.trace(), 1e-300) * MatrixXd::Identity(g.m, g.m)).ldlt().solve(e.c);
      bool held = false;
      for (Index j = 0; j < g.n; ++j)
        if (C.col(j).squaredNorm() > 0 && g.at_bound(x, j, dx(j))) C.col(j).setZero(), held = true;
      if (!held) break;
    }
    if (!dx.allFinite()) {
      if (fresh) return false;
      fresh = true;
      continue;
    }
    const double before = g.violation(e);
    bool fell = false;
    for (int half = 0; half < (fresh ? 12 : 2); ++half, dx *= 0.5) {
      const VectorXd y = g.clamp(x + dx);
      Eval en = g.evaluate(y, &e);
      evaluations += static_cast<int>(g.fingers.size());
      if (en.converged && g.violation(en) < before) {
        x = y, e = std::move(en), fell = true;
        break;
      }
    }
    if (!fell) {
      if (fresh) return false;
      fresh = true;  // the chord's Jacobian no longer serves: a fresh one
      continue;
    }
  }
  return g.met(e);
}

// The tangent step: min |r + Jr dx|^2 + mu |dx|^2 subject to C dx = 0 and the held components fixed.
VectorXd tangent_step(const Grasp& g, const MatrixXd& Jr, const MatrixXd& C0, const VectorXd& r, const VectorXd& x, double mu) {
  const Index n = g.n, m = g.m;
  std::vector<bool> held(static_cast<std::size_t>(n), false);
  VectorXd dx = VectorXd::Zero(n);
  const MatrixXd A = Jr.transpose() * Jr;
  const double scale = std::max(A.diagonal().maxCoeff(), 1e-300);
  for (int pass = 0; pass <= n; ++pass) {
    MatrixXd K = MatrixXd::Zero(n + m, n + m);
    VectorXd rhs = VectorXd::Zero(n + m);
    K.topLeftCorner(n, n) = A + mu * scale * MatrixXd::Identity(n, n);
    rhs.head(n) = -Jr.transpose() * r;
    MatrixXd C = C0;
    for (Index j = 0; j < n; ++j)
      if (held[static_cast<std::size_t>(j)]) {
        K.row(j).setZero();
        K.col(j).setZero();
        K(j, j) = 1.0;
        rhs(j) = 0.0;
        C.col(j).setZero();
      }
    for (Index i = 0; i < m; ++i) {
      const double s = C.row(i).norm();
      if (s > 0) {
        K.block(n + i, 0, 1, n) = C.row(i) / s;
        K.block(0, n + i, n, 1) = C.row(i).transpose() / s;
      } else {
        K(n + i, n + i) = 1.0;
      }
    }
    dx = K.fullPivLu().solve(rhs).head(n);
    bool changed = false;
    for (Index j = 0; j < n; ++j)
      if (!held[static_cast<std::size_t>(j)] && g.at_bound(x, j, dx(j))) held[static_cast<std::size_t>(j)] = changed = true;
    if (!changed) break;
  }
  return dx;
}

// Three steps in a row that each lower |r|^2 by less than this fraction end the search: with q = 16,
// 1 % of |r|^2 is 0.06 % of the largest distance.
constexpr double kProgress = 1e-2;

struct Solved {
  VectorXd x;
  Eval e;
  bool met = false;
  int iterations = 0, evaluations = 0;
};

Solved solve(const Grasp& g, VectorXd x, const std::vector<std::vector<double>>& theta, int max_iterations) {
  Solved s;
  Eval warm;
  for (const std::vector<double>& t : theta) warm.contacts.emplace_back().theta = t;
  s.e = g.evaluate(x, theta.size() == g.fingers.size() ? &warm : nullptr);
  s.evaluations = static_cast<int>(g.fingers.size());
  s.met = restore(g, x, s.e, s.evaluations);
  double mu = 1e-3;
  int slow = 0;  // consecutive steps of little progress
  for (s.iterations = 0; s.met && s.iterations < max_iterations; ++s.iterations) {
    MatrixXd Jr, C;
    g.jacobians(x, s.e, Jr, C, s.evaluations);
    bool accepted = false;
    for (int tries = 0; tries < 6 && !accepted; ++tries, mu *= 10) {
      const VectorXd dx = tangent_step(g, Jr, C, s.e.r, x, mu);
      if (dx.lpNorm<Eigen::Infinity>() < 1e-5) break;  // under 1 Pa and 10 nm: converged
      VectorXd y = g.clamp(x + dx);
      Eval en = g.evaluate(y, &s.e);
      s.evaluations += static_cast<int>(g.fingers.size());
      if (restore(g, y, en, s.evaluations, &C) && en.converged && en.objective < s.e.objective) {
        slow = en.objective > (1 - kProgress) * s.e.objective ? slow + 1 : 0;
        x = y, s.e = std::move(en), accepted = true;
        mu = std::max(mu / 30, 1e-6);
      }
    }
    if (!accepted || slow >= 3) break;
  }
  s.x = x;
  return s;
}

// The continuation in q: max_iterations for each stage (only the last stage without continuation).
Solved solve_continued(Grasp& g, VectorXd x, std::vector<std::vector<double>> theta, int max_iterations, bool continuation = true) {
  Solved total;
  for (double q : kNorms) {
    if (!continuation && q != kNorms[std::size(kNorms) - 1]) continue;
    g.q = q;
    Solved s = solve(g, x, theta, max_iterations);
    total.iterations += s.iterations;
    total.evaluations += s.evaluations;
    if (!s.met) {  // a later stage that cannot restore its constraints: the last stage that did, if any
      if (total.met) return total;
      s.iterations = total.iterations, s.evaluations = total.evaluations;
      return s;
    }
    x = s.x;
    theta.clear();
    for (const ContactState& c : s.e.contacts) theta.push_back(c.theta);
    total.x = s.x, total.e = std::move(s.e), total.met = true;
  }
  return total;
}

// Each finger's force gradient at the optimum, g = dFSR/dp (the cap held where it is): what the
// regulation's proximal-pressure scaling is made from (grasp.cpp, regulation_direction).
std::vector<std::vector<double>> gradients(const Grasp& g, const Solved& s, int& evaluations) {
  MatrixXd Jr, C;
  g.jacobians(s.x, s.e, Jr, C, evaluations);
  std::vector<std::vector<double>> out;
  for (std::size_t f = 0; f < g.fingers.size(); ++f) {
    const Index k = static_cast<Index>(g.fingers[f].segments.size());
    const Eigen::RowVectorXd grad = C.block(static_cast<Index>(f), g.first[f], 1, k) / kPressureUnit;  // N per Pa
    out.emplace_back(grad.data(), grad.data() + k);
  }
  return out;
}

std::vector<double> equivalent_pressures(const FingerGoal& goal, const FingerSpec& finger) {
  std::vector<double> p;
  for (std::size_t k = 0; k < finger.segments.size(); ++k) {
    const SegmentInverse& si = goal.pressures.segments[k];
    p.push_back(std::clamp(si.pressures.empty() ? 0.0 : si.pressures[0], finger.segments[k].pressure_min, finger.segments[k].pressure_max));
  }
  return p;
}

}  // namespace

double shape_error(const FingerGoal& goal, const std::vector<Eigen::Vector2d>& nodes) {
  const std::vector<V2> line = goal_polyline(goal);
  double worst = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) worst = std::max(worst, offset_to(line, nodes[i], node_hint(i, nodes.size(), line.size())).norm());
  return worst;
}

ShapeOptimum optimal_pressures(const FingerGoal& goal, const FingerSpec& finger, const CapProfile& cap, double contact_stiffness,
                               double force_setpoint, const OptimumAt& at) {
  const std::vector<FingerSpec> fingers{finger};
  const std::vector<const FingerGoal*> goals{&goal};
  Grasp g(fingers, goals, cap, contact_stiffness, 0.0);
  g.setup(false);
  g.setpoints = {force_setpoint};
  g.creep = {at.creep};
  const std::vector<double> p0 = at.start.size() == finger.segments.size() ? at.start : equivalent_pressures(goal, finger);
  VectorXd x(g.n);
  for (Index k = 0; k < g.n; ++k) x(k) = p0[static_cast<std::size_t>(k)] / kPressureUnit;
  ShapeOptimum out;
  const Eval e0 = g.evaluate(g.clamp(x), nullptr);
  out.equivalent_error = max_distance(g.lines[0], e0.contacts[0]);
  const Solved start = solve(g, g.clamp(x), {}, 0);
  out.start_error = max_distance(g.lines[0], start.e.contacts[0]);
  for (Index k = 0; k < g.n; ++k) out.start_pressures.push_back(start.x(k) * kPressureUnit);
  Solved s = solve_continued(g, start.x, {start.e.contacts[0].theta}, at.max_iterations);
  out.iterations = s.iterations;
  out.evaluations = 1 + start.evaluations + s.evaluations;
  if (max_distance(g.lines[0], s.e.contacts[0]) > out.start_error) s = start;  // the reported measure is the largest distance
  out.force_met = s.met;
  for (Index k = 0; k < g.n; ++k) out.pressures.push_back(s.x(k) * kPressureUnit);
  out.error = max_distance(g.lines[0], s.e.contacts[0]);
  out.fsr = s.e.contacts[0].fsr;
  out.force_gradient = gradients(g, s, out.evaluations)[0];
  out.contact = std::move(s.e.contacts[0]);
  return out;
}

GraspOptimum optimal_grasp(const GraspScene& scene, const CapProfile& cap, const std::vector<const FingerGoal*>& goals, const GraspOptimumAt& at) {
  const std::vector<FingerSpec>& fingers = scene.gripper.fingers;
  Grasp g(fingers, goals, cap, scene.cap.contact_stiffness, scene.cap.stem_stiffness);
  for (const FingerGoal* goal : goals) g.scales.push_back(scene.control.shape_bound * goal->length);
  g.mean = scene.control.force_setpoint;
  g.setup(true, at.free_setpoints);
  g.setpoints = at.setpoints.size() == fingers.size() ? at.setpoints : std::vector<double>(fingers.size(), scene.control.force_setpoint);
  g.creep = at.creep.size() == fingers.size() ? at.creep : std::vector<double>(fingers.size(), 0.0);
  g.push = at.push;
  VectorXd x(g.n);
  for (std::size_t f = 0; f < fingers.size(); ++f) {
    const std::vector<double> p0 = at.start.size() == fingers.size() ? at.start[f] : equivalent_pressures(*goals[f], fingers[f]);
    for (std::size_t k = 0; k < p0.size(); ++k) x(g.first[f] + static_cast<Index>(k)) = p0[k] / kPressureUnit;
  }
  x.segment<2>(g.shift_at) = at.cap_shift / kShiftUnit;
  if (g.free_setpoints)
    for (std::size_t f = 0; f < fingers.size(); ++f) x(g.setpoint_at + static_cast<Index>(f)) = g.setpoints[f];
  const Solved s = solve_continued(g, g.clamp(x), at.theta, at.max_iterations, at.continuation);
  GraspOptimum out;
  out.met = s.met;
  out.iterations = s.iterations;
  out.evaluations = s.evaluations;
  out.cap_shift = g.shift(s.x);
  for (std::size_t f = 0; f < fingers.size(); ++f) {
    std::vector<double> p;
    for (std::size_t k = 0; k < fingers[f].segments.size(); ++k) p.push_back(s.x(g.first[f] + static_cast<Index>(k)) * kPressureUnit);
    out.pressures.push_back(p);
    out.error.push_back(max_distance(g.lines[f], s.e.contacts[f]));
    out.fsr.push_back(s.e.contacts[f].fsr);
    out.setpoints.push_back(g.setpoint(s.x, f));
  }
  out.force_gradient = gradients(g, s, out.evaluations);
  out.contacts = s.e.contacts;
  return out;
}

}  // namespace ph::gripper
