#pragma once
// The console's safety logic (docs/bridge-protocol.md, "Safety"): what may be commanded, when. Pure
// functions of value types and the console's clock, passed in; the transport (app/) calls them.
//
// Modes: idle (disarmed: zero) -> armed (only while telemetry is live) -> run (set-points tracked
// within limits and slew rate) <-> hold (the last command kept). vent: zero at once. estop: zero at
// once, latched until an explicit reset, which returns to idle and never restarts anything. The
// watchdog: no telemetry for longer than its period while armed, running or holding -> hold or vent
// (configurable), an alarm, and running again needs a new arm.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/bridge_protocol.hpp"
#include "core/result.hpp"

namespace ph::bridge {

enum class WatchdogAction { hold, vent };

struct SafetyConfig {
  std::vector<double> p_min, p_max;  // per channel (Pa); their count is the channel count
  double slew = 50000.0;             // the largest change of a set-point (Pa/s): 0.5 bar/s
  double watchdog = 0.1;             // telemetry must arrive at least this often (s)
  WatchdogAction on_watchdog = WatchdogAction::hold;
};
// Refuses limits that are not finite, a min above its max, a max above 10 bar, a slew or a watchdog
// period that is not positive; errors name the field.
std::optional<Error> check_config(const SafetyConfig& c);

enum class Request { arm, run, hold, vent, estop, reset, disarm };
const char* request_name(Request r);

struct Counters {
  std::uint64_t accepted = 0, duplicate = 0, out_of_order = 0, stale = 0, malformed = 0;
  std::uint64_t jumps = 0, implausible = 0, resyncs = 0;  // a seq too far ahead; values no sensor gives
  std::uint64_t watchdog_trips = 0, rig_fault_trips = 0, clamps = 0, refused_targets = 0;
};

struct ConsoleState {
  Mode mode = Mode::idle;
  bool estop_latched = false;
  bool watchdog_tripped = false;             // set by a trip, cleared by arm
  std::optional<double> last_telemetry_time;  // the console's clock when the last accepted one came
  std::optional<std::uint64_t> last_telemetry_seq;
  std::uint64_t next_seq = 1;
  // the rig's acknowledgement: the newest command of this session it says it accepted, and when
  std::uint64_t last_ack = 0;
  std::optional<double> last_ack_time;
  std::vector<std::string> rig_faults;       // of the last accepted telemetry
  std::vector<double> commanded;             // the last set-points sent (Pa)
  std::optional<double> last_command_time;
  Counters counters;
};

ConsoleState initial_state(const SafetyConfig& c);  // idle, zero set-points
// Live: telemetry accepted, and a command of this session acknowledged, both within the watchdog
// period. A rig that answers but ignores the commands (another console's session, a refused seq) is
// not a live link.
bool link_live(const ConsoleState& s, double now, const SafetyConfig& c);

// An operator's request. `refused` says why when it is not allowed (the state is then unchanged).
struct Transition {
  ConsoleState state;
  std::string event;                  // "arm: idle -> armed", for the log and the status line
  std::optional<std::string> refused;
};
Transition request(const ConsoleState& s, Request r, double now, const SafetyConfig& c);

// A received datagram, decoded or not. Accepted telemetry feeds the watchdog; a duplicate, an
// out-of-order (older than the last, by fewer than kStaleWindow) or a stale (older by more) one is
// counted and dropped, as is a malformed one, one whose seq jumps more than kMaxJump ahead (a
// corrupted seq would otherwise lock the link out), and one with values no sensor gives (implausible:
// |pressure| > 1e7 Pa, |bend| > 100 rad, |force| > 1e5 N, a marker beyond 100 m, an ack ahead of
// every command sent).
enum class Verdict { accepted, duplicate, out_of_order, stale, malformed, jump, implausible };
const char* verdict_name(Verdict v);
constexpr std::uint64_t kStaleWindow = 64;
constexpr std::uint64_t kMaxJump = 100000;  // 100 s at 1 kHz
struct Reception {
  ConsoleState state;
  Verdict verdict;
};
// `resync_after`: when nothing has been accepted for this long (the watchdog period), the next
// well-formed telemetry is taken whatever its seq (a corrupted seq can no longer lock the link out;
// the watchdog has tripped by then, so running again needs a new arm anyway).
Reception receive(const ConsoleState& s, const Result<Telemetry>& t, double now, double resync_after = INFINITY);

// The command to send now, from the mode and, when running, the target set-points: clamped to the
// limits (counted), moved toward at most slew * dt, a target with a non-finite value refused (the
// last command kept, counted). The watchdog is checked first; then the rig's own faults: a rig that
// reports "watchdog", "vented" or "estop" while the console is armed has let its pressure go, so the
// console vents too and needs a new arm. `events` lists what happened.
struct Tick {
  ConsoleState state;
  Command command;
  std::vector<std::string> events;
};
Tick tick(const ConsoleState& s, const std::vector<double>& target, double now, const SafetyConfig& c);

// The last check before a datagram leaves: a command whose set-points are not finite or outside the
// limits, or non-zero while not armed, is refused (the caller sends a vent instead).
std::optional<Error> check_outgoing(const Command& cmd, const SafetyConfig& c);

}  // namespace ph::bridge
