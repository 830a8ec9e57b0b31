// The bridge against a real `phstudio rig-sim` process on loopback (docs/bridge-protocol.md): the
// closed loop, faults, malformed packets, the log, the e-stop. Each test starts its own rig on a free
// port and reads the console's JSON summary and JSON Lines log.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

using nlohmann::json;

namespace {

const std::string kExe = PHSTUDIO_EXE;
const std::string kSrc = PHSTUDIO_SOURCE_DIR;

std::string tmp(const std::string& name) { return ::testing::TempDir() + "phbridge_" + std::to_string(getpid()) + "_" + name; }

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A rig-sim in the background; its first line says where it listens.
// Its process ends with the test (SIGTERM, which makes it print its summary and stop) if its --duration
// has not ended it already: a rig given a long duration outlives whatever slow work the test does.
struct Rig {
  std::string out, address;
  pid_t pid = -1;
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;
  ~Rig() {
    if (pid > 0) kill(pid, SIGTERM);
  }
  explicit Rig(const std::string& options, double duration) {
    out = tmp("rig_" + std::to_string(reinterpret_cast<std::uintptr_t>(this)) + ".out");
    const std::string pidfile = out + ".pid";
    const std::string cmd = kExe + " rig-sim --bind 127.0.0.1:0 --duration " + std::to_string(duration) + " " + options + " > " + out + " 2>&1 & echo $! > " + pidfile;
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    pid = static_cast<pid_t>(std::atol(slurp(pidfile).c_str()));
    for (int i = 0; i < 200 && address.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      const std::string text = slurp(out);
      const std::size_t nl = text.find('\n');
      if (nl != std::string::npos) address = json::parse(text.substr(0, nl))["listening"];
    }
    EXPECT_FALSE(address.empty()) << slurp(out);
  }
  // its summary, the last line, once it has stopped
  json summary() {
    for (int i = 0; i < 300; ++i) {
      const std::string text = slurp(out);
      const std::size_t a = text.find('\n');
      if (a != std::string::npos && a + 1 < text.size() && text.back() == '\n') return json::parse(text.substr(a + 1));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "rig-sim never stopped: " << slurp(out);
    return json::object();
  }
};

struct BridgeRun {
  int code = -1;
  json summary;
  std::vector<json> log;
  std::string err;
};

BridgeRun bridge(const Rig& rig, const std::string& options, bool with_log = true) {
  BridgeRun r;
  static int call = 0;  // each run its own files, kept for a failure's post-mortem
  const std::string n = std::to_string(++call);
  const std::string out = tmp("bridge" + n + ".out"), err = tmp("bridge" + n + ".err"), log = tmp("bridge" + n + ".log");
  std::remove(log.c_str());
  const std::string cmd = kExe + " bridge --rig " + rig.address + " " + options + (with_log ? " --log " + log : "") + " > " + out + " 2> " + err;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  if (r.code == 0) r.summary = json::parse(slurp(out));
  std::ifstream f(log);
  for (std::string line; std::getline(f, line);) r.log.push_back(json::parse(line));
  return r;
}

std::vector<json> lines(const BridgeRun& r, const std::string& dir) {
  std::vector<json> out;
  for (const json& l : r.log)
    if (l.value("dir", "") == dir) out.push_back(l);
  return out;
}

std::vector<json> events(const BridgeRun& r) {
  std::vector<json> out;
  for (const json& l : r.log)
    if (l.contains("event")) out.push_back(l);
  return out;
}

// The run's events, a line each, for a failure's message: what the console saw.
std::string event_text(const BridgeRun& r) {
  std::string out = "\nevents:";
  for (const json& e : events(r)) out += "\n  " + e.dump();
  return out;
}

// Every command within [0, limit] and, between two commands of the armed modes, within the slew rate.
void expect_commands_safe(const BridgeRun& r, double limit, double slew) {
  std::optional<json> prev;
  for (const json& tx : lines(r, "tx")) {
    const json& p = tx["packet"];
    const std::string mode = p["mode"];
    for (const json& x : p["pressures"]) {
      ASSERT_GE(x.get<double>(), 0.0);
      ASSERT_LE(x.get<double>(), limit);
      if (mode != "armed" && mode != "run" && mode != "hold") {
        ASSERT_EQ(x.get<double>(), 0.0) << mode;
      }
    }
    if (prev && (mode == "armed" || mode == "run" || mode == "hold")) {
      const double dt = p["t"].get<double>() - (*prev)["packet"]["t"].get<double>();
      for (std::size_t i = 0; i < p["pressures"].size(); ++i)
        ASSERT_LE(std::abs(p["pressures"][i].get<double>() - (*prev)["packet"]["pressures"][i].get<double>()), slew * dt * (1 + 1e-9) + 1e-6) << tx.dump();
    }
    prev = tx;
  }
}

const std::string kFinger = kSrc + "/assets/scenes/finger_one.json";

// The consoles here run with a 0.3 s watchdog instead of the default 0.1 s. No test's subject is a 100 ms
// gap, but on this 2-core machine under load (a make -j2 and a fresh-machine build alongside) telemetry
// came 101 ms late now and then, even with both loops at SCHED_FIFO and the log off the loop's thread,
// and tripped the watchdog in a test about something else (an e-stop). Every link fault scheduled here
// lasts longer than 0.3 s, so each trip a test expects still comes, and the rig's own 0.5 s watchdog
// stays the longer one.
const std::string kWatchdog = " --watchdog 0.3";

// How close the settled tip can be held, from the rig's physics: its regulators set the pressure in
// steps of 0.06 bar, so while the trim cycles between two steps the settled tip (a median of 10 samples
// over the last 0.5 s) can sit anywhere within half a step's tip shift of the goal (about 3.9 mm on this
// finger at 51 kPa: the rig's own model, eb-forward, a step either side of the commanded pressure),
// plus three standard deviations of that median under the markers' 0.35 mm noise per axis.
double settled_tip_bound(double commanded) {
  json a = json::parse(slurp(kSrc + "/assets/actuators/agilus_finger_1.json"));
  const auto tip_at = [&](double p) {
    json in = {{"segments", a["segments"]}};
    in["segments"][0]["pressure"] = p;
    const std::string file = tmp("ebf.json"), out = tmp("ebf.out");
    std::ofstream(file) << in.dump();
    EXPECT_EQ(std::system((kExe + " eb-forward " + file + " > " + out).c_str()), 0);
    const json t = json::parse(slurp(out))["tip"]["point"];
    return std::vector<double>{t[0], t[1], t[2]};
  };
  const std::vector<double> lo = tip_at(commanded - 3000.0), hi = tip_at(commanded + 3000.0);
  const double half_step = 0.5 * std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  const double median_noise = 1.2533 * 0.35e-3 * std::sqrt(3.0) / std::sqrt(10.0);  // the median's standard deviation
  return half_step + 3.0 * median_noise;
}

}  // namespace

TEST(BridgeProcesses, TheClosedLoopBringsTheFingerToItsShapeAndLogsEveryPacket) {
  Rig rig("--robot finger", 5);
  BridgeRun r = bridge(rig, "--scene " + kFinger + " --duration 4" + kWatchdog);
  ASSERT_EQ(r.code, 0) << r.err;
  const json& s = r.summary;
  EXPECT_LT(s["final_tip_error"].get<double>(), settled_tip_bound(s["commanded"][0])) << s.dump();
  EXPECT_LT(s["final_shape_error"].get<double>(), 2e-3);
  EXPECT_EQ(s["watchdog_trips"], 0) << event_text(r);
  EXPECT_EQ(s["mode"], "run");
  EXPECT_GT(s["sent"].get<int>(), 3500);  // 1 kHz for 4 s
  EXPECT_GT(s["received"].get<int>(), 3500);
  // the log holds exactly the packets sent and received
  EXPECT_EQ(s["logged_sent"], s["sent"]);
  EXPECT_EQ(s["logged_received"], s["received"]);
  EXPECT_EQ(lines(r, "tx").size(), s["sent"].get<std::size_t>());
  EXPECT_EQ(lines(r, "rx").size(), s["received"].get<std::size_t>());
  expect_commands_safe(r, 150000.0, 1e5);
  double max = 0;
  for (const json& tx : lines(r, "tx")) max = std::max(max, tx["packet"]["pressures"][0].get<double>());
  EXPECT_EQ(s["max_command"][0].get<double>(), max);
  const json rs = rig.summary();
  EXPECT_EQ(rs["received"], s["sent"]);  // loopback loses nothing
}

TEST(BridgeProcesses, UnderLossDelayAndSilenceTheLimitsHoldTheWatchdogTripsAndOnlyARearmRecovers) {
  Rig rig("--robot finger --faults drop=0.2,delay=0.03,jitter=0.01,silence=2.0@2.5", 7.5);
  BridgeRun r = bridge(rig, "--scene " + kFinger + " --duration 6.5 --actions arm@0.05,run@0.1,arm@5.2,run@5.3" + kWatchdog);
  ASSERT_EQ(r.code, 0) << r.err;
  expect_commands_safe(r, 150000.0, 1e5);
  EXPECT_EQ(r.summary["watchdog_trips"], 1) << r.summary.dump();
  // the trip comes past the 0.3 s period after the last accepted telemetry
  double last_rx = 0, trip = -1, rearm = -1;
  for (const json& l : r.log) {
    if (l.value("verdict", "") == "accepted" && trip < 0) last_rx = l["t"];
    if (l.contains("event") && l["event"].get<std::string>().rfind("watchdog:", 0) == 0) trip = l["t"];
    if (l.contains("event") && l["event"] == "arm: hold -> armed") rearm = l["t"];
  }
  ASSERT_GT(trip, 0);
  EXPECT_GT(trip - last_rx, 0.3);
  // and in the first period past it: the command before the trip's was sent with the link still live.
  // (Said on the console's own periods, not in wall-clock milliseconds, which a loaded machine stretches.)
  double before_trip = -1;
  for (const json& tx : lines(r, "tx"))
    if (tx["t"].get<double>() < trip) before_trip = tx["t"];
  EXPECT_LE(before_trip - last_rx, 0.3 + 1e-9) << "trip " << trip << ", last telemetry " << last_rx;
  ASSERT_GT(rearm, trip);
  for (const json& tx : lines(r, "tx")) {
    const double t = tx["t"];
    if (t > trip && t < rearm) {
      ASSERT_EQ(tx["packet"]["mode"], "hold") << tx.dump();
    }
  }
  bool ran_again = false;
  for (const json& e : events(r)) ran_again = ran_again || (e["t"].get<double>() > rearm && e["event"] == "run: armed -> run");
  EXPECT_TRUE(ran_again);
  EXPECT_EQ(r.summary["mode"], "run");
}

TEST(BridgeProcesses, DuplicatedReorderedAndCorruptTelemetryIsCountedAndDropped) {
  Rig rig("--robot finger2 --faults duplicate=0.05,reorder=0.05,corrupt=0.02", 3.5);
  BridgeRun r = bridge(rig, "--scene " + kSrc + "/assets/scenes/finger_two.json --duration 2.5" + kWatchdog);
  ASSERT_EQ(r.code, 0) << r.err;
  const json& s = r.summary;
  EXPECT_GT(s["duplicate"].get<int>(), 0) << s.dump();
  EXPECT_GT(s["out_of_order"].get<int>(), 0);
  EXPECT_GT(s["malformed"].get<int>(), 0);
  // every datagram has one verdict; a corrupted byte can also leave a well-formed packet with a wrong seq
  // (a jump) or value (implausible), so those count too
  EXPECT_EQ(s["accepted"].get<int>() + s["duplicate"].get<int>() + s["out_of_order"].get<int>() + s["stale"].get<int>() + s["malformed"].get<int>() +
                s["jumps"].get<int>() + s["implausible"].get<int>(),
            s["received"].get<int>()) << s.dump();
  EXPECT_EQ(s["foreign"], 0);
  EXPECT_EQ(s["watchdog_trips"], 0) << event_text(r);
  expect_commands_safe(r, 150000.0, 1e5);
}

TEST(BridgeProcesses, TheF64CodecRunsTheSameLoop) {
  Rig rig("--robot finger", 4);
  BridgeRun r = bridge(rig, "--scene " + kFinger + " --duration 3 --codec f64" + kWatchdog, false);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(r.summary["accepted"].get<int>(), 2500);
  EXPECT_EQ(r.summary["malformed"], 0);
  EXPECT_LT(r.summary["final_tip_error"].get<double>(), settled_tip_bound(r.summary["commanded"][0])) << r.summary.dump();
}

TEST(BridgeProcesses, AnEstopVentsWithinOnePeriodAndStaysVentedUntilReset) {
  Rig rig("--robot finger", 4);
  BridgeRun r = bridge(rig, "--scene " + kFinger + " --duration 3 --actions arm@0.05,run@0.1,estop@1.5,arm@1.8,run@1.9,reset@2.3,arm@2.5" + kWatchdog);
  ASSERT_EQ(r.code, 0) << r.err;
  double estop = -1, reset = -1;
  for (const json& e : events(r)) {
    if (e["event"] == "estop: run -> estop") estop = e["t"];
    if (e["event"] == "reset: estop -> idle") reset = e["t"];
  }
  ASSERT_GT(estop, 0) << event_text(r);
  ASSERT_GT(reset, estop) << event_text(r);
  bool first = true;
  for (const json& tx : lines(r, "tx")) {
    const double t = tx["t"];
    if (t < estop || t >= reset) continue;
    if (first) {
      EXPECT_LE(t - estop, 1e-3 + 1e-9);  // the very next command, in the same period
    }
    first = false;
    ASSERT_EQ(tx["packet"]["mode"], "estop");
    ASSERT_EQ(tx["packet"]["pressures"][0], 0.0);
  }
  bool refused = false;
  for (const json& e : events(r)) refused = refused || e["event"].get<std::string>().rfind("arm: the e-stop is latched", 0) == 0;
  EXPECT_TRUE(refused);
  // the rig vented: its measured pressure 0.2 s after the e-stop is below 1 % of what it was
  double before = 0, after = -1;
  for (const json& rx : lines(r, "rx")) {
    if (!rx.contains("packet")) continue;
    const double t = rx["t"], p = rx["packet"]["pressures"][0];
    if (t < estop) before = p;
    if (t > estop + 0.2 && after < 0) after = p;
  }
  EXPECT_GT(before, 20000.0);
  EXPECT_LT(after, 0.01 * before);
  EXPECT_EQ(r.summary["mode"], "armed");  // re-armed after the reset, never restarted by it
}

namespace {

struct Udp {
  int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  explicit Udp(const std::string& address) {
    const std::size_t c = address.rfind(':');
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<unsigned short>(std::stoi(address.substr(c + 1))));
    inet_pton(AF_INET, address.substr(0, c).c_str(), &to.sin_addr);
  }
  ~Udp() { close(fd); }
  void send(const std::string& b) { sendto(fd, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to); }
  std::string receive(int ms) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, ms) <= 0) return "";
    char buf[2048];
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, n) : "";
  }
};

