// The rig protocol's codecs and the console's safety logic (core/bridge_protocol, core/bridge_safety),
// against layouts and transition tables written out here from docs/bridge-protocol.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include <fstream>
#include <sstream>

#include "core/bridge_control.hpp"
#include "core/bridge_protocol.hpp"
#include "core/bridge_safety.hpp"
#include "core/json_io.hpp"
#include "core/rig_model.hpp"
#include "core/rod_json.hpp"

using namespace ph;
using namespace ph::bridge;

namespace {

std::string doubles(const std::vector<double>& v, bool big_endian = false) {
  std::string out;
  for (double x : v) {
    unsigned char b[8];
    std::memcpy(b, &x, 8);  // this machine is little-endian (x86-64, wasm)
    if (big_endian) std::reverse(b, b + 8);
    out.append(reinterpret_cast<char*>(b), 8);
  }
  return out;
}

Telemetry sample_telemetry() {
  Telemetry t;
  t.seq = 41, t.t = 12.25, t.ack = 40;
  t.pressures = {101325.5, 0.0, 2.5e5};
  t.bend = {0.1, -0.2};
  t.forces = {1.5};
  t.markers = {Vec3(0.01, 0.02, 0.03), Vec3(-0.1, 0.2, 1e-3)};
  t.faults = {"watchdog", "vented"};
  return t;
}

}  // namespace

// ------------------------------------------------------------------ codecs -----------------------------

TEST(BridgeProtocol, F64CommandLayoutIsTheDocumentedDoubleVector) {
  const Command c{7, 0.5, Mode::run, {1000.0, 2000.0}};
  Result<std::string> b = encode(c, Codec::f64);
  ASSERT_TRUE(b) << b.error().message();
  // magic, version, kind, seq, t, mode, channels, p0, p1
  EXPECT_EQ(*b, doubles({1346917204.0, 1, 1, 7, 0.5, 2, 2, 1000.0, 2000.0}));
  EXPECT_EQ(f64_command_size(2), 72u);
  EXPECT_EQ(b->size(), f64_command_size(2));
}

TEST(BridgeProtocol, F64TelemetryLayoutIsTheDocumentedDoubleVector) {
  Result<std::string> b = encode(sample_telemetry(), Codec::f64);
  ASSERT_TRUE(b) << b.error().message();
  // magic, version, kind, seq, t, ack, channels, bend, forces, markers, fault word (watchdog=1, vented=32)
  EXPECT_EQ(*b, doubles({1346917204.0, 1, 2, 41, 12.25, 40, 3, 2, 1, 2, 33, 101325.5, 0.0, 2.5e5, 0.1, -0.2, 1.5, 0.01, 0.02, 0.03, -0.1, 0.2, 1e-3}));
  EXPECT_EQ(b->size(), f64_telemetry_size(3, 2, 1, 2));
}

TEST(BridgeProtocol, BothCodecsRoundTripExactly) {
  for (Codec codec : {Codec::json, Codec::f64}) {
    const Command c{123456789, 1.0 / 3.0, Mode::hold, {0.1, 1e5 / 3.0, 0.0}};
    Result<Command> c2 = decode_command(*encode(c, codec), codec);
    ASSERT_TRUE(c2) << c2.error().message();
    EXPECT_EQ(c2->seq, c.seq);
    EXPECT_EQ(c2->t, c.t);
    EXPECT_EQ(c2->mode, c.mode);
    EXPECT_EQ(c2->pressures, c.pressures);
    const Telemetry t = sample_telemetry();
    Result<Telemetry> t2 = decode_telemetry(*encode(t, codec), codec);
    ASSERT_TRUE(t2) << t2.error().message();
    EXPECT_EQ(t2->seq, t.seq);
    EXPECT_EQ(t2->ack, t.ack);
    EXPECT_EQ(t2->t, t.t);
    EXPECT_EQ(t2->pressures, t.pressures);
    EXPECT_EQ(t2->bend, t.bend);
    EXPECT_EQ(t2->forces, t.forces);
    ASSERT_EQ(t2->markers.size(), 2u);
    EXPECT_EQ(t2->markers[1], t.markers[1]);
    EXPECT_EQ(t2->faults, t.faults);
  }
}

TEST(BridgeProtocol, ABigEndianF64SenderIsDetectedByItsMagic) {
  Result<Command> c = decode_command(doubles({1346917204.0, 1, 1, 9, 2.0, 4, 1, 500.0}, true), Codec::f64);
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->seq, 9u);
  EXPECT_EQ(c->mode, Mode::vent);
  EXPECT_EQ(c->pressures, std::vector<double>{500.0});
}

