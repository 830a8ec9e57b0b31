#include "core/ikm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "core/bernstein.hpp"
#include "core/quadrature.hpp"
#include "core/validation.hpp"

namespace ph {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A larger root mu^2 beyond this is an interpolant with end speeds ~1e3 times the chord and an
// astronomically high energy: never a branch worth showing, and numerically meaningless.
constexpr double kMaxLargerRoot = 1e6;
// |L - chord| <= kStraightTol * L counts as "L equals the chord".
constexpr double kStraightTol = 1e-12;

double wrap_angle(double a) {
  double r = std::fmod(a + kPi, 2.0 * kPi);
  if (r < 0.0) r += 2.0 * kPi;
  return r - kPi;
}

double angle_distance(double a0, double a2, double b0, double b2) {
  return std::hypot(wrap_angle(a0 - b0), wrap_angle(a2 - b2));
}

// (cos theta/2, sin theta/2, phi) of a unit direction in polar form about e_x [3.17, 3.19], computed
// from (1 +- d_x) without cancellation. phi = 0 when d is parallel to e_x (phi is then arbitrary).
struct HalfAngles {
  double c, s, phi;
};
HalfAngles half_angles(const Vec3& d) {
  const double yz2 = d.y() * d.y() + d.z() * d.z();
  const double one_plus = d.x() >= 0.0 ? 1.0 + d.x() : yz2 / (1.0 - d.x());
  const double one_minus = d.x() <= 0.0 ? 1.0 - d.x() : yz2 / (1.0 + d.x());
  return {std::sqrt(0.5 * one_plus), std::sqrt(0.5 * one_minus), yz2 == 0.0 ? 0.0 : std::atan2(d.z(), d.y())};
}

// The problem in the canonical frame of math-spec 3.1: chord = e_x, length L / s.
struct Canonical {
  Vec3 origin;     // p_s
  double s = 0;    // chord |p_f - p_s|
  Quat frame;      // unit B with B i B* = chord direction: physical preimage = sqrt(s) B A~
  double L = 0;    // L / s > 1
  double Lm1 = 0;  // L / s - 1, computed as (L - s) / s: no cancellation when L is close to the chord
  Vec3 ds, df;     // canonical unit end tangents
  Quat bs, bf;     // c cos phi + c sin phi i + s k for each end [3.22], before mu and Q(psi)
  double cs = 0, ss = 0, cf = 0, sf = 0, dphi = 0;
  double c2 = 0, c0 = 0;  // [3.21]; c1 depends on psi2 - psi0
  EnergyKind kind = EnergyKind::bending;
};

// The frame that continues `previous` (a unit B with B i B* = the previous chord direction) to the
// chord direction u: the smallest rotation taking one chord to the other, composed with it. Near
// -i, star_sqrt(u) twists fast about the chord and the free angles of one curve would jump with it;
// a warm start carries its frame instead.
Quat transported_frame(const Quat& previous, const Vec3& u) {
  const Vec3 a = i_sandwich(previous, previous);  // the previous chord direction
  const double w = 1.0 + a.dot(u);
  Quat r = w > 1e-12 ? Quat{w, a.cross(u).x(), a.cross(u).y(), a.cross(u).z()} : star_sqrt(u) * conj(star_sqrt(a));
  r = r / norm(r);
  const Quat b = r * previous;
  return b / norm(b);
}

Canonical canonicalize(const IkmProblem& p, const Quat* previous_frame = nullptr) {
  Canonical c;
  c.origin = p.base.point;
  const Vec3 chord = p.tip.point - p.base.point;
  c.s = chord.stableNorm();  // no overflow or underflow of the squares (1e-160 .. 1e160 chords)
  c.frame = previous_frame ? transported_frame(*previous_frame, chord / c.s) : star_sqrt(chord / c.s);
  c.frame = c.frame / norm(c.frame);
  const auto to_canonical = [&](const Vec3& v) {  // R v = B* v B, so that R (chord / s) = e_x
    return Vec3(vec(conj(c.frame) * pure(v / v.stableNorm()) * c.frame)).normalized();
  };
  c.ds = to_canonical(p.base.direction);
  c.df = to_canonical(p.tip.direction);
  c.L = p.length / c.s;
  c.Lm1 = (p.length - c.s) / c.s;
  const HalfAngles hs = half_angles(c.ds), hf = half_angles(c.df);
  c.cs = hs.c, c.ss = hs.s, c.cf = hf.c, c.sf = hf.s;
  c.dphi = hf.phi - hs.phi;
  c.bs = {hs.c * std::cos(hs.phi), hs.c * std::sin(hs.phi), 0.0, hs.s};
  c.bf = {hf.c * std::cos(hf.phi), hf.c * std::sin(hf.phi), 0.0, hf.s};
  // [3.21]
  c.c2 = 2.0 * (c.cs * c.cs * c.sf * c.sf + c.ss * c.ss * c.cf * c.cf) -
         4.0 * c.cs * c.ss * c.cf * c.sf * std::cos(c.dphi);
  c.c2 = std::max(c.c2, 0.0);  // = 2 (cs sf - ss cf)^2 + 4 cs ss cf sf (1 - cos dphi) >= 0
  c.c0 = 36.0 * c.Lm1 * (c.L + 1.0);  // 36 (L^2 - 1)
  c.kind = p.energy;
  return c;
}

// mu^2 on the requested sheet for dpsi = psi2 - psi0, or a non-positive value where infeasible.
// With c0 > 0 and c2 >= 0, both roots are positive iff c1 < 0 and the discriminant is >= 0; the
// smaller is c0 / q with q = (-c1 + sqrt(disc)) / 2 (stable, and -c0/c1 when c2 = 0).
double mu_squared(const Canonical& c, double dpsi, RootSheet root) {
  // [3.21] with -18 L + 9 (cs^2 - ss^2 + cf^2 - sf^2) = -18 (L - 1) - 18 (ss^2 + sf^2), which keeps
  // its accuracy as L -> 1 (the printed form loses every digit of L - 1 there).
  const double c1 = 6.0 * c.Lm1 * c.cs * c.cf * std::cos(c.dphi + dpsi) +
                    6.0 * (c.L + 1.0) * c.ss * c.sf * std::cos(dpsi) - 18.0 * c.Lm1 -
                    18.0 * (c.ss * c.ss + c.sf * c.sf);
  if (!(c1 < 0.0)) return -1.0;
  const double disc = c1 * c1 - 4.0 * c.c2 * c.c0;
  if (disc < 0.0) return -1.0;
  const double q = 0.5 * (-c1 + std::sqrt(disc));
  if (root == RootSheet::smaller) return c.c0 / q;
  if (c.c2 <= 0.0) return -1.0;  // linear case: one root only
  const double big = q / c.c2;
  return big <= kMaxLargerRoot ? big : -1.0;
}

// A~_1 from A~_0, A~_2, mu^2 and the free angle psi1 [3.23, 3.24] (the thesis's fraction corrected:
// it is star_sqrt(d), divided by the norm |d + |d| i|).
Quat middle_coefficient(const Canonical& c, const Quat& a0, const Quat& a2, double m2, const Quat& q1) {
  const Vec3 d = 120.0 * Vec3::UnitX() - 15.0 * m2 * (c.ds + c.df) + 10.0 * star(a0, a2);  // [3.23]
  return -0.75 * (a0 + a2) + 0.25 * (star_sqrt(d) * q1);                                     // [3.24]
}

// Canonical preimage A~_0, A~_1, A~_2 [3.22]-[3.24]; false where infeasible.
bool canonical_preimage(const Canonical& c, double psi0, double psi1, double psi2, RootSheet root,
                        std::array<Quat, 3>& a, double& mu) {
  const double m2 = mu_squared(c, psi2 - psi0, root);
  if (!(m2 > 0.0)) return false;
  mu = std::sqrt(m2);
  a[0] = mu * (c.bs * phase(psi0));
  a[2] = mu * (c.bf * phase(psi2));
  a[1] = middle_coefficient(c, a[0], a[2], m2, psi1 == 0.0 ? Quat{1.0, 0.0, 0.0, 0.0} : phase(psi1));
  return true;
}

std::array<Vec3, 5> quintic_hodograph(const std::array<Quat, 3>& a) {
  return {i_sandwich(a[0], a[0]), star(a[0], a[1]),
          (1.0 / 3.0) * star(a[0], a[2]) + (2.0 / 3.0) * i_sandwich(a[1], a[1]), star(a[1], a[2]),
          i_sandwich(a[2], a[2])};
}

// Energy of the branch point (psi0, psi2), psi1 = 0, in the canonical frame (chord = 1; the physical
// energy is this / s, since E scales as 1 / length); +inf where infeasible. The solver works on this
// form so that no Hessian of a 1e-160 m arm's energy overflows.
double branch_energy(const Canonical& c, double psi0, double psi2, RootSheet root, const EnergyTable& t) {
  std::array<Quat, 3> a;
  double mu = 0.0;
  if (!canonical_preimage(c, psi0, 0.0, psi2, root, a, mu)) return kInf;
  return hodograph_energy(quintic_hodograph(a).data(), t, c.kind);
}

struct Refined {
  double psi0, psi2, energy;
  bool merged = false;  // stopped next to an already known minimum (see refine)
};

// Minima found so far on this sheet: a refinement that walks into one of them stops there.
struct KnownMinima {
  const std::vector<IkmBranch>* list = nullptr;
  double radius = 0.02;  // rad; distinct minima lie much further apart than this (grid step 0.26)
};

// Levenberg-Marquardt-damped Newton on E(psi0, psi2) with a 7-point central-difference stencil
// (h = 1e-5: gradient error ~1e-10 relative, Hessian error ~1e-5, enough for quadratic convergence).
// A point where it stalls with a clearly negative Hessian eigenvalue is a saddle (on a mirror-symmetry
// line, say): it steps off along that eigenvector and goes on, so only minima come back.
Refined refine(const Canonical& c, RootSheet root, const EnergyTable& t, double x, double y,
               double tolerance, KnownMinima known = {}, int max_iterations = 40) {
  const auto f = [&](double a, double b) { return branch_energy(c, a, b, root, t); };
  double fc = f(x, y);
  if (!std::isfinite(fc)) return {x, y, fc};
  int escapes = 0;
  double previous_step = kInf;
  for (int it = 0; it < max_iterations; ++it) {
    double h = 1e-5;
    double fxp = 0, fxm = 0, fyp = 0, fym = 0, fpp = 0, fmm = 0;
    bool finite = false;
    for (int shrink = 0; shrink < 4 && !finite; ++shrink, h *= 0.1) {  // near the feasibility edge
      fxp = f(x + h, y), fxm = f(x - h, y), fyp = f(x, y + h), fym = f(x, y - h);
      fpp = f(x + h, y + h), fmm = f(x - h, y - h);
      finite = std::isfinite(fxp + fxm + fyp + fym + fpp + fmm);
    }
    if (!finite) break;
    h *= 10.0;
    const double gx = (fxp - fxm) / (2 * h), gy = (fyp - fym) / (2 * h);
    const double hxx = (fxp - 2 * fc + fxm) / (h * h), hyy = (fyp - 2 * fc + fym) / (h * h);
    const double hxy = (fpp - fxp - fyp + 2 * fc - fxm - fym + fmm) / (2 * h * h);
    const double mid = 0.5 * (hxx + hyy), rad = std::hypot(0.5 * (hxx - hyy), hxy);
    const double min_eig = mid - rad, scale = std::abs(hxx) + std::abs(hyy) + 1e-300;
    double lambda = min_eig > 1e-9 * scale ? 0.0 : -min_eig + 1e-6 * scale;
    bool accepted = false;
    double step = 0.0;
    const double f_before = fc;
    for (int tries = 0; tries < 40 && !accepted; ++tries) {
      const double a = hxx + lambda, b = hxy, d = hyy + lambda, det = a * d - b * b;
      double sx = -(d * gx - b * gy) / det, sy = -(-b * gx + a * gy) / det;
      step = std::hypot(sx, sy);
      if (step > 0.5) sx *= 0.5 / step, sy *= 0.5 / step, step = 0.5;  // trust region (rad)
      const double ft = f(x + sx, y + sy);
      if (ft < fc || (step < tolerance && std::isfinite(ft))) {
        x += sx, y += sy, fc = std::min(ft, fc), accepted = true;
      } else {
        lambda = lambda == 0.0 ? 1e-3 * scale : 4.0 * lambda;
      }
    }
    if (known.list)
      for (const IkmBranch& b : *known.list)
        if (b.root == root && angle_distance(b.psi0, b.psi2, x, y) < known.radius)
          return {wrap_angle(x), wrap_angle(y), fc, true};
    // Converged: a step below the tolerance, or one that no longer changes E measurably (in a flat
    // valley the difference stencil's round-off, ~eps E / h, caps the attainable angle accuracy).
    // In Newton's quadratic regime the next step would be about step^2 / previous step: once that
    // is below the tolerance, the iterate is converged and the confirming iteration is skipped.
    const bool quadratic =
        std::isfinite(previous_step) && step < 0.1 * previous_step && step * step / previous_step < tolerance;
    previous_step = step;
    if (accepted && step >= tolerance && !quadratic && !(step < 1e-6 && f_before - fc <= 8e-16 * std::abs(fc)))
      continue;
    if (min_eig < -1e-6 * scale && escapes < 4) {  // a saddle: leave it downhill
      ++escapes;
      double vx = hxy, vy = min_eig - hxx;
      if (std::hypot(vx, vy) == 0.0) vx = hxx < hyy ? 1.0 : 0.0, vy = hxx < hyy ? 0.0 : 1.0;
      const double n = std::hypot(vx, vy), e = 1e-2;
      const double fp = f(x + e * vx / n, y + e * vy / n), fm = f(x - e * vx / n, y - e * vy / n);
      const double sgn = fp < fm ? 1.0 : -1.0;
      if (std::min(fp, fm) < fc) {
        x += sgn * e * vx / n, y += sgn * e * vy / n, fc = std::min(fp, fm);
        continue;
      }
    }
    break;
  }
  return {wrap_angle(x), wrap_angle(y), fc};
}

// Refine a minimum with the quadrature `rule` held fixed (so that E is smooth in the angles), then
// check E at the result with the adaptive quadrature; if the two disagree by more than
// energy_tolerance, refine again with the adapted rule (IkmOptions, docs/ikm.md).
IkmBranch polish(const Canonical& c, const IkmBranch& start, const IkmOptions& o, KnownMinima known = {},
                 bool* merged = nullptr) {
  IkmBranch b = start;
  CompositeRule rule = start.rule;
  for (int round = 0; round < 8; ++round) {
    EnergyTable owned;
    const bool single = rule.breaks.size() == 2;
    const EnergyTable& t = single ? energy_table(4, rule.nodes) : (owned = energy_table(4, rule));
    const Refined r = refine(c, b.root, t, b.psi0, b.psi2, o.angle_tolerance, known);
    b.psi0 = r.psi0, b.psi2 = r.psi2;
    if (r.merged) {
      if (merged) *merged = true;
      return b;
    }
    known = {};  // once polishing with a finer rule, finish this minimum
    if (!std::isfinite(r.energy)) {
      b.energy = kInf;
      return b;
    }
    std::array<Quat, 3> a;
    canonical_preimage(c, b.psi0, 0.0, b.psi2, b.root, a, b.mu);
    const AdaptiveEnergy ae =
        adaptive_energy(quintic_hodograph(a).data(), 4, c.kind, o.energy_tolerance, o.search_nodes, o.max_panels);
    b.energy = ae.energy / c.s;
    b.rule = ae.rule;
    if (std::abs(ae.energy - r.energy) <= o.energy_tolerance * std::abs(ae.energy)) break;
    rule = ae.rule;
  }
  return b;
}

IkmSolution make_solution(const Canonical& c, const IkmBranch& b) {
  std::array<Quat, 3> a;
  double mu = 0.0;
  canonical_preimage(c, b.psi0, 0.0, b.psi2, b.root, a, mu);
  IkmSolution sol;
  const double rs = std::sqrt(c.s);
  sol.curve.origin = c.origin;
  for (const Quat& q : a) sol.curve.preimage.push_back(rs * (c.frame * q));
  sol.control_points = control_points(sol.curve);
  sol.length = arc_length(sol.curve);
  sol.branch = b;
  sol.branch.mu = mu;
  sol.frame = c.frame;
  return sol;
}

// Straight segment: L equals the chord and both tangents lie along it; constant preimage.
IkmSolution straight_solution(const IkmProblem& p) {
  const Vec3 chord = p.tip.point - p.base.point;
  const double s = chord.stableNorm();
  const Quat a = std::sqrt(s) * star_sqrt(chord / s);
  IkmSolution sol;
  sol.curve.origin = p.base.point;
  sol.curve.preimage = {a, a, a};
  sol.control_points = control_points(sol.curve);
  sol.length = arc_length(sol.curve);
  sol.branch = {0.0, 0.0, RootSheet::smaller, 1.0, 0.0, {}};
  sol.branches = {sol.branch};
  sol.straight = true;
  return sol;
}

bool is_straight(const IkmProblem& p) {
  const double chord = (p.tip.point - p.base.point).stableNorm();
  return p.length <= chord * (1.0 + kStraightTol);
}

bool finite_vec(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

std::optional<Error> check_vec(const Vec3& v, const char* field) {
  const char* axis[] = {"[0]", "[1]", "[2]"};
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(v[k])) return Error{std::string(field) + axis[k], format_number(v[k]), "must be a finite number"};
  return std::nullopt;
}

// All local minima of one sheet: grid, candidates, refinement, dedup.
void search_sheet(const Canonical& c, RootSheet root, const IkmOptions& o, std::vector<IkmBranch>& out) {
  const EnergyTable& t = energy_table(4, o.search_nodes);
  const int g = std::max(4, o.grid);
  const double step = 2.0 * kPi / g;
  // The grid's angles are multiples of `step`, so Q(psi) and mu^2(psi2 - psi0) are tabulated once.
  std::vector<Quat> qs(g), qf(g);
  std::vector<double> m2(g);
  for (int i = 0; i < g; ++i) {
    const Quat q = phase(-kPi + i * step);
    qs[i] = c.bs * q, qf[i] = c.bf * q;
    m2[i] = mu_squared(c, i * step, root);  // dpsi = (j - i) step mod 2 pi
  }
  std::vector<double> e(static_cast<std::size_t>(g) * g);
  const Quat one{1.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) {
      const double mm = m2[(j - i + g) % g];
      double v = kInf;
      if (mm > 0.0) {
        const double mu = std::sqrt(mm);
        std::array<Quat, 3> a{mu * qs[i], Quat{}, mu * qf[j]};
        a[1] = middle_coefficient(c, a[0], a[2], mm, one);
        v = hodograph_energy(quintic_hodograph(a).data(), t, c.kind);
      }
      e[i * g + j] = v;
    }
  struct Cand {
    double e;
    int i, j;
  };
  std::vector<Cand> cands;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) {
      const double v = e[i * g + j];
      if (!std::isfinite(v)) continue;
      bool minimum = true;
      for (int di = -1; di <= 1 && minimum; ++di)
        for (int dj = -1; dj <= 1 && minimum; ++dj) {
          if (di == 0 && dj == 0) continue;
          const int ni = (i + di + g) % g, nj = (j + dj + g) % g;
          const double w = e[ni * g + nj];
          // ties broken by index so that a flat pair yields one candidate
          if (w < v || (w == v && ni * g + nj < i * g + j)) minimum = false;
        }
      if (minimum) cands.push_back({v, i, j});
    }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.e < b.e; });
  if (static_cast<int>(cands.size()) > o.max_candidates) cands.resize(o.max_candidates);
  // Extra starts: the lowest grid points at least two cells from every start so far. A shallow
  // valley can hold two minima within one grid cell of each other; starting from several of its
  // low points reaches both.
  std::vector<Cand> low;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j)
      if (std::isfinite(e[i * g + j])) low.push_back({e[i * g + j], i, j});
  const int extra = std::min<int>(o.extra_starts, static_cast<int>(low.size()));
  std::partial_sort(low.begin(), low.begin() + std::min<int>(low.size(), 4 * extra + 8), low.end(),
                    [](const Cand& a, const Cand& b) { return a.e < b.e; });
  const auto cell_distance = [g](const Cand& a, const Cand& b) {
    const int di = std::abs(a.i - b.i), dj = std::abs(a.j - b.j);
    return std::max(std::min(di, g - di), std::min(dj, g - dj));
  };
  int added = 0;
  for (std::size_t k = 0; k < low.size() && k < static_cast<std::size_t>(4 * extra + 8) && added < extra; ++k) {
    bool far = true;
    for (const Cand& c2 : cands) far = far && cell_distance(low[k], c2) >= 2;
    if (far) cands.push_back(low[k]), ++added;
  }
  for (const Cand& cd : cands) {
    const IkmBranch start{-kPi + cd.i * step, -kPi + cd.j * step, root, 0.0, cd.e / c.s,
                          CompositeRule{{0.0, 1.0}, o.search_nodes}};
    bool merged = false;
    const IkmBranch b = polish(c, start, o, KnownMinima{&out}, &merged);
    if (merged || !std::isfinite(b.energy)) continue;
    // The same minimum reached from two starts: in a flat valley the refined angles agree only to
    // ~1e-6 rad, while distinct minima differ in energy or sit far apart.
    bool dup = false;
    for (const IkmBranch& known : out)
      if (known.root == root && angle_distance(known.psi0, known.psi2, b.psi0, b.psi2) < 1e-3 &&
          std::abs(known.energy - b.energy) <= 1e-8 * b.energy)
        dup = true;
    if (!dup) out.push_back(b);
  }
}

}  // namespace

