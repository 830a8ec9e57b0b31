#include "core/bridge_safety.hpp"

#include <algorithm>
#include <cmath>

#include "core/validation.hpp"

namespace ph::bridge {
namespace {

constexpr double kMaxPressure = 1.0e6;  // 10 bar: beyond any soft actuator's regulator

bool armed(Mode m) { return m == Mode::armed || m == Mode::run || m == Mode::hold; }

std::string ms(double s) { return format_rounded(1e3 * s, 4) + " ms"; }

Transition refuse(const ConsoleState& s, Request r, const std::string& why) {
  return Transition{s, std::string(request_name(r)) + ": refused", std::string(request_name(r)) + ": " + why};
}

Transition go(ConsoleState s, Request r, Mode to) {
  const std::string event = std::string(request_name(r)) + ": " + mode_name(s.mode) + " -> " + mode_name(to);
  s.mode = to;
  return Transition{s, event, std::nullopt};
}

}  // namespace

const char* request_name(Request r) {
  switch (r) {
    case Request::arm: return "arm";
    case Request::run: return "run";
    case Request::hold: return "hold";
    case Request::vent: return "vent";
    case Request::estop: return "estop";
    case Request::reset: return "reset";
    case Request::disarm: return "disarm";
  }
  return "?";
}

std::optional<Error> check_config(const SafetyConfig& c) {
  if (c.p_min.size() != c.p_max.size()) return Error{"limits", std::to_string(c.p_min.size()) + " and " + std::to_string(c.p_max.size()), "need as many minima as maxima"};
  if (c.p_max.empty() || c.p_max.size() > static_cast<std::size_t>(kMaxChannels))
    return Error{"limits", std::to_string(c.p_max.size()) + " channels", "need 1 to " + std::to_string(kMaxChannels) + " channels"};
  for (std::size_t i = 0; i < c.p_max.size(); ++i) {
    const std::string f = "limits[" + std::to_string(i) + "]";
    if (!std::isfinite(c.p_min[i]) || !std::isfinite(c.p_max[i]) || c.p_min[i] > c.p_max[i] || c.p_min[i] > 0.0)
    {
      std::string range = "[";  // appended, not concatenated: g++ 12 warns (-Wrestrict) on the chain
      range += format_number(c.p_min[i]);
      range += ", ";
      range += format_number(c.p_max[i]);
      range += "]";
      return Error{f, range, "must be finite with min <= 0 <= max (zero is the safe set-point)"};
    }
    if (c.p_max[i] > kMaxPressure || c.p_min[i] < -kMaxPressure) return Error{f, format_number(c.p_max[i]), "must stay within +-1e6 Pa (10 bar)"};
  }
  if (!std::isfinite(c.slew) || c.slew <= 0) return Error{"slew", format_number(c.slew), "must be a positive rate (Pa/s)"};
  if (!std::isfinite(c.watchdog) || c.watchdog <= 0 || c.watchdog > 10) return Error{"watchdog", format_number(c.watchdog), "must be a period from 0 to 10 s"};
  return std::nullopt;
}

ConsoleState initial_state(const SafetyConfig& c) {
  ConsoleState s;
  s.commanded.assign(c.p_max.size(), 0.0);
  return s;
}

bool link_live(const ConsoleState& s, double now, const SafetyConfig& c) {
  return s.last_telemetry_time && now - *s.last_telemetry_time <= c.watchdog && s.last_ack_time && now - *s.last_ack_time <= c.watchdog;
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::accepted: return "accepted";
    case Verdict::duplicate: return "duplicate";
    case Verdict::out_of_order: return "out_of_order";
    case Verdict::stale: return "stale";
    case Verdict::malformed: return "malformed";
    case Verdict::jump: return "jump";
    case Verdict::implausible: return "implausible";
  }
  return "?";
}