TEST(BridgeProtocol, MalformedF64FramesAreRefusedWithTheirReason) {
  const std::vector<double> good = {1346917204.0, 1, 1, 9, 2.0, 2, 2, 500.0, 600.0};
  ASSERT_TRUE(decode_command(doubles(good), Codec::f64));
  const auto why = [](const std::string& bytes) {
    Result<Command> c = decode_command(bytes, Codec::f64);
    return c ? std::string("accepted") : c.error().message();
  };
  std::vector<double> v = good;
  v[0] = 1.0;
  EXPECT_EQ(why(doubles(v)), "magic: must be 1346917204 (not an f64 frame of this protocol), got 1");
  v = good, v[1] = 2;
  EXPECT_EQ(why(doubles(v)), "version: must be 1, got 2");
  v = good, v[2] = 2;
  EXPECT_EQ(why(doubles(v)), "kind: must be 1 (a command), got 2");
  v = good, v[3] = -1;
  EXPECT_EQ(why(doubles(v)), "seq: must be an integer from 0 to 2^53, got -1");
  v = good, v[3] = 1.5;
  EXPECT_EQ(why(doubles(v)), "seq: must be an integer from 0 to 2^53, got 1.5");
  v = good, v[5] = 6;
  EXPECT_EQ(why(doubles(v)), "mode: must be an integer from 0 to 5, got 6");
  v = good, v[6] = 3;  // says 3 channels, carries 2
  EXPECT_EQ(why(doubles(v)), "datagram: must be 80 bytes for 3 channels, got 72 bytes");
  v = good, v[6] = 1e9;
  EXPECT_EQ(why(doubles(v)), "channels: must be an integer from 0 to 16, got 1000000000");
  v = good, v[8] = NAN;
  EXPECT_EQ(why(doubles(v)), "pressures[1]: must be finite, got nan");
  v = good, v[4] = INFINITY;
  EXPECT_EQ(why(doubles(v)), "t: must be finite, got inf");
  EXPECT_EQ(why(doubles(good).substr(0, 70)), "datagram: an f64 datagram is a whole number of float64 values, at least 3, got 70 bytes");
  EXPECT_EQ(why(std::string(1480, '\0')), "datagram: must be at most 1472 bytes, got 1480 bytes");
  EXPECT_EQ(why(""), "datagram: an f64 datagram is a whole number of float64 values, at least 3, got 0 bytes");
  // telemetry: the counts must add up, the fault word must be one
  std::vector<double> t = {1346917204.0, 1, 2, 1, 0.0, 0, 1, 0, 0, 1, 0, 5.0, 0.1, 0.2, 0.3};
  ASSERT_TRUE(decode_telemetry(doubles(t), Codec::f64));
  t[10] = 64;
  EXPECT_EQ(decode_telemetry(doubles(t), Codec::f64).error().message(), "faults: must be a fault word from 0 to 63, got 64");
  t[10] = 0, t[9] = 2;
  EXPECT_EQ(decode_telemetry(doubles(t), Codec::f64).error().message(), "datagram: must be 144 bytes for its counts, got 120 bytes");
}

TEST(BridgeProtocol, MalformedJsonIsRefusedWithTheField) {
  const auto why = [](const std::string& text) {
    Result<Command> c = decode_command(text, Codec::json);
    return c ? std::string("accepted") : c.error().message();
  };
  EXPECT_EQ(why(R"({"type":"command","seq":1,"t":0.5,"mode":"run","pressures":[1,2]})"), "accepted");
  EXPECT_EQ(why(R"({"type":"telemetry","seq":1,"t":0.5,"mode":"run","pressures":[1,2]})"), "type: must be \"command\", got \"telemetry\"");
  EXPECT_EQ(why(R"({"seq":1,"t":0.5,"mode":"run","pressures":[1,2]})"), "type: must be \"command\", got nothing");
  EXPECT_EQ(why(R"({"type":"command","seq":1,"t":0.5,"mode":"fly","pressures":[1,2]})"), "mode: must be one of idle, armed, run, hold, vent, estop, got \"fly\"");
  EXPECT_EQ(why(R"({"type":"command","seq":-1,"t":0.5,"mode":"run","pressures":[]})"), "seq: must be an integer from 0 to 2^53, got -1");
  EXPECT_EQ(why(R"({"type":"command","seq":1.5,"t":0.5,"mode":"run","pressures":[]})"), "seq: must be an integer from 0 to 2^53, got 1.5");
  EXPECT_EQ(why(R"({"type":"command","seq":9007199254740993,"t":0.5,"mode":"run","pressures":[]})"), "seq: must be below 2^53, got 9007199254740993");
  EXPECT_EQ(why(R"({"type":"command","seq":1,"t":0.5,"mode":"run","pressures":[1,"x"]})"), "pressures[1]: must be a number, not a string, got \"x\"");
  EXPECT_EQ(why(R"({"type":"command","seq":1,"t":0.5,"mode":"run","pressures":[1],"extra":0})").substr(0, 23), "extra: unknown field (e");
  EXPECT_EQ(why(R"({"type":"command","seq":1,"t":0.5,"mode":"run"})"), "pressures: is required");
  EXPECT_EQ(why(R"({"type":"command","type":"command","seq":1,"t":0.5,"mode":"run","pressures":[]})").substr(0, 24), "invalid JSON in datagram");
  EXPECT_EQ(why("[1,2]"), "datagram: must be a JSON object, got [1,2]");
  EXPECT_EQ(why("{\"type\":\"comm"), decode_command("{\"type\":\"comm", Codec::json).error().message());
  EXPECT_NE(why("{\"type\":\"comm").find("invalid JSON in datagram"), std::string::npos);
  std::string many = R"({"type":"command","seq":1,"t":0,"mode":"run","pressures":[)";
  for (int i = 0; i < 17; ++i) many += (i ? ",0" : "0");
  EXPECT_EQ(why(many + "]}"), "pressures: at most 16 values, got 17");
}