std::string doubles(std::initializer_list<double> v) {
  std::string out;
  for (double x : v) out.append(reinterpret_cast<const char*>(&x), 8);
  return out;
}

}  // namespace

TEST(BridgeProcesses, TheRigCountsAndDropsMalformedPacketsAndKeepsAnswering) {
  Rig rig("--robot finger", 1.5);
  Udp u(rig.address);
  const std::string valid = R"({"type":"command","seq":1,"t":0,"mode":"idle","pressures":[0]})";
  u.send(valid.substr(0, 30));                                          // truncated JSON
  u.send(std::string(2000, '{'));                                       // oversized
  u.send(doubles({1346917204.0, 2, 1, 1, 0, 0, 1, 0}));                 // f64, wrong version
  u.send(doubles({1346917204.0, 1, 1, 1, 0, 0, 3, 0}));                 // f64, says 3 channels, has 1
  std::string corrupt = valid;
  corrupt[20] = '\xff';
  u.send(corrupt);                                                      // corrupted byte
  u.send(std::string("\0\0\0", 3));                                     // tiny binary
  EXPECT_EQ(u.receive(300), "");                                        // none of them answered
  u.send(valid);
  const json t = json::parse(u.receive(1000));
  EXPECT_EQ(t["type"], "telemetry");
  EXPECT_EQ(t["ack"], 1);
  const json s = rig.summary();
  EXPECT_EQ(s["malformed"], 6) << s.dump();
  EXPECT_EQ(s["accepted"], 1);
}