const char* root_name(RootSheet r) { return r == RootSheet::larger ? "larger" : "smaller"; }

std::optional<Error> validate(const IkmProblem& p) {
  if (auto e = check_vec(p.base.point, "base.point")) return e;
  if (auto e = check_vec(p.base.direction, "base.direction")) return e;
  if (auto e = check_vec(p.tip.point, "tip.point")) return e;
  if (auto e = check_vec(p.tip.direction, "tip.direction")) return e;
  if (!std::isfinite(p.length)) return Error{"length", format_number(p.length), "must be a finite number"};
  if (!(p.length > 0.0)) return Error{"length", format_number(p.length), "must be > 0"};
  if (p.base.direction.stableNorm() == 0.0)
    return Error{"base.direction", format_vec(p.base.direction), "must be a non-zero vector"};
  if (p.tip.direction.stableNorm() == 0.0)
    return Error{"tip.direction", format_vec(p.tip.direction), "must be a non-zero vector"};
  const Vec3 chord = p.tip.point - p.base.point;
  const double s = chord.stableNorm();
  if (!finite_vec(chord) || !std::isfinite(s))
    return Error{"tip.point", format_vec(p.tip.point), "is too far from base.point to represent the chord"};
  if (s == 0.0)
    return Error{"tip.point", format_vec(p.tip.point), "must differ from base.point (coincident end points)"};
  if (p.length < s * (1.0 - kStraightTol))
    return Error{"length", format_number(p.length),
                 "must be longer than the chord |tip.point - base.point| = " + format_number(s) +
                     " (a curve cannot be shorter than its chord)"};
  if (is_straight(p)) {
    const Vec3 u = chord / s;
    const bool aligned = (p.base.direction / p.base.direction.stableNorm() - u).norm() <= 1e-12 &&
                         (p.tip.direction / p.tip.direction.stableNorm() - u).norm() <= 1e-12;
    if (!aligned)
      return Error{"length", format_number(p.length),
                   "equals the chord " + format_number(s) +
                       ": only the straight segment fits, so base.direction and tip.direction must both point "
                       "along tip.point - base.point"};
  }
  if (p.length / s > 1e6)
    return Error{"length", format_number(p.length),
                 "is more than 1e6 times the chord " + format_number(s) + " (numerically meaningless)"};
  return std::nullopt;
}