TEST(BridgeProtocol, EncodingRefusesWhatTheRigWouldRefuse) {
  EXPECT_EQ(encode(Command{1, 0.0, Mode::run, {1.0, NAN}}, Codec::json).error().message(), "pressures[1]: must be finite, got nan");
  EXPECT_EQ(encode(Command{1, NAN, Mode::run, {}}, Codec::f64).error().message(), "t: must be finite, got nan");
  EXPECT_EQ(encode(Command{1, 0.0, Mode::run, std::vector<double>(17, 0.0)}, Codec::f64).error().message(), "pressures: at most 16 channels, got 17");
  Telemetry t = sample_telemetry();
  t.faults = {"a cat on the valve"};
  EXPECT_TRUE(encode(t, Codec::json));  // json carries any fault name
  EXPECT_EQ(encode(t, Codec::f64).error().message(),
            "faults[0]: the f64 codec carries only watchdog, overpressure, sensor, estop, limit, vented, got a cat on the valve");
  t.faults.assign(16, std::string(64, 'x'));
  t.markers.assign(16, Vec3(0.123456789012345, 0.123456789012345, 0.123456789012345));
  EXPECT_EQ(encode(t, Codec::json).error().message().substr(0, 58), "datagram: must be at most 1472 bytes (one Ethernet frame),");
}

// ------------------------------------------------------------------ safety -----------------------------

namespace {

SafetyConfig config(WatchdogAction w = WatchdogAction::hold) {
  SafetyConfig c;
  c.p_min = {0.0, 0.0};
  c.p_max = {150000.0, 100000.0};
  c.slew = 50000.0;
  c.watchdog = 0.1;
  c.on_watchdog = w;
  return c;
}

Telemetry telemetry(std::uint64_t seq, std::uint64_t ack = 0) {
  Telemetry t;
  t.seq = seq;
  t.ack = ack;
  return t;
}

// A console that has heard the rig at `now`, the rig acknowledging the newest command sent.
ConsoleState heard(ConsoleState s, std::uint64_t seq, double now) { return receive(s, telemetry(seq, s.next_seq - 1), now).state; }

// A console that has sent its first (idle) command at `now`.
ConsoleState started(const SafetyConfig& c, double now = 0.0) { return tick(initial_state(c), std::vector<double>(c.p_max.size(), 0.0), now, c).state; }

// A console armed and running on a live link at t = 0, its first run command (zero) sent.
ConsoleState running(const SafetyConfig& c) {
  ConsoleState s = heard(started(c), 1, 0.0);
  s = request(request(s, Request::arm, 0.0, c).state, Request::run, 0.0, c).state;
  return tick(s, std::vector<double>(c.p_max.size(), 0.0), 0.0, c).state;
}

}  // namespace

TEST(BridgeSafety, ConfigurationIsChecked) {
  EXPECT_FALSE(check_config(config()));
  SafetyConfig c = config();
  c.p_max[1] = NAN;
  EXPECT_EQ(check_config(c)->field, "limits[1]");
  c = config(), c.p_min[0] = 1000;
  EXPECT_EQ(check_config(c)->message(), "limits[0]: must be finite with min <= 0 <= max (zero is the safe set-point), got [1000, 150000]");
  c = config(), c.slew = 0;
  EXPECT_EQ(check_config(c)->message(), "slew: must be a positive rate (Pa/s), got 0");
  c = config(), c.watchdog = -1;
  EXPECT_EQ(check_config(c)->field, "watchdog");
  c = config(), c.p_max[0] = 2e6;
  EXPECT_EQ(check_config(c)->message(), "limits[0]: must stay within +-1e6 Pa (10 bar), got 2000000");
}