TEST(BridgeProcesses, BadOptionsExitTwoWithOneLine) {
  Rig rig("--robot finger", 2);
  for (const std::string& opt : {std::string("--scene ") + kFinger + " --codec xml", std::string("--scene ") + kFinger + " --actions fly@1",
                                 std::string("--scene /nonexistent.json"), std::string("--scene ") + kFinger + " --duration -1",
                                 std::string("--scene ") + kSrc + "/assets/scenes/one_obstacle.json --rate 0",
                                 std::string("--scene ") + kFinger + " --rate 5", std::string("--scene ") + kFinger + " --duration 1 --duration 2",
                                 std::string("--scene ") + kFinger + " --duration 0x10"}) {
    BridgeRun r = bridge(rig, opt, false);
    EXPECT_EQ(r.code, 2) << opt;
    if (r.code != 2) continue;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("phstudio bridge: ", 0), 0u) << r.err;
  }
  for (const std::string rig_address : {"127.0.0.1:0", "0.0.0.0:5005", "127.0.0.1: 5", "127.0.0.1:+5"}) {
    const int status = std::system((kExe + " bridge --rig '" + rig_address + "' --scene " + kFinger + " > /dev/null 2> " + tmp("b.err")).c_str());
    EXPECT_EQ(WEXITSTATUS(status), 2) << rig_address;
  }
  for (const std::string opt : {"--robot arm", "--faults drop=2", "--faults silence=2", "--bind 1.2.3:4", "--stiffness 0", "--seed 1.5", "--faults drop=0.1,drop=0.2", "--duration 0x10"}) {
    const int status = std::system((kExe + " rig-sim " + opt + " > /dev/null 2> " + tmp("rig.err")).c_str());
    EXPECT_EQ(WEXITSTATUS(status), 2) << opt;
    const std::string e = slurp(tmp("rig.err"));
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
  }
}

