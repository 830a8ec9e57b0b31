#include "core/rig_model.hpp"

#include "core/bridge_control.hpp"

#include <algorithm>
#include <cmath>

namespace ph::bridge {
namespace {

constexpr double kTipCluster = 0.01;  // the tip cluster's second marker, ahead along the tangent (m)

bool pressurised(Mode m) { return m == Mode::armed || m == Mode::run || m == Mode::hold; }

// The arm under the chambers' present pressures: backbone, bend per segment, markers.
void capture(RigState& s, const RigConfig& c) {
  std::vector<RodSegment> segs = c.segments;
  std::size_t k = 0;
  for (RodSegment& g : segs) {
    g.E *= c.stiffness_factor;
    for (Chamber& ch : g.chambers) ch.pressure = s.pressure[k++];
  }
  RodOptions opt;
  opt.steps_per_segment = 60;
  Result<RodSolution> r = solve_rod(segs, {}, opt);
  std::normal_distribution<double> bend_noise(0.0, c.bend_noise), marker_noise(0.0, c.marker_noise);
  if (!r) return;  // keeps the last frame (the model refused: never on the rig's own range)
  const RodSolution& rod = *r;
  s.backbone = rod.points;
  const double L = rod.s.back();
  s.markers.clear();
  for (double f : {0.25, 0.5, 0.75, 1.0}) s.markers.push_back(rod_point_at(rod, f * L));
  s.markers.push_back(rod.points.back() + kTipCluster * rotate(rod.frames.back(), Vec3::UnitX()));
  for (Vec3& m : s.markers) m += Vec3(marker_noise(s.rng), marker_noise(s.rng), marker_noise(s.rng));
  s.bend = segment_bends(rod, c.segments);
  for (double& b : s.bend) b += bend_noise(s.rng);
}

}  // namespace

int rig_channels(const RigConfig& c) {
  int n = 0;
  for (const RodSegment& g : c.segments) n += static_cast<int>(g.chambers.size());
  return n;
}

std::vector<double> rig_limits(const RigConfig& c) {
  std::vector<double> out;
  for (const RodSegment& g : c.segments)
    for (std::size_t i = 0; i < g.chambers.size(); ++i) out.push_back(g.pressure_max);
  return out;
}

RigState rig_start(const RigConfig& c) {
  RigState s;
  s.setpoint.assign(rig_channels(c), 0.0);
  s.pressure.assign(rig_channels(c), 0.0);
  s.rng.seed(c.seed);
  return s;
}

bool rig_command(RigState& s, const Command& cmd, double now, const RigConfig& c) {
  if ((s.last_seq && cmd.seq <= *s.last_seq) || cmd.pressures.size() != s.setpoint.size()) {
    ++s.refused;
    return false;
  }
  s.last_seq = cmd.seq;
  s.last_command_time = now;
  s.mode = cmd.mode;
  bool all_zero = true;
  for (double p : cmd.pressures) all_zero = all_zero && p == 0.0;
  if (all_zero || !pressurised(cmd.mode)) s.watchdog_vented = false;  // the latch clears on a zero command
  const std::vector<double> max = rig_limits(c);
  s.overpressure = false;
  for (std::size_t i = 0; i < s.setpoint.size(); ++i) {
    const double p = pressurised(cmd.mode) && !s.watchdog_vented && std::isfinite(cmd.pressures[i]) ? cmd.pressures[i] : 0.0;
    s.overpressure = s.overpressure || p > max[i] || p < 0.0;
    s.setpoint[i] = std::clamp(p, 0.0, max[i]);  // the rig's own hardware limit
  }
  ++s.accepted;
  return true;
}

void rig_new_session(RigState& s) {
  s.last_seq.reset();
  s.watchdog_vented = true;  // a new controller starts vented: nothing it sends pressurises until it asks for zero
  std::fill(s.setpoint.begin(), s.setpoint.end(), 0.0);
}

Telemetry rig_sample(RigState& s, double now, const RigConfig& c) {
  if (s.last_command_time && now - *s.last_command_time > c.watchdog && !s.watchdog_vented) {
    s.watchdog_vented = true;  // commands stopped: vent
    std::fill(s.setpoint.begin(), s.setpoint.end(), 0.0);
  }
  const double dt = std::max(0.0, now - s.t);
  const double a = 1.0 - std::exp(-dt / c.tau);
  for (std::size_t i = 0; i < s.pressure.size(); ++i) {
    const double q = c.resolution * std::round(s.setpoint[i] / c.resolution);  // the regulator's step
    s.pressure[i] += a * (q - s.pressure[i]);
  }
  s.t = now;
  if (now - s.last_frame_t >= 1.0 / c.marker_rate || s.markers.empty()) {
    capture(s, c);
    s.last_frame_t = now;
  }
  Telemetry t;
  t.seq = ++s.telemetry_seq;
  t.t = now;
  t.ack = s.last_seq.value_or(0);
  t.pressures = s.pressure;
  t.bend = s.bend;
  t.markers = s.markers;
  if (s.watchdog_vented) t.faults = {"watchdog", "vented"};
  if (s.overpressure) t.faults.push_back("overpressure");
  if (s.mode == Mode::estop) t.faults.push_back("estop");
  return t;
}

}  // namespace ph::bridge