// Every request in every mode, with and without live telemetry: the table of docs/bridge-protocol.md.
TEST(BridgeSafety, TheTransitionTableHoldsForEveryModeAndRequest) {
  const SafetyConfig c = config();
  struct Row {
    Mode from;
    bool tripped;
    Request r;
    std::optional<Mode> live, dead;  // the mode reached with live / without telemetry; nullopt: refused
  };
  using M = Mode;
  using R = Request;
  const std::optional<Mode> no;
  const std::vector<Row> table = {
      {M::idle, false, R::arm, M::armed, no}, {M::idle, false, R::run, no, no}, {M::idle, false, R::hold, no, no},
      {M::idle, false, R::vent, M::vent, M::vent}, {M::idle, false, R::estop, M::estop, M::estop}, {M::idle, false, R::reset, no, no},
      {M::idle, false, R::disarm, M::idle, M::idle},
      {M::armed, false, R::arm, no, no}, {M::armed, false, R::run, M::run, no}, {M::armed, false, R::hold, M::hold, M::hold},
      {M::armed, false, R::vent, M::vent, M::vent}, {M::armed, false, R::estop, M::estop, M::estop}, {M::armed, false, R::reset, no, no},
      {M::armed, false, R::disarm, M::idle, M::idle},
      {M::run, false, R::arm, no, no}, {M::run, false, R::run, no, no}, {M::run, false, R::hold, M::hold, M::hold},
      {M::run, false, R::vent, M::vent, M::vent}, {M::run, false, R::estop, M::estop, M::estop}, {M::run, false, R::reset, no, no},
      {M::run, false, R::disarm, M::idle, M::idle},
      {M::hold, false, R::arm, no, no}, {M::hold, false, R::run, M::run, no}, {M::hold, false, R::hold, M::hold, M::hold},
      {M::hold, false, R::vent, M::vent, M::vent}, {M::hold, false, R::estop, M::estop, M::estop}, {M::hold, false, R::reset, no, no},
      {M::hold, false, R::disarm, M::idle, M::idle},
      // after a watchdog trip: hold must be re-armed before running again
      {M::hold, true, R::arm, M::armed, no}, {M::hold, true, R::run, no, no}, {M::hold, true, R::disarm, M::idle, M::idle},
      {M::vent, true, R::arm, M::armed, no}, {M::vent, true, R::run, no, no},
      {M::vent, false, R::arm, M::armed, no}, {M::vent, false, R::run, no, no}, {M::vent, false, R::hold, no, no},
      {M::vent, false, R::vent, M::vent, M::vent}, {M::vent, false, R::estop, M::estop, M::estop}, {M::vent, false, R::reset, M::idle, M::idle},
      {M::vent, false, R::disarm, M::idle, M::idle},
      // the e-stop is latched: only reset leaves it, into idle
      {M::estop, false, R::arm, no, no}, {M::estop, false, R::run, no, no}, {M::estop, false, R::hold, no, no},
      {M::estop, false, R::vent, no, no}, {M::estop, false, R::estop, M::estop, M::estop}, {M::estop, false, R::reset, M::idle, M::idle},
      {M::estop, false, R::disarm, no, no},
  };
  for (const Row& row : table)
    for (bool live : {true, false}) {
      ConsoleState s = initial_state(c);
      s.mode = row.from, s.watchdog_tripped = row.tripped, s.estop_latched = row.from == M::estop;
      s.next_seq = 2;  // command 1 went out
      if (live) s = heard(s, 1, 10.0 - 0.05);
      const Transition t = request(s, row.r, 10.0, c);
      const std::optional<Mode> want = live ? row.live : row.dead;
      const std::string what = std::string(mode_name(row.from)) + (row.tripped ? " (tripped) " : " ") + request_name(row.r) + (live ? " live" : " dead");
      if (want) {
        EXPECT_FALSE(t.refused) << what << ": " << *t.refused;
        EXPECT_EQ(t.state.mode, *want) << what;
        EXPECT_EQ(t.state.estop_latched, *want == M::estop) << what;
      } else {
        EXPECT_TRUE(t.refused) << what;
        EXPECT_EQ(t.state.mode, row.from) << what;
      }
    }
}

TEST(BridgeSafety, NothingButZeroUnlessArmed) {
  const SafetyConfig c = config();
  for (Mode m : {Mode::idle, Mode::vent, Mode::estop}) {
    ConsoleState s = heard(started(c), 1, 0.0);
    s.mode = m, s.commanded = {1000.0, 2000.0};  // even with set-points left from before
    const Tick t = tick(s, {50000.0, 50000.0}, 0.01, c);
    EXPECT_EQ(t.command.pressures, (std::vector<double>{0.0, 0.0})) << mode_name(m);
    EXPECT_EQ(t.command.mode, m);
    EXPECT_FALSE(check_outgoing(t.command, c));
  }
}

// Running: the set-points move toward the target at the slew rate, never beyond the limits.
TEST(BridgeSafety, RunTracksTheTargetWithinSlewAndLimits) {
  const SafetyConfig c = config();
  ConsoleState s = heard(started(c), 1, 0.0);
  s = request(s, Request::arm, 0.0, c).state;
  s = request(s, Request::run, 0.0, c).state;
  s = tick(s, {0, 0}, 0.0, c).state;  // the first command
  std::uint64_t seq = 1;
  double t = 0.0;
  for (int k = 1; k <= 4000; ++k) {  // 4 s at 1 kHz
    t = k * 1e-3;
    s = heard(s, ++seq, t);
    const std::vector<double> before = s.commanded;
    const Tick out = tick(s, {120000.0, 250000.0}, t, c);
    s = out.state;
    for (int i = 0; i < 2; ++i) {
      EXPECT_LE(std::abs(out.command.pressures[i] - before[i]), c.slew * 1e-3 * (1 + 1e-12)) << k;
      EXPECT_LE(out.command.pressures[i], c.p_max[i]);
    }
    EXPECT_FALSE(check_outgoing(out.command, c));
  }
  EXPECT_DOUBLE_EQ(s.commanded[0], 120000.0);  // 2.4 s at 0.5 bar/s
  EXPECT_DOUBLE_EQ(s.commanded[1], 100000.0);  // clamped to its 1 bar
  EXPECT_EQ(s.counters.clamps, 4000u);
  // after 1 s the first channel is at 50 kPa exactly (0.5 bar/s)
  ConsoleState r = heard(started(c), 1, 0.0);
  r = request(request(r, Request::arm, 0.0, c).state, Request::run, 0.0, c).state;
  r = tick(r, {0, 0}, 0.0, c).state;
  r = heard(r, 2, 0.999);
  EXPECT_NEAR(tick(r, {1e5, 0}, 1.0, c).command.pressures[0], 50000.0, 1e-9);
}

TEST(BridgeSafety, ANonFiniteTargetIsRefusedAndTheLastSetPointsKept) {
  const SafetyConfig c = config();
  ConsoleState s = running(c);
  s = heard(s, 2, 0.5);
  s = tick(s, {1e5, 1e4}, 0.5, c).state;
  const std::vector<double> kept = s.commanded;
  for (const std::vector<double>& bad : {std::vector<double>{NAN, 0.0}, {0.0, INFINITY}, {1.0}}) {
    const Tick t = tick(s, bad, 0.51, c);
    EXPECT_EQ(t.command.pressures, kept);
    ASSERT_EQ(t.events.size(), 1u);
    EXPECT_EQ(t.events[0].substr(0, 15), "target refused:");
  }
  EXPECT_EQ(tick(s, {NAN, 0.0}, 0.51, c).state.counters.refused_targets, 1u);
}