// The studio's Bridge panel (headless, EGL): a script connects, arms, runs and e-stops through the same
// calls as the panel's buttons and F9; the session's log then replays in a second studio.
TEST(BridgeProcesses, TheStudioConsoleDrivesTheRigEstopsItAndReplaysItsLog) {
  Rig rig("--robot finger", 600);  // ended with the test: the studio's 135 headless frames may take long on a loaded machine
  const std::string log = tmp("studio.log"), script = tmp("studio_script.json"), state = tmp("studio_state.json");
  {
    std::ofstream f(script);
    f << json::array({{{"action", "bridge"}, {"request", "connect"}, {"rig", rig.address}, {"log", log}, {"watchdog", 0.3}},  // as kWatchdog
                      {{"action", "frames"}, {"count", 20}},
                      {{"action", "bridge"}, {"request", "arm"}},
                      {{"action", "frames"}, {"count", 5}},
                      {{"action", "bridge"}, {"request", "run"}},
                      {{"action", "frames"}, {"count", 100}},
                      {{"action", "bridge"}, {"request", "estop"}},
                      {{"action", "frames"}, {"count", 10}},
                      {{"action", "bridge"}, {"request", "run"}},
                      {{"action", "frames"}, {"count", 10}}})
             .dump();
  }
  const std::string base = "env -u DISPLAY " + kExe + " " + kSrc + "/assets/scenes/finger_one.json --size 640x400 --script ";
  ASSERT_EQ(std::system((base + script + " --dump-state " + state + " > /dev/null").c_str()), 0);
  const json b = json::parse(slurp(state))["bridge"];
  EXPECT_EQ(b["mode"], "estop") << b.dump();
  EXPECT_GT(b["accepted"].get<int>(), 100);
  EXPECT_EQ(b["commanded"][0], 0.0);
  std::vector<std::string> ev = b["events"];
  EXPECT_NE(std::find(ev.begin(), ev.end(), "estop: run -> estop"), ev.end()) << b.dump();
  EXPECT_NE(std::find(ev.begin(), ev.end(), "run: the e-stop is latched (reset first)"), ev.end());
  // in the log: from the e-stop on, every command is estop with zero pressure
  std::ifstream f(log);
  double estop = -1;
  int after = 0;
  for (std::string line; std::getline(f, line);) {
    const json l = json::parse(line);
    if (l.value("event", "") == "estop: run -> estop") estop = l["t"];
    if (estop >= 0 && l.value("dir", "") == "tx") {
      ++after;
      ASSERT_EQ(l["packet"]["mode"], "estop");
      ASSERT_EQ(l["packet"]["pressures"][0], 0.0);
    }
  }
  EXPECT_GT(after, 5);
  // replay: the recording drives the view only
  {
    std::ofstream g(script);
    g << json::array({{{"action", "bridge"}, {"request", "replay"}, {"file", log}}, {{"action", "frames"}, {"count", 3}}}).dump();
  }
  ASSERT_EQ(std::system((base + script + " --dump-state " + state + " > /dev/null").c_str()), 0);
  const json r = json::parse(slurp(state))["bridge"];
  EXPECT_EQ(r["connected"], false);
  EXPECT_GT(r["replay"]["received"].get<int>(), 100) << r.dump();
  EXPECT_GT(r["replay"]["duration"].get<double>(), 0.5);
}