Transition request(const ConsoleState& s, Request r, double now, const SafetyConfig& c) {
  switch (r) {
    case Request::estop: {  // always, from anywhere; latched
      Transition t = go(s, r, Mode::estop);
      t.state.estop_latched = true;
      return t;
    }
    case Request::vent: return s.mode == Mode::estop ? refuse(s, r, "the e-stop is latched (reset first)") : go(s, r, Mode::vent);
    case Request::reset: {  // clears the latch into idle; never starts anything
      if (s.mode != Mode::estop && s.mode != Mode::vent) return refuse(s, r, std::string("nothing to reset in ") + mode_name(s.mode));
      Transition t = go(s, r, Mode::idle);
      t.state.estop_latched = false;
      return t;
    }
    case Request::disarm: return s.mode == Mode::estop ? refuse(s, r, "the e-stop is latched (reset first)") : go(s, r, Mode::idle);
    case Request::arm: {
      if (s.estop_latched) return refuse(s, r, "the e-stop is latched (reset first)");
      if (s.mode == Mode::armed || s.mode == Mode::run || (s.mode == Mode::hold && !s.watchdog_tripped)) return refuse(s, r, std::string("already armed (") + mode_name(s.mode) + ")");
      if (!link_live(s, now, c))
        return refuse(s, r, "no live link (the rig must answer and acknowledge this console's commands within the watchdog period, " + ms(c.watchdog) + ")");
      Transition t = go(s, r, Mode::armed);
      t.state.watchdog_tripped = false;  // the set-points stay: from idle or vent they are zero; from a
      return t;                          // hold the rig still holds them (had it vented, it says so: see tick)
    }
    case Request::run:
      if (s.estop_latched) return refuse(s, r, "the e-stop is latched (reset first)");
      if (s.mode != Mode::armed && s.mode != Mode::hold) return refuse(s, r, std::string("arm first (now ") + mode_name(s.mode) + ")");
      if (s.watchdog_tripped) return refuse(s, r, "the watchdog tripped: re-arm first");
      if (!link_live(s, now, c)) return refuse(s, r, "no live telemetry");
      return go(s, r, Mode::run);
    case Request::hold:
      if (s.estop_latched) return refuse(s, r, "the e-stop is latched (reset first)");
      if (!armed(s.mode)) return refuse(s, r, std::string("nothing to hold in ") + mode_name(s.mode));
      return go(s, r, Mode::hold);
  }
  return refuse(s, r, "unknown request");
}

Reception receive(const ConsoleState& s, const Result<Telemetry>& t, double now, double resync_after) {
  Reception out{s, Verdict::malformed};
  if (!t) {
    ++out.state.counters.malformed;
    return out;
  }
  const std::uint64_t seq = t->seq;
  const bool resync = s.last_telemetry_time && now - *s.last_telemetry_time > resync_after;
  if (resync) out.state.last_telemetry_seq.reset(), ++out.state.counters.resyncs;
  if (!resync && s.last_telemetry_seq && seq <= *s.last_telemetry_seq) {
    const std::uint64_t last = *s.last_telemetry_seq;
    out.verdict = seq == last ? Verdict::duplicate : last - seq < kStaleWindow ? Verdict::out_of_order : Verdict::stale;
    ++(out.verdict == Verdict::duplicate ? out.state.counters.duplicate : out.verdict == Verdict::out_of_order ? out.state.counters.out_of_order : out.state.counters.stale);
    return out;
  }
  const auto plausible = [&](const Telemetry& x) {
    for (double p : x.pressures)
      if (std::abs(p) > 1e7) return false;
    for (double b : x.bend)
      if (std::abs(b) > 100) return false;
    for (double f : x.forces)
      if (std::abs(f) > 1e5) return false;
    for (const Vec3& m : x.markers)
      if (m.cwiseAbs().maxCoeff() > 100) return false;
    return x.ack < s.next_seq;  // never ahead of what was sent
  };
  if (!resync && s.last_telemetry_seq && seq - *s.last_telemetry_seq > kMaxJump) {
    out.verdict = Verdict::jump;
    ++out.state.counters.jumps;
    return out;
  }
  if (!plausible(*t)) {
    out.verdict = Verdict::implausible;
    ++out.state.counters.implausible;
    return out;
  }
  out.verdict = Verdict::accepted;
  out.state.last_telemetry_seq = seq;
  out.state.last_telemetry_time = now;
  out.state.rig_faults = t->faults;
  if (t->ack > s.last_ack) out.state.last_ack = t->ack, out.state.last_ack_time = now;  // a newer command of ours taken
  ++out.state.counters.accepted;
  return out;
}