TEST(BridgeSafety, TheLastCheckRefusesWhatTheLogicNeverSends) {
  const SafetyConfig c = config();
  EXPECT_EQ(check_outgoing(Command{1, 0, Mode::run, {NAN, 0}}, c)->message(), "pressures[0]: must be finite, got nan");
  EXPECT_EQ(check_outgoing(Command{1, 0, Mode::run, {0, 100001}}, c)->message(), "pressures[1]: must be within [0, 100000] Pa, got 100001");
  EXPECT_EQ(check_outgoing(Command{1, 0, Mode::idle, {1, 0}}, c)->message(), "pressures[0]: must be 0 in idle, got 1");
  EXPECT_EQ(check_outgoing(Command{1, 0, Mode::run, {1}}, c)->message(), "pressures: must have one set-point per channel (2), got 1 values");
}

// The watchdog: telemetry stops while running -> hold (or vent) within one period, an alarm, and no
// running again before a new arm on a live link.
TEST(BridgeSafety, TheWatchdogTripsAndOnlyARearmRecovers) {
  for (WatchdogAction action : {WatchdogAction::hold, WatchdogAction::vent}) {
    const SafetyConfig c = config(action);
    ConsoleState s = running(c);
    s = heard(s, 2, 1.0);
    s = tick(s, {3e4, 0}, 1.0, c).state;  // 30 kPa after 1 s
    const std::vector<double> held = s.commanded;
    Tick t = tick(s, {1e5, 0}, 1.0999, c);  // within 100 ms of the last telemetry: still live
    EXPECT_EQ(t.command.mode, Mode::run);
    EXPECT_EQ(t.state.counters.watchdog_trips, 0u);
    s = tick(s, {1e5, 0}, 1.0, c).state;
    t = tick(s, {1e5, 0}, 1.1001, c);  // just past the period: tripped
    EXPECT_EQ(t.command.mode, action == WatchdogAction::hold ? Mode::hold : Mode::vent);
    EXPECT_EQ(t.command.pressures, (action == WatchdogAction::hold ? held : std::vector<double>{0.0, 0.0}));
    EXPECT_EQ(t.state.counters.watchdog_trips, 1u);
    ASSERT_EQ(t.events.size(), 1u);
    EXPECT_EQ(t.events[0].substr(0, 38), "watchdog: no telemetry for 100.1 ms (p");
    s = t.state;
    s = tick(s, {1e5, 0}, 1.2, c).state;  // stays tripped, counted once
    EXPECT_EQ(s.counters.watchdog_trips, 1u);
    s = heard(s, 3, 3.0);  // the rig answers again
    EXPECT_TRUE(request(s, Request::run, 3.0, c).refused);
    s = request(s, Request::arm, 3.0, c).state;
    EXPECT_EQ(s.mode, Mode::armed);
    s = request(s, Request::run, 3.0, c).state;
    EXPECT_EQ(s.mode, Mode::run);
  }
}

TEST(BridgeSafety, AnEstopVentsAtOnceAndStaysVentedUntilReset) {
  const SafetyConfig c = config();
  ConsoleState s = running(c);
  s = heard(s, 2, 1.0);
  s = tick(s, {1e5, 1e5}, 1.0, c).state;
  ASSERT_GT(s.commanded[0], 0.0);
  s = request(s, Request::estop, 1.0, c).state;
  std::uint64_t seq = 2;
  for (int k = 1; k <= 100; ++k) {  // whatever the target and the link, zero in estop
    s = heard(s, ++seq, 1.0 + k * 1e-3);
    for (Request r : {Request::arm, Request::run, Request::hold, Request::vent, Request::disarm}) EXPECT_TRUE(request(s, r, 1.0 + k * 1e-3, c).refused);
    const Tick t = tick(s, {1e5, 1e5}, 1.0 + k * 1e-3, c);
    EXPECT_EQ(t.command.mode, Mode::estop);
    EXPECT_EQ(t.command.pressures, (std::vector<double>{0.0, 0.0}));
    s = t.state;
  }
  s = request(s, Request::reset, 1.2, c).state;
  EXPECT_EQ(s.mode, Mode::idle);  // reset never restarts anything
  EXPECT_EQ(tick(s, {1e5, 1e5}, 1.2, c).command.pressures, (std::vector<double>{0.0, 0.0}));
}

TEST(BridgeSafety, StaleDuplicateOutOfOrderAndMalformedTelemetryIsDropped) {
  ConsoleState s = initial_state(config());
  const auto feed = [&](std::uint64_t seq, double now) {
    Reception r = receive(s, telemetry(seq), now);
    s = r.state;
    return r.verdict;
  };
  EXPECT_EQ(feed(5, 0.0), Verdict::accepted);
  EXPECT_EQ(feed(6, 0.1), Verdict::accepted);
  EXPECT_EQ(feed(6, 0.2), Verdict::duplicate);
  EXPECT_EQ(feed(4, 0.3), Verdict::out_of_order);
  EXPECT_EQ(*s.last_telemetry_time, 0.1);  // dropped ones do not feed the watchdog
  EXPECT_EQ(feed(200, 0.4), Verdict::accepted);
  EXPECT_EQ(feed(200 - 63, 0.5), Verdict::out_of_order);
  EXPECT_EQ(feed(200 - 64, 0.5), Verdict::stale);
  s = receive(s, Result<Telemetry>(Error{"magic", "1", "bad"}), 0.6).state;
  EXPECT_EQ(s.counters.accepted, 3u);
  EXPECT_EQ(s.counters.duplicate, 1u);
  EXPECT_EQ(s.counters.out_of_order, 2u);
  EXPECT_EQ(s.counters.stale, 1u);
  EXPECT_EQ(s.counters.malformed, 1u);
}