std::optional<PhCurve> hermite_interpolant(const IkmProblem& p, double psi0, double psi1, double psi2,
                                           RootSheet root) {
  const Canonical c = canonicalize(p);
  std::array<Quat, 3> a;
  double mu = 0.0;
  if (!canonical_preimage(c, psi0, psi1, psi2, root, a, mu)) return std::nullopt;
  PhCurve curve;
  curve.origin = p.base.point;
  const double rs = std::sqrt(c.s);
  for (const Quat& q : a) curve.preimage.push_back(rs * (c.frame * q));
  return curve;
}

double ikm_energy(const IkmProblem& p, double psi0, double psi2, RootSheet root, int nodes) {
  const Canonical c = canonicalize(p);
  return branch_energy(c, psi0, psi2, root, energy_table(4, nodes)) / c.s;
}

namespace {

// The global search in a given canonical frame.
Result<IkmSolution> search(const IkmProblem& p, const Canonical& c, const IkmOptions& o) {
  std::vector<IkmBranch> branches;
  search_sheet(c, RootSheet::smaller, o, branches);
  if (branches.empty())
    return Error{"length", format_number(p.length),
                 "admits no PH quintic interpolant of these end poses (no positive root of [3.20] on the torus)"};
  std::stable_sort(branches.begin(), branches.end(),
                   [](const IkmBranch& a, const IkmBranch& b) { return a.energy < b.energy; });
  // Both tangents along the chord: the problem is symmetric under rotation about it, and each
  // minimum is a continuum of rotated copies. Keep one curve per energy level.
  const auto on_axis = [](const Vec3& d) { return std::hypot(d.y(), d.z()) <= 1e-12; };
  if (on_axis(c.ds) && on_axis(c.df)) {
    std::vector<IkmBranch> levels;
    for (const IkmBranch& b : branches)
      if (levels.empty() || b.energy > levels.back().energy * (1.0 + 1e-8)) levels.push_back(b);
    branches = std::move(levels);
  }
  IkmSolution sol = make_solution(c, branches.front());
  sol.branches = std::move(branches);
  return sol;
}

}  // namespace