Tick tick(const ConsoleState& s0, const std::vector<double>& target, double now, const SafetyConfig& c) {
  Tick out{s0, {}, {}};
  ConsoleState& s = out.state;
  const std::size_t n = c.p_max.size();
  if (s.commanded.size() != n) s.commanded.assign(n, 0.0);
  if (armed(s.mode) && !s.watchdog_tripped && !link_live(s, now, c)) {  // the watchdog, once per trip
    const Mode to = c.on_watchdog == WatchdogAction::hold ? Mode::hold : Mode::vent;
    const double gap = s.last_telemetry_time ? now - *s.last_telemetry_time : INFINITY;
    const bool heard = std::isfinite(gap) && gap <= c.watchdog;
    const double ack_gap = s.last_ack_time ? now - *s.last_ack_time : INFINITY;
    out.events.push_back(heard ? "watchdog: the rig has acknowledged no command for " + (std::isfinite(ack_gap) ? ms(ack_gap) : std::string("ever")) +
                                     " (last ack " + std::to_string(s.last_ack) + ", period " + ms(c.watchdog) + "): " + mode_name(s.mode) + " -> " + mode_name(to)
                               : "watchdog: no telemetry for " + (std::isfinite(gap) ? ms(gap) : std::string("ever")) + " (period " + ms(c.watchdog) + "): " +
                                     mode_name(s.mode) + " -> " + mode_name(to));
    s.mode = to;
    s.watchdog_tripped = true;
    ++s.counters.watchdog_trips;
  }
  if (armed(s.mode) && link_live(s, now, c)) {  // the rig let its pressure go (also in a watchdog hold): so does the console
    for (const char* f : {"estop", "watchdog", "vented"})
      if (std::find(s.rig_faults.begin(), s.rig_faults.end(), f) != s.rig_faults.end()) {
        out.events.push_back(std::string("the rig reports '") + f + "': " + mode_name(s.mode) + " -> vent (arm again)");
        s.mode = Mode::vent;
        s.watchdog_tripped = true;
        ++s.counters.rig_fault_trips;
        break;
      }
  }
  const double dt = s.last_command_time ? std::max(0.0, now - *s.last_command_time) : 0.0;
  if (!armed(s.mode)) {
    std::fill(s.commanded.begin(), s.commanded.end(), 0.0);  // idle, vent, estop: zero at once
  } else if (s.mode == Mode::run) {
    bool finite = target.size() == n;
    for (double x : target) finite = finite && std::isfinite(x);
    if (!finite) {
      ++s.counters.refused_targets;
      out.events.push_back(target.size() != n ? "target refused: " + std::to_string(target.size()) + " set-points for " + std::to_string(n) + " channels"
                                              : "target refused: a set-point is not finite");
    } else {
      const double step = c.slew * dt;
      for (std::size_t i = 0; i < n; ++i) {
        const double want = std::clamp(target[i], c.p_min[i], c.p_max[i]);
        if (want != target[i]) {
          ++s.counters.clamps;
          out.events.push_back("clamp: channel " + std::to_string(i) + " " + format_rounded(target[i], 6) + " Pa to " + format_rounded(want, 6) + " Pa");
        }
        s.commanded[i] = std::clamp(want, s.commanded[i] - step, s.commanded[i] + step);
      }
    }
  }  // armed, hold: the last set-points
  out.command = Command{s.next_seq++, now, s.mode, s.commanded};
  s.last_command_time = now;
  return out;
}

std::optional<Error> check_outgoing(const Command& cmd, const SafetyConfig& c) {
  if (cmd.pressures.size() != c.p_max.size())
    return Error{"pressures", std::to_string(cmd.pressures.size()) + " values", "must have one set-point per channel (" + std::to_string(c.p_max.size()) + ")"};
  for (std::size_t i = 0; i < cmd.pressures.size(); ++i) {
    const double p = cmd.pressures[i];
    const std::string f = "pressures[" + std::to_string(i) + "]";
    if (!std::isfinite(p)) return Error{f, format_number(p), "must be finite"};
    if (p < c.p_min[i] || p > c.p_max[i]) return Error{f, format_number(p), "must be within [" + format_number(c.p_min[i]) + ", " + format_number(c.p_max[i]) + "] Pa"};
    if (!armed(cmd.mode) && p != 0.0) return Error{f, format_number(p), std::string("must be 0 in ") + mode_name(cmd.mode)};
  }
  return std::nullopt;
}

}  // namespace ph::bridge