// A long random session of requests, telemetry gaps and targets (some not finite): whatever happens,
// every command is within its limits and its slew rate, zero unless armed, zero from an e-stop until
// its reset, and never running while the link has been silent for longer than the watchdog period.
TEST(BridgeSafety, InvariantsHoldOverARandomSession) {
  for (WatchdogAction action : {WatchdogAction::hold, WatchdogAction::vent}) {
    const SafetyConfig c = config(action);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ConsoleState s = initial_state(c);
    std::vector<double> last(2, 0.0);
    std::uint64_t seq = 0;
    double now = 0.0, silent_until = -1.0;
    bool estopped = false;
    for (int k = 0; k < 200000; ++k) {
      now += 1e-3 * (0.5 + u(rng));  // a jittery 1 kHz loop
      if (u(rng) < 0.0005) silent_until = now + 0.3 * u(rng);  // the rig goes silent
      if (now > silent_until && u(rng) < 0.8) s = receive(s, telemetry(u(rng) < 0.05 ? seq : ++seq, s.next_seq - 1), now).state;
      if (u(rng) < 0.01) {
        const Request r = static_cast<Request>(static_cast<int>(u(rng) * 7) % 7);
        const Transition t = request(s, r, now, c);
        s = t.state;
        if (r == Request::estop) estopped = true;
        if (r == Request::reset && !t.refused) estopped = false;
      }
      std::vector<double> target = {2e5 * u(rng), 2e5 * u(rng) - 5e4};
      if (u(rng) < 0.01) target[k % 2] = NAN;
      const Tick out = tick(s, target, now, c);
      const double dt = s.last_command_time ? now - *s.last_command_time : 0.0;
      s = out.state;
      const Command& cmd = out.command;
      ASSERT_FALSE(check_outgoing(cmd, c)) << k << ": " << check_outgoing(cmd, c)->message();
      const bool is_armed = cmd.mode == Mode::armed || cmd.mode == Mode::run || cmd.mode == Mode::hold;
      for (int i = 0; i < 2; ++i) {
        if (is_armed) {
          ASSERT_LE(std::abs(cmd.pressures[i] - last[i]), c.slew * dt * (1 + 1e-12) + 1e-9) << k;
        } else {
          ASSERT_EQ(cmd.pressures[i], 0.0) << k;
        }
      }
      if (estopped) {
        ASSERT_EQ(cmd.mode, Mode::estop) << k;
      }
      if (cmd.mode == Mode::run) {
        ASSERT_TRUE(link_live(s, now, c)) << k;
      }
      last = cmd.pressures;
    }
    EXPECT_GT(s.counters.watchdog_trips, 5u);
  }
}

// ------------------------------------------------------------------ the loop, in one process ---------

namespace {

std::vector<RodSegment> actuator(const std::string& name) {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/actuators/" + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  Json j = *parse_json_text(ss.str(), name);
  return *segments_from_json(j["segments"]);
}

// A shape the arm can take: the rod's own equilibrium under the given pressures, as its PH quintic.
std::vector<Vec3> reachable_shape(std::vector<RodSegment> segs, const std::vector<double>& p) {
  std::size_t k = 0;
  for (RodSegment& g : segs)
    for (Chamber& c : g.chambers) c.pressure = p[k++];
  return ph_model_of_rod(*solve_rod(segs, {}))->control_points;
}

struct LoopResult {
  ShapeError error;
  std::vector<double> commanded;
  double tip_gap = 0.0;  // the simulated arm's tip against the desired one (ground truth)
};

// Console and rig at 1 kHz for `seconds`, the rig's stiffness off the model by `factor`.
LoopResult closed_loop(const std::string& arm, const std::vector<double>& shape_pressures, double factor, double seconds) {
  RigConfig rc;
  rc.segments = actuator(arm);
  rc.stiffness_factor = factor;
  const ShapeGoal goal = *shape_goal(reachable_shape(rc.segments, shape_pressures), rc.segments);
  SafetyConfig sc;
  sc.p_min.assign(rig_channels(rc), 0.0);
  sc.p_max = rig_limits(rc);
  sc.slew = 2e5;  // 2 bar/s
  RigState rig = rig_start(rc);
  ConsoleState con = initial_state(sc);
  Trim trim;
  Telemetry last;
  for (int k = 0; k <= seconds * 1000; ++k) {
    const double now = k * 1e-3;
    last = rig_sample(rig, now, rc);
    con = receive(con, Result<Telemetry>(last), now).state;
    if (k == 5) con = request(con, Request::arm, now, sc).state;
    if (k == 6) con = request(con, Request::run, now, sc).state;
    const std::vector<double> target = control_target(goal, trim, last.bend, con.mode == Mode::run ? 1e-3 : 0.0, con.commanded);
    const Tick t = tick(con, target, now, sc);
    con = t.state;
    rig_command(rig, t.command, now, rc);
  }
  LoopResult r;
  r.error = measured_shape(last.markers, goal)->error;
  r.commanded = con.commanded;
  r.tip_gap = (rig.backbone.back() - goal.points.back()).norm();
  return r;
}

}  // namespace