// Found in review: a second console session on the same rig must not run blind while the rig still
// takes the first one's commands; it arms once the rig has made it the controller.
TEST(BridgeProcesses, ASecondSessionOnTheSameRigArmsOnlyOnceTheRigTakesItsCommands) {
  Rig rig("--robot finger", 5.5);
  BridgeRun first = bridge(rig, "--scene " + kFinger + " --duration 1" + kWatchdog, false);
  ASSERT_EQ(first.code, 0) << first.err;
  BridgeRun second = bridge(rig, "--scene " + kFinger + " --duration 3 --actions arm@0.05,run@1.0" + kWatchdog);  // arm retried until run is due
  ASSERT_EQ(second.code, 0) << second.err;
  double armed = -1;
  for (const json& e : events(second))
    if (e["event"] == "arm: idle -> armed") armed = e["t"];
  ASSERT_GT(armed, 0);
  // arming (retried every period from 0.05 s) waited until the rig made this console its controller
  // (once its controller watchdog, 0.5 s after the first session's last command, had passed): until
  // then the rig answered without acknowledging, and the first acknowledgement comes before the arm
  double first_ack = -1;
  int unacknowledged = 0;
  for (const json& rx : lines(second, "rx")) {
    if (!rx.contains("packet")) continue;
    if (rx["packet"]["ack"].get<long>() == 0 && first_ack < 0) ++unacknowledged;
    if (rx["packet"]["ack"].get<long>() > 0 && first_ack < 0) first_ack = rx["t"];
  }
  ASSERT_GT(first_ack, 0);
  EXPECT_GT(unacknowledged, 50) << "the rig took the second console's commands at once";  // it had to wait
  EXPECT_GE(armed, first_ack);  // the arm, due at 0.05 s, was refused (silently retried) until then
  EXPECT_EQ(second.summary["mode"], "run") << second.summary.dump() << event_text(second);
  EXPECT_LT(second.summary["max_command"][0].get<double>(), 1.2 * second.summary["commanded"][0].get<double>()) << second.summary.dump();
  EXPECT_LT(second.summary["final_tip_error"].get<double>(), settled_tip_bound(second.summary["commanded"][0]));
  EXPECT_EQ(rig.summary()["sessions"], 2);
}

