#pragma once
// The simulated rig behind `phstudio rig-sim` (docs/bridge-protocol.md, "The rig simulator"): what a
// Festo VPPM regulated, motion-captured soft arm does with the commands it receives. Pure: the caller
// owns the clock and the sockets; the sensor noise comes from a seeded generator in the state, so the
// same commands at the same times give the same telemetry.
//   - regulators: the set-point clamped to the rig's own limits, quantised to their resolution
//     (0.06 bar), reached with a first-order lag (time constant tau);
//   - the arm: the core's Euler-Bernoulli rod under the measured pressures (weightless: lying on a
//     table), its stiffness optionally off the console's model by a factor;
//   - sensors: a bend sensor per segment (the tangent's turn over it, noise 0.3 deg), motion capture at
//     120 Hz (markers at a quarter, half and three quarters of the length and at the tip, plus a tip
//     cluster marker 10 mm ahead along the tip's tangent; noise 0.35 mm), held between frames;
//   - its own watchdog: no command for longer than its period -> vent, faults "watchdog" and "vented",
//     latched: the set-points stay zero until a command asks for zero on every channel (a console that
//     re-armed), so a link that comes back never re-pressurises the arm by itself.
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/bridge_protocol.hpp"
#include "core/rod.hpp"

namespace ph::bridge {

struct RigConfig {
  std::vector<RodSegment> segments;  // the arm (chamber layout, range, material)
  double tau = 0.03;                 // regulator + chamber fill time constant (s)
  double resolution = 6000.0;        // regulator resolution (Pa): 0.06 bar (Festo VPPM)
  double bend_noise = 0.3 * kRodPi / 180.0;  // rad (1 sigma)
  double marker_noise = 0.35e-3;     // m (1 sigma, per axis)
  double marker_rate = 120.0;        // motion-capture frames per second
  double watchdog = 0.5;             // s without a command -> vent
  double stiffness_factor = 1.0;     // the rig's E over the model's (a real arm is never the model)
  std::uint64_t seed = 1;
};

// The channels: every chamber of every segment, base segment first.
int rig_channels(const RigConfig& c);
std::vector<double> rig_limits(const RigConfig& c);  // each channel's pressure_max (Pa)

struct RigState {
  double t = 0.0;
  Mode mode = Mode::idle;
  std::vector<double> setpoint;   // after the rig's own clamp (Pa)
  std::vector<double> pressure;   // in the chambers (Pa)
  std::optional<std::uint64_t> last_seq;
  std::optional<double> last_command_time;
  std::uint64_t telemetry_seq = 0;
  bool watchdog_vented = false;
  bool overpressure = false;      // the last command asked beyond the rig's limits
  std::vector<double> bend;       // last sensor readings (rad)
  std::vector<Vec3> markers;      // last motion-capture frame (m, in the arm's base frame)
  double last_frame_t = -1e9;
  std::vector<Vec3> backbone;     // the simulated arm's backbone at the last frame (for tests)
  std::mt19937_64 rng{1};
  std::uint64_t accepted = 0, refused = 0;  // commands
};

RigState rig_start(const RigConfig& c);

// A command arrives at time `now`: accepted when its seq is newer than the last one's and its channel
// count is the rig's. Returns whether it was accepted.
bool rig_command(RigState& s, const Command& cmd, double now, const RigConfig& c);

// A new console session (another controlling console): its commands' seq start again, and the rig
// vents, latched as by its watchdog, until the new console commands zero on every channel.
void rig_new_session(RigState& s);

// Advances the regulators to `now` (the watchdog first), takes a motion-capture frame if one is due,
// and returns the telemetry of this instant.
Telemetry rig_sample(RigState& s, double now, const RigConfig& c);

}  // namespace ph::bridge