Result<IkmSolution> solve_ikm(const IkmProblem& p, const IkmOptions& o) {
  if (auto e = validate(p)) return *e;
  if (is_straight(p)) return straight_solution(p);
  return search(p, canonicalize(p), o);
}

Result<IkmSolution> solve_ikm_warm(const IkmProblem& p, const IkmSolution& prev, const IkmWarmOptions& o) {
  if (auto e = validate(p)) return *e;
  if (is_straight(p)) return straight_solution(p);
  if (prev.straight || prev.branches.empty()) return solve_ikm(p, o.search);
  const Canonical c = canonicalize(p, &prev.frame);  // the previous angles keep their meaning
  const IkmBranch r = polish(c, prev.branch, o.search);
  const bool lost = !std::isfinite(r.energy) ||
                    angle_distance(r.psi0, r.psi2, prev.branch.psi0, prev.branch.psi2) > o.max_jump;
  if (!lost && !o.rescan) {
    IkmSolution sol = make_solution(c, r);
    sol.branches = {sol.branch};
    return sol;
  }
  Result<IkmSolution> cold = search(p, c, o.search);
  if (!cold) return cold;
  IkmSolution sol = std::move(cold).value();
  if (lost) {  // jump to the branch whose curve is nearest the previous one, and say so
    double best = kInf;
    IkmBranch pick = sol.branch;
    for (const IkmBranch& b : sol.branches) {
      const IkmSolution s = make_solution(c, b);
      double dmax = 0.0;
      for (std::size_t k = 0; k < s.control_points.size(); ++k)
        dmax = std::max(dmax, (s.control_points[k] - prev.control_points[k]).norm());
      if (dmax < best) best = dmax, pick = b;
    }
    std::vector<IkmBranch> all = std::move(sol.branches);
    sol = make_solution(c, pick);
    sol.branches = std::move(all);
    sol.branch_switched = true;
    sol.switch_reason = "the previous branch vanished; moved to the nearest curve";
    return sol;
  }
  // rescan: stay unless the global best is lower by more than the hysteresis margin
  const bool other = sol.branch.root != r.root ||
                     angle_distance(sol.branch.psi0, sol.branch.psi2, r.psi0, r.psi2) > 1e-6;
  if (other && sol.branch.energy < r.energy * (1.0 - o.hysteresis)) {
    sol.branch_switched = true;
    sol.switch_reason = "another branch is lower by more than the hysteresis margin";
    return sol;
  }
  IkmSolution stay = make_solution(c, r);
  stay.branches = std::move(sol.branches);
  return stay;
}

}  // namespace ph