// The rig's fault schedule and --duration count from the first session's first command, not from the
// rig's start: a console that starts late (here 1.2 s, as a loaded machine may make it) meets the silence
// at the time it was scheduled, and the rig is still there for the whole session.
TEST(BridgeProcesses, TheRigsScheduleCountsFromTheFirstSessionNotFromItsStart) {
  Rig rig("--robot finger --faults silence=0.4@0.5", 5);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  BridgeRun r = bridge(rig, "--scene " + kFinger + " --duration 4.5");
  ASSERT_EQ(r.code, 0) << r.err;
  double prev = -1, gap = 0, gap_from = -1, last = -1;
  for (const json& rx : lines(r, "rx")) {
    const double t = rx["t"];
    if (prev >= 0 && t - prev > gap) gap = t - prev, gap_from = prev;
    prev = last = t;
  }
  // the one silence: 0.4 s from 0.5 s into the session (which starts with the console's first command)
  // (bounds loose enough for a console stalled by a loaded machine; counted from the rig's start, the
  // silence would have ended before the console began, and the rig stopped before the console's 3.8 s;
  // a console that took up to 3.8 s to start, on a loaded machine, still finds the rig)
  EXPECT_GT(gap, 0.3) << "no silence in the session";
  EXPECT_LT(gap, 0.6);
  EXPECT_GT(gap_from, 0.4);
  EXPECT_LT(gap_from, 0.7);
  EXPECT_GT(last, 4.4);  // 5.6 s and more after the rig started, within the session's 5 s
  EXPECT_GT(rig.summary()["silenced"].get<int>(), 300);
}