// The finger reaches the commanded shape: with the model's own stiffness by the feed-forward, with a
// 15 % stiffer arm by the bend-sensor trim; the motion capture's PH reconstruction sees it within 2 mm.
TEST(BridgeLoop, TheSimulatedFingerSettlesOnTheCommandedShape) {
  for (double factor : {1.0, 1.15}) {
    const LoopResult r = closed_loop("agilus_finger_1", {80000.0}, factor, 3.0);
    EXPECT_LT(r.tip_gap, 2e-3) << factor;
    EXPECT_LT(r.error.tip, 2e-3) << factor;
    EXPECT_LT(r.error.mean, 2e-3) << factor;
  }
  // two phalanges: two constant-curvature arcs cannot take the PH quintic's shape exactly, and the
  // regulators' 6 kPa steps keep the trim from settling between them: 2.2 mm on the model's stiffness,
  // 2.7 mm on a 15 % stiffer arm (docs/bridge-protocol.md)
  for (double factor : {1.0, 1.15}) EXPECT_LT(closed_loop("agilus_finger_2", {60000.0, 90000.0}, factor, 3.0).tip_gap, 3e-3) << factor;
  // without the trim a 15 % stiffer arm misses: the test above is not the feed-forward alone
  RigConfig rc;
  rc.segments = actuator("agilus_finger_1");
  rc.stiffness_factor = 1.15;
  const ShapeGoal goal = *shape_goal(reachable_shape(rc.segments, {80000.0}), rc.segments);
  RigState rig = rig_start(rc);
  rig_command(rig, Command{1, 0.0, Mode::run, goal.feedforward}, 0.0, rc);
  for (int k = 1; k <= 2000; ++k) rig_sample(rig, k * 1e-3, rc);
  EXPECT_GT((rig.backbone.back() - goal.points.back()).norm(), 4e-3);
}

TEST(BridgeLoop, TheRigQuantisesLagsClampsAndVentsOnItsOwn) {
  RigConfig rc;
  rc.segments = actuator("agilus_finger_1");
  RigState rig = rig_start(rc);
  EXPECT_TRUE(rig_command(rig, Command{1, 0.0, Mode::run, {50000.0}}, 0.0, rc));
  EXPECT_FALSE(rig_command(rig, Command{1, 0.0, Mode::run, {50000.0}}, 0.0, rc));  // a repeated seq
  EXPECT_FALSE(rig_command(rig, Command{2, 0.0, Mode::run, {1.0, 2.0}}, 0.0, rc));  // the wrong channel count
  // one time constant: 1 - 1/e of the regulator's step (50 kPa rounds to 48 kPa at 6 kPa resolution)
  Telemetry t = rig_sample(rig, rc.tau, rc);
  EXPECT_NEAR(t.pressures[0], 48000.0 * (1 - std::exp(-1.0)), 1e-6);
  for (int k = 1; k <= 300; ++k) t = rig_sample(rig, rc.tau + k * 1e-3, rc);
  EXPECT_NEAR(t.pressures[0], 48000.0, 1.0);
  EXPECT_TRUE(rig_command(rig, Command{3, 0.3, Mode::run, {1e6}}, 0.33, rc));  // beyond its 1.5 bar
  EXPECT_EQ(rig.setpoint[0], 150000.0);
  t = rig_sample(rig, 0.34, rc);
  EXPECT_NE(std::find(t.faults.begin(), t.faults.end(), "overpressure"), t.faults.end());
  // no command for longer than its watchdog: vented, and said so
  t = rig_sample(rig, 0.33 + rc.watchdog + 1e-3, rc);
  EXPECT_EQ(rig.setpoint[0], 0.0);
  EXPECT_NE(std::find(t.faults.begin(), t.faults.end(), "watchdog"), t.faults.end());
  // markers: five, the tip cluster 10 mm ahead of the tip
  ASSERT_EQ(t.markers.size(), 5u);
  EXPECT_NEAR((t.markers[4] - t.markers[3]).norm(), 0.01, 6 * rc.marker_noise);
  // the same commands at the same times give the same telemetry
  RigState a = rig_start(rc), b = rig_start(rc);
  for (RigState* r : {&a, &b}) rig_command(*r, Command{1, 0.0, Mode::run, {70000.0}}, 0.0, rc);
  for (int k = 1; k <= 100; ++k) EXPECT_EQ(rig_sample(a, k * 1e-3, rc).markers, rig_sample(b, k * 1e-3, rc).markers);
}

// Found in review: a rig that answers but ignores this console's commands (another session, a refused
// seq) is not a live link; a seq jump or a value no sensor gives is dropped; a rig that vented itself
// makes the console vent; the rig's own watchdog vent is latched until a zero command.
TEST(BridgeSafety, ALinkIsLiveOnlyWhileTheRigAcknowledgesThisConsolesCommands) {
  const SafetyConfig c = config();
  ConsoleState s = started(c);
  s = receive(s, telemetry(1, 0), 0.01).state;  // answered, but nothing acknowledged
  EXPECT_FALSE(link_live(s, 0.01, c));
  EXPECT_TRUE(request(s, Request::arm, 0.01, c).refused);
  s = heard(s, 2, 0.02);  // acknowledges command 1
  ASSERT_TRUE(link_live(s, 0.02, c));
  s = request(request(s, Request::arm, 0.02, c).state, Request::run, 0.02, c).state;
  std::uint64_t seq = 2;
  for (int k = 1; k <= 200; ++k) {  // the rig keeps answering with the same ack: it ignores us
    const double now = 0.02 + k * 1e-3;
    s = receive(s, telemetry(++seq, 1), now).state;
    const Tick t = tick(s, {1e4, 0}, now, c);
    s = t.state;
    for (const std::string& e : t.events)
      if (e.rfind("watchdog", 0) == 0) {
        EXPECT_EQ(e.substr(0, 54), "watchdog: the rig has acknowledged no command for 101 ");
      }
  }
  EXPECT_EQ(s.counters.watchdog_trips, 1u);
  EXPECT_EQ(s.mode, Mode::hold);
}

TEST(BridgeSafety, SeqJumpsAndImplausibleValuesAreDroppedWithoutLockingTheLinkOut) {
  ConsoleState s = started(config());
  s = heard(s, 10, 0.0);
  EXPECT_EQ(receive(s, telemetry(10 + kMaxJump + 1, 1), 0.1).verdict, Verdict::jump);  // a corrupted seq
  EXPECT_EQ(receive(s, telemetry(11, 1), 0.1).verdict, Verdict::accepted);          // the link goes on
  Telemetry t = telemetry(11, 1);
  t.bend = {1e6};
  EXPECT_EQ(receive(s, t, 0.1).verdict, Verdict::implausible);
  t = telemetry(11, 1), t.markers = {Vec3(0, 0, -2.08e205)};
  EXPECT_EQ(receive(s, t, 0.1).verdict, Verdict::implausible);
  t = telemetry(11, 1), t.pressures = {5e7};
  EXPECT_EQ(receive(s, t, 0.1).verdict, Verdict::implausible);
  EXPECT_EQ(receive(s, telemetry(11, 99), 0.1).verdict, Verdict::implausible);  // acks a command never sent
  EXPECT_EQ(receive(s, telemetry(11, 1), 0.1).state.counters.accepted, 2u);
}

TEST(BridgeSafety, ARigThatVentedItselfMakesTheConsoleVentAndRearm) {
  const SafetyConfig c = config();
  ConsoleState s = running(c);
  s = heard(s, 2, 0.5);
  s = tick(s, {5e4, 0}, 0.5, c).state;
  ASSERT_GT(s.commanded[0], 0.0);
  Telemetry t = telemetry(3, s.next_seq - 1);
  t.faults = {"watchdog", "vented"};
  s = receive(s, t, 0.51).state;
  const Tick k = tick(s, {5e4, 0}, 0.51, c);
  EXPECT_EQ(k.command.mode, Mode::vent);
  EXPECT_EQ(k.command.pressures, (std::vector<double>{0.0, 0.0}));
  ASSERT_EQ(k.events.size(), 1u);
  EXPECT_EQ(k.events[0], "the rig reports 'watchdog': run -> vent (arm again)");
  EXPECT_EQ(k.state.counters.rig_fault_trips, 1u);
  EXPECT_TRUE(request(k.state, Request::run, 0.51, c).refused);
}

TEST(BridgeLoop, TheRigsOwnWatchdogVentIsLatchedUntilAZeroCommand) {
  RigConfig rc;
  rc.segments = actuator("agilus_finger_1");
  RigState rig = rig_start(rc);
  rig_command(rig, Command{1, 0.0, Mode::run, {60000.0}}, 0.0, rc);
  rig_sample(rig, 0.3, rc);
  Telemetry t = rig_sample(rig, 0.3 + rc.watchdog + 0.01, rc);  // commands stopped: vented
  EXPECT_EQ(rig.setpoint[0], 0.0);
  rig_command(rig, Command{2, 1.0, Mode::hold, {60000.0}}, 1.0, rc);  // the link is back: still vented
  EXPECT_EQ(rig.setpoint[0], 0.0);
  t = rig_sample(rig, 1.01, rc);
  EXPECT_NE(std::find(t.faults.begin(), t.faults.end(), "vented"), t.faults.end());
  rig_command(rig, Command{3, 1.1, Mode::armed, {0.0}}, 1.1, rc);  // a re-armed console starts from zero
  rig_command(rig, Command{4, 1.2, Mode::run, {6000.0}}, 1.2, rc);
  EXPECT_EQ(rig.setpoint[0], 6000.0);
  t = rig_sample(rig, 1.21, rc);
  EXPECT_EQ(std::find(t.faults.begin(), t.faults.end(), "vented"), t.faults.end());
}

TEST(BridgeSafety, AfterAWatchdogPeriodWithoutTelemetryTheSeqResynchronises) {
  ConsoleState s = heard(started(config()), 60000, 0.0);  // a corrupted seq, under the jump limit
  EXPECT_EQ(receive(s, telemetry(12, 1), 0.05, 0.1).verdict, Verdict::stale);
  const Reception r = receive(s, telemetry(13, 1), 0.15, 0.1);  // nothing accepted for 150 ms
  EXPECT_EQ(r.verdict, Verdict::accepted);
  EXPECT_EQ(r.state.counters.resyncs, 1u);
  EXPECT_EQ(receive(r.state, telemetry(14, 1), 0.16, 0.1).verdict, Verdict::accepted);
}