// A blackout both ways for longer than the rig's watchdog: the rig vents itself and stays vented when
// the link comes back; the console, in its watchdog hold, vents on the rig's report, and runs again
// only after a new arm, from zero.
TEST(BridgeProcesses, AfterABlackoutTheRigStaysVentedUntilTheConsoleRearms) {
  Rig rig("--robot finger --faults blackout=0.8@1.2", 5);
  BridgeRun r = bridge(rig, "--scene " + kFinger + " --duration 4 --actions arm@0.05,run@0.1,arm@2.6,run@3.0" + kWatchdog);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.summary["watchdog_trips"], 1) << r.summary.dump();
  EXPECT_EQ(r.summary["rig_fault_trips"], 1);
  double last_run = -1;
  for (const json& e : events(r))
    if (e["event"] == "run: armed -> run") last_run = e["t"];
  ASSERT_GT(last_run, 2.95);
  // between the link's return and the last run, the rig's pressure stays vented
  for (const json& rx : lines(r, "rx")) {
    if (!rx.contains("packet")) continue;
    const double t = rx["t"];
    if (t > 2.2 && t < last_run) {
      ASSERT_LT(rx["packet"]["pressures"][0].get<double>(), 3000.0) << rx.dump();
    }
  }
  EXPECT_EQ(r.summary["mode"], "run");
  expect_commands_safe(r, 150000.0, 1e5);
}

// A second console while the first one controls the rig: answered (it may watch), never acknowledged,
// so it never arms and never commands anything but zero.
TEST(BridgeProcesses, AWatchingConsoleNeverArms) {
  Rig rig("--robot finger", 4.5);
  const std::string first_out = tmp("first.out"), first_log = tmp("first.log");
  std::remove(first_log.c_str());
  ASSERT_EQ(std::system((kExe + " bridge --rig " + rig.address + " --scene " + kFinger + " --duration 3.5" + kWatchdog + " --log " + first_log + " > " + first_out + " 2>&1 &").c_str()), 0);
  // the watcher comes once the rig has made the first console its controller (its telemetry acknowledges
  // the first console's commands), however long the first took to start on a loaded machine
  bool controlling = false;
  for (int i = 0; i < 400 && !controlling; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::ifstream f(first_log);
    for (std::string line; std::getline(f, line) && !controlling;) {
      const json l = json::parse(line, nullptr, false);  // the last line may be half written
      controlling = !l.is_discarded() && l.value("dir", "") == "rx" && l.contains("packet") && l["packet"]["ack"].get<long>() > 0;
    }
  }
  ASSERT_TRUE(controlling) << slurp(first_out);
  BridgeRun watcher = bridge(rig, "--scene " + kFinger + " --duration 2 --actions arm@0.05,run@1.9" + kWatchdog);
  ASSERT_EQ(watcher.code, 0) << watcher.err;
  EXPECT_EQ(watcher.summary["mode"], "idle") << watcher.summary.dump();
  EXPECT_EQ(watcher.summary["max_command"][0], 0.0);
  EXPECT_GT(watcher.summary["accepted"].get<int>(), 1000);  // it hears the rig
  for (int i = 0; i < 100 && slurp(first_out).find("final_tip_error") == std::string::npos; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const json first = json::parse(slurp(first_out));
  EXPECT_EQ(first["mode"], "run");
  EXPECT_LT(first["final_tip_error"].get<double>(), settled_tip_bound(first["commanded"][0])) << first.dump();  // the controller was not disturbed
}
