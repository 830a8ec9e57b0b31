// `phstudio rig-sim` and `phstudio bridge` (docs/bridge-protocol.md): the transport around core's
// protocol, safety logic, rig model and closed loop. Real UDP sockets, a real clock.
#include "app/bridge_main.hpp"


#include <algorithm>
#include <csignal>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "app/bridge_console.hpp"
#include "app/udp.hpp"
#include "core/bridge_control.hpp"
#include "core/bridge_protocol.hpp"
#include "core/bridge_safety.hpp"
#include "core/json_io.hpp"
#include "core/rig_model.hpp"
#include "core/rod_json.hpp"
#include "core/scene_json.hpp"
#include "core/validation.hpp"
#include "ui/studio_model.hpp"

namespace ph::studio {
namespace {

using namespace ph::bridge;
constexpr int kInvalid = 2, kFailed = 1;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }


std::string read_text(const std::string& path, bool& ok) {
  std::ifstream f(path, std::ios::binary);
  ok = static_cast<bool>(f) && !std::filesystem::is_directory(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string asset(const std::string& rel) {
  std::error_code ec;
  if (std::filesystem::exists("assets/" + rel, ec)) return "assets/" + rel;
  return std::string(PHSTUDIO_ASSET_DIR) + "/" + rel;
}

// Options as --name value pairs; every name must be in `known`, and given once.
struct Args {
  std::map<std::string, std::string> v;
  std::string error;
};
Args parse_args(const std::vector<std::string>& args, const std::vector<std::string>& known, const std::string& cmd) {
  Args a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& k = args[i];
    if (a.v.count(k.size() > 2 ? k.substr(2) : k)) {
      a.error = cmd + ": " + k + " is given twice";
      return a;
    }
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      a.error = cmd + ": unknown option '" + k + "' (phstudio " + cmd + " --help)";
      return a;
    }
    if (i + 1 == args.size()) {
      a.error = cmd + ": " + k + " needs a value";
      return a;
    }
    a.v[k.substr(2)] = args[++i];
  }
  return a;
}

// A decimal number (no hex, no inf or nan) within [lo, hi].
bool number(const std::string& s, double lo, double hi, double& out) {
  if (s.empty() || s.find_first_not_of("0123456789.eE+-") != std::string::npos) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && !*end && std::isfinite(out) && out >= lo && out <= hi;
}

std::optional<Codec> codec_of(const std::string& s) {
  if (s == "json") return Codec::json;
  if (s == "f64") return Codec::f64;
  return std::nullopt;
}

// ------------------------------------------------------------------ rig-sim ---------------------------

// --faults drop=0.2,delay=0.03,jitter=0.01,duplicate=0.05,reorder=0.05,corrupt=0.01,silence=2.0@5
struct Faults {
  double drop = 0, delay = 0, jitter = 0, duplicate = 0, reorder = 0, corrupt = 0, silence = 0, silence_at = 0;
  double blackout = 0, blackout_at = 0;  // both ways: commands ignored too
};

std::optional<Faults> parse_faults(const std::string& s, std::string& why) {
  Faults f;
  std::stringstream ss(s);
  std::string item;
  std::vector<std::string> seen;
  while (std::getline(ss, item, ',')) {
    const std::size_t eq = item.find('=');
    const std::string k = item.substr(0, eq), v = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (k.empty()) return why = "--faults: an empty entry in '" + s + "'", std::nullopt;
    if (std::find(seen.begin(), seen.end(), k) != seen.end()) return why = "--faults " + k + ": given twice", std::nullopt;
    seen.push_back(k);
    double x = 0;
    const auto prob = [&](double& out) {
      if (!number(v, 0, 1, x)) return why = "--faults " + k + ": must be a probability from 0 to 1, got '" + v + "'", false;
      out = x;
      return true;
    };
    const auto secs = [&](double& out, const std::string& text) {
      if (!number(text, 0, 3600, x)) return why = "--faults " + k + ": must be seconds from 0 to 3600, got '" + text + "'", false;
      out = x;
      return true;
    };
    bool ok = false;
    if (k == "drop") ok = prob(f.drop);
    else if (k == "duplicate") ok = prob(f.duplicate);
    else if (k == "reorder") ok = prob(f.reorder);
    else if (k == "corrupt") ok = prob(f.corrupt);
    else if (k == "delay") ok = secs(f.delay, v);
    else if (k == "jitter") ok = secs(f.jitter, v);
    else if (k == "silence" || k == "blackout") {
      const std::size_t at = v.find('@');
      double& d = k == "silence" ? f.silence : f.blackout;
      double& t = k == "silence" ? f.silence_at : f.blackout_at;
      ok = at != std::string::npos && secs(d, v.substr(0, at)) && secs(t, v.substr(at + 1));
      if (at == std::string::npos) why = "--faults " + k + ": must be DURATION@START (seconds), got '" + v + "'";
    } else {
      why = "--faults: unknown fault '" + k + "' (drop, delay, jitter, duplicate, reorder, corrupt, silence, blackout)";
    }
    if (!ok) return std::nullopt;
  }
  return f;
}

struct Outgoing {
  double at;
  std::string bytes;
  net::Address to;
};

}  // namespace

bool wants_help(const std::vector<std::string>& args) {
  return std::find(args.begin(), args.end(), "--help") != args.end() || std::find(args.begin(), args.end(), "-h") != args.end();
}

int rig_sim(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (wants_help(args)) {
    out << "phstudio rig-sim [--bind HOST:PORT] [--robot finger|finger2|cbha] [--faults LIST] [--seed N] [--stiffness F] [--duration S]\n"
           "  a simulated rig (docs/bridge-protocol.md): answers each command with telemetry, in the command's codec\n";
    return 0;
  }
  Args a = parse_args(args, {"--bind", "--robot", "--faults", "--seed", "--stiffness", "--duration"}, "rig-sim");
  if (!a.error.empty()) return err << "phstudio " << a.error << "\n", kInvalid;
  std::string why;
  const std::optional<net::Address> bind = net::parse_address(a.v.count("bind") ? a.v["bind"] : "127.0.0.1:5005", why);
  if (!bind) return err << "phstudio rig-sim: --bind " << why << "\n", kInvalid;
  const std::string robot = a.v.count("robot") ? a.v["robot"] : "finger";
  const std::map<std::string, std::string> presets = {{"finger", "agilus_finger_1"}, {"finger2", "agilus_finger_2"}, {"cbha", "cbha"}};
  if (!presets.count(robot)) return err << "phstudio rig-sim: --robot must be finger, finger2 or cbha, got '" << robot << "'\n", kInvalid;
  const std::string fault_list = a.v.count("faults") ? a.v["faults"] : "";
  if (!fault_list.empty() && fault_list.back() == ',') return err << "phstudio rig-sim: --faults: an empty entry in '" << fault_list << "'\n", kInvalid;
  std::optional<Faults> faults = parse_faults(fault_list, why);
  if (!faults) return err << "phstudio rig-sim: " << why << "\n", kInvalid;
  double seed = 1, stiffness = 1, duration = 0;
  if (a.v.count("seed") && (!number(a.v["seed"], 0, 1e15, seed) || seed != std::floor(seed))) return err << "phstudio rig-sim: --seed must be an integer from 0, got '" << a.v["seed"] << "'\n", kInvalid;
  if (a.v.count("stiffness") && !number(a.v["stiffness"], 0.2, 5, stiffness))
    return err << "phstudio rig-sim: --stiffness must be a factor from 0.2 to 5, got '" << a.v["stiffness"] << "'\n", kInvalid;
  if (a.v.count("duration") && !number(a.v["duration"], 0, 1e6, duration))
    return err << "phstudio rig-sim: --duration must be seconds from 0, got '" << a.v["duration"] << "'\n", kInvalid;

  bool ok = false;
  const std::string path = asset("actuators/" + presets.at(robot) + ".json");
  Result<Json> pj = parse_json_text(read_text(path, ok), path);
  if (!ok || !pj) return err << "phstudio rig-sim: cannot read " << path << "\n", kFailed;
  Result<std::vector<RodSegment>> segs = segments_from_json((*pj)["segments"]);
  if (!segs) return err << "phstudio rig-sim: " << path << ": " << segs.error().message() << "\n", kFailed;
  RigConfig rc;
  rc.segments = *segs;
  rc.stiffness_factor = stiffness;
  rc.seed = static_cast<std::uint64_t>(seed);
  net::UdpSocket sock;
  if (!sock.open(*bind, why)) return err << "phstudio rig-sim: " << why << "\n", kFailed;
  std::signal(SIGINT, on_signal), std::signal(SIGTERM, on_signal);
  OrderedJson hello;
  hello["listening"] = sock.local().text(), hello["robot"] = robot, hello["channels"] = rig_channels(rc), hello["limits"] = rig_limits(rc);
  out << hello.dump() << std::endl;  // the first line: where to send (port 0 picks one)

  std::string rt_why;
  const bool realtime = request_realtime(rt_why);  // a rig's target answers in real time
  RigState rig = rig_start(rc);
  std::mt19937_64 rng(rc.seed * 7919 + 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::deque<Outgoing> queue;  // telemetry waiting for its (delayed) send time
  std::optional<Outgoing> held;  // reorder: this one goes after the next
  long received = 0, malformed = 0, sent = 0, dropped = 0, silenced = 0, watched = 0, sessions = 0, blacked_out = 0;
  std::optional<net::Address> controller;  // the console whose commands the rig takes (one at a time)
  const double t0 = mono_s();
  // The fault schedule and --duration count from the first session's first command (the rig's own clock
  // until then), so a console that starts late under load meets the faults it was meant to meet.
  std::optional<double> session0;
  const auto session_time = [&](double t) { return session0 ? t - *session0 : -1.0; };  // no fault before it
  std::string bytes;
  net::Address from;
  while (!g_stop) {
    const double now = mono_s() - t0;
    if (duration > 0 && (session0 ? now - *session0 : now) >= duration) break;
    // the telemetry due now
    std::sort(queue.begin(), queue.end(), [](const Outgoing& x, const Outgoing& y) { return x.at < y.at; });
    while (!queue.empty() && queue.front().at <= now) {
      sock.send(queue.front().to, queue.front().bytes);
      ++sent;
      queue.pop_front();
    }
    const double wait = queue.empty() ? 1e-3 : std::clamp(queue.front().at - now, 0.0, 1e-3);
    if (!sock.receive(bytes, from, wait, kMaxDatagram + 1)) {
      rig_sample(rig, mono_s() - t0, rc);  // regulators, its watchdog
      continue;
    }
    ++received;
    const double t = mono_s() - t0;
    const double ts = session_time(t);
    if (ts >= faults->blackout_at && ts < faults->blackout_at + faults->blackout) {  // the link is cut both ways
      ++blacked_out;
      rig_sample(rig, t, rc);  // the rig goes on without commands: its regulators, its own watchdog
      continue;
    }
    const Codec codec = !bytes.empty() && bytes[0] == '{' ? Codec::json : Codec::f64;
    Result<Command> cmd = decode_command(bytes, codec);
    if (!cmd) {
      ++malformed;
      rig_sample(rig, t, rc);
      continue;
    }
    // One controlling console: another one's commands are answered (it may watch) but not taken, until
    // the controller has been silent for the rig's watchdog period; then the newcomer's session starts.
    const bool controller_active = controller && rig.last_command_time && t - *rig.last_command_time <= rc.watchdog;
    if (!controller || !(*controller == from)) {
      if (controller_active) {
        ++watched;
      } else {
        controller = from, ++sessions;
        if (!session0) session0 = t;
        rig_new_session(rig);
      }
    }
    if (*controller == from) rig_command(rig, *cmd, t, rc);
    Telemetry tel = rig_sample(rig, t, rc);
    if (!(*controller == from)) tel.ack = 0;  // a watcher: answered, never acknowledged
    Result<std::string> reply = encode(tel, codec);
    if (!reply) continue;
    if (ts >= faults->silence_at && ts < faults->silence_at + faults->silence) {
      ++silenced;
      continue;
    }
    if (u(rng) < faults->drop) {
      ++dropped;
      continue;
    }
    std::string b = *reply;
    if (u(rng) < faults->corrupt) b[static_cast<std::size_t>(u(rng) * b.size())] ^= static_cast<char>(1 + static_cast<int>(u(rng) * 255));
    Outgoing o{t + faults->delay + faults->jitter * (2 * u(rng) - 1), b, from};
    if (held) {  // the held one goes after this one
      queue.push_back(o);
      held->at = std::max(held->at, o.at + 1e-6);
      queue.push_back(*held);
      held.reset();
    } else if (u(rng) < faults->reorder) {
      held = o;
    } else {
      queue.push_back(o);
    }
    if (u(rng) < faults->duplicate) queue.push_back(Outgoing{o.at + 1e-4, o.bytes, from});
  }
  OrderedJson sum;
  sum["received"] = received, sum["malformed"] = malformed, sum["accepted"] = rig.accepted, sum["refused"] = rig.refused, sum["sent"] = sent,
  sum["dropped"] = dropped, sum["silenced"] = silenced, sum["blacked_out"] = blacked_out, sum["watched"] = watched, sum["sessions"] = sessions;
  sum["realtime"] = realtime;
  out << sum.dump() << std::endl;
  return 0;
}

// ------------------------------------------------------------------ bridge ----------------------------

namespace {

struct Action {
  Request request;
  double at;
};

std::optional<std::vector<Action>> parse_actions(const std::string& s, std::string& why) {
  std::vector<Action> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::size_t at = item.find('@');
    const std::string name = item.substr(0, at);
    double t = 0;
    std::optional<Request> r;
    for (Request q : {Request::arm, Request::run, Request::hold, Request::vent, Request::estop, Request::reset, Request::disarm})
      if (name == request_name(q)) r = q;
    if (!r) return why = "--actions: unknown request '" + name + "' (arm, run, hold, vent, estop, reset, disarm)", std::nullopt;
    if (at == std::string::npos || !number(item.substr(at + 1), 0, 1e6, t)) return why = "--actions: '" + item + "' must be REQUEST@SECONDS", std::nullopt;
    out.push_back({*r, t});
  }
  std::stable_sort(out.begin(), out.end(), [](const Action& x, const Action& y) { return x.at < y.at; });
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}


}  // namespace

int bridge(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (wants_help(args)) {
    out << "phstudio bridge --rig HOST:PORT --scene SCENE.json [--duration S] [--log FILE] [--codec json|f64] [--rate HZ]\n"
           "                [--slew PA_PER_S] [--watchdog S] [--on-watchdog hold|vent] [--actions arm@0.05,run@0.1,...]\n"
           "  the console's closed loop without a window (docs/bridge-protocol.md); a JSON summary at the end\n";
    return 0;
  }
  Args a = parse_args(args, {"--rig", "--scene", "--duration", "--log", "--codec", "--rate", "--slew", "--watchdog", "--on-watchdog", "--actions"}, "bridge");
  if (!a.error.empty()) return err << "phstudio " << a.error << "\n", kInvalid;
  std::string why;
  if (!a.v.count("rig")) return err << "phstudio bridge: --rig HOST:PORT is required\n", kInvalid;
  if (!a.v.count("scene")) return err << "phstudio bridge: --scene SCENE.json is required\n", kInvalid;
  const std::optional<net::Address> rig = net::parse_address(a.v["rig"], why);
  if (!rig) return err << "phstudio bridge: --rig " << why << "\n", kInvalid;
  if (ntohs(rig->sa.sin_port) == 0 || rig->sa.sin_addr.s_addr == 0 || rig->sa.sin_addr.s_addr == 0xFFFFFFFFu)
    return err << "phstudio bridge: --rig must name a host and a port from 1 (a rig's address), got '" << a.v["rig"] << "'\n", kInvalid;
  const std::optional<Codec> codec = codec_of(a.v.count("codec") ? a.v["codec"] : "json");
  if (!codec) return err << "phstudio bridge: --codec must be json or f64, got '" << a.v["codec"] << "'\n", kInvalid;
  double duration = 5, rate = 1000;
  SafetyConfig sc;
  sc.slew = 1e5;
  if (a.v.count("duration") && !number(a.v["duration"], 0.01, 1e6, duration)) return err << "phstudio bridge: --duration must be seconds from 0.01, got '" << a.v["duration"] << "'\n", kInvalid;
  if (a.v.count("rate") && !number(a.v["rate"], 1, 5000, rate)) return err << "phstudio bridge: --rate must be from 1 to 5000 Hz, got '" << a.v["rate"] << "'\n", kInvalid;
  if (a.v.count("slew") && !number(a.v["slew"], 1, 1e7, sc.slew)) return err << "phstudio bridge: --slew must be from 1 to 1e7 Pa/s, got '" << a.v["slew"] << "'\n", kInvalid;
  if (a.v.count("watchdog") && !number(a.v["watchdog"], 0.001, 10, sc.watchdog)) return err << "phstudio bridge: --watchdog must be from 0.001 to 10 s, got '" << a.v["watchdog"] << "'\n", kInvalid;
  if (1.0 / rate > 0.5 * sc.watchdog)
    return err << "phstudio bridge: --rate " << rate << " Hz: the period must be under half the watchdog period (" << sc.watchdog << " s)\n", kInvalid;
  if (a.v.count("on-watchdog")) {
    const std::string w = a.v["on-watchdog"];
    if (w != "hold" && w != "vent") return err << "phstudio bridge: --on-watchdog must be hold or vent, got '" << w << "'\n", kInvalid;
    sc.on_watchdog = w == "hold" ? WatchdogAction::hold : WatchdogAction::vent;
  }
  std::optional<std::vector<Action>> actions = parse_actions(a.v.count("actions") ? a.v["actions"] : "arm@0.05,run@0.1", why);
  if (!actions) return err << "phstudio bridge: " << why << "\n", kInvalid;
  // the scene: its arm's shape and actuator give the goal
  bool ok = false;
  const std::string scene_path = a.v["scene"];
  const std::string text = read_text(scene_path, ok);
  if (!ok) return err << "phstudio bridge: --scene: cannot read '" << scene_path << "'\n", kInvalid;
  Result<Json> sj = parse_json_text(text, "'" + scene_path + "'");
  if (!sj) return err << "phstudio bridge: " << sj.error().message() << "\n", kInvalid;
  Result<Scene> scene = scene_from_json(*sj);
  if (!scene) return err << "phstudio bridge: " << scene_path << ": " << scene.error().message() << "\n", kInvalid;
  if (!scene->actuator) return err << "phstudio bridge: " << scene_path << ": actuator: is required (the rig's chambers)\n", kInvalid;
  const ui::Studio studio = ui::make_studio(*scene);
  Result<ShapeGoal> goal = shape_goal(ui::rod_frame_control_points(studio, studio.derived), scene->actuator->segments);
  if (!goal) return err << "phstudio bridge: " << scene_path << ": " << goal.error().message() << "\n", kInvalid;
  const SafetyConfig limits = safety_for(goal->segments);
  sc.p_min = limits.p_min, sc.p_max = limits.p_max;
  if (auto e = check_config(sc)) return err << "phstudio bridge: " << e->message() << "\n", kInvalid;
  ConsoleOptions opts{*rig, *codec, sc, *goal, a.v.count("log") ? a.v["log"] : ""};
  ConsoleLoop loop;
  if (!loop.open(opts, why)) return err << "phstudio bridge: " << why << "\n", why.rfind("cannot write", 0) == 0 ? kInvalid : kFailed;
  std::signal(SIGINT, on_signal), std::signal(SIGTERM, on_signal);
  std::vector<double> periods;
  std::size_t next_action = 0;
  std::string rt_why;
  loop.event(0.0, request_realtime(rt_why) ? "real-time priority: SCHED_FIFO 20" : "no real-time priority (" + rt_why + "): the loop may miss periods on a loaded machine");
  const double t0 = mono_s(), period = 1.0 / rate;
  double prev_start = t0, last_sample = -1;
  std::vector<ShapeError> settled;
  for (long k = 0; !g_stop; ++k) {
    const double start = mono_s();
    if (k > 0) periods.push_back(start - prev_start);
    prev_start = start;
    const double now = start - t0;
    if (now >= duration) break;
    // the operator's timeline: a refused request is retried every period until the next one is due
    while (next_action < actions->size() && (*actions)[next_action].at <= now) {
      const bool later_due = next_action + 1 < actions->size() && (*actions)[next_action + 1].at <= now;
      const Transition tr = request(loop.state(), (*actions)[next_action].request, now, sc);
      if (tr.refused && !later_due) break;  // again next period (not logged until given up or taken)
      loop.apply((*actions)[next_action].request, now);
      ++next_action;
    }
    loop.step(now);
    // the settled shape: sampled every 50 ms over the last 0.5 s (the median takes out marker noise
    // and the trim's cycling between two regulator steps)
    if (now >= duration - 0.5 && now - last_sample >= 0.05 && loop.last()) {
      last_sample = now;
      if (Result<MeasuredShape> m = measured_shape(loop.last()->markers, *goal)) settled.push_back(m->error);
    }
    sleep_until(t0 + (k + 1) * period);
  }
  const ConsoleState& con = loop.state();
  const std::optional<Telemetry>& last = loop.last();
  // the measured shape at the end, against the model's
  OrderedJson sum;
  sum["sent"] = loop.sent, sum["received"] = loop.received, sum["logged_sent"] = loop.log().tx, sum["logged_received"] = loop.log().rx;
  sum["accepted"] = con.counters.accepted, sum["duplicate"] = con.counters.duplicate, sum["out_of_order"] = con.counters.out_of_order,
  sum["stale"] = con.counters.stale, sum["malformed"] = con.counters.malformed, sum["foreign"] = loop.foreign;
  sum["max_command"] = loop.max_command;
  sum["jumps"] = con.counters.jumps, sum["implausible"] = con.counters.implausible, sum["resyncs"] = con.counters.resyncs;
  sum["watchdog_trips"] = con.counters.watchdog_trips, sum["rig_fault_trips"] = con.counters.rig_fault_trips, sum["clamps"] = con.counters.clamps;
  sum["refused_before_sending"] = loop.refused_outgoing, sum["send_failures"] = loop.send_failures;
  sum["mode"] = mode_name(con.mode);
  sum["feedforward"] = goal->feedforward;
  sum["commanded"] = con.commanded;
  sum["model_error"] = {{"mean", goal->model_error.mean}, {"max", goal->model_error.max}, {"tip", goal->model_error.tip}};
  Result<MeasuredShape> m = last ? measured_shape(last->markers, *goal) : Result<MeasuredShape>(Error{"telemetry", "", "none accepted"});
  if (!settled.empty()) {
    const auto median = [&](double ShapeError::*f) {
      std::vector<double> v;
      for (const ShapeError& e : settled) v.push_back(e.*f);
      return percentile(v, 0.5);
    };
    sum["final_shape_error"] = median(&ShapeError::mean), sum["final_max_error"] = median(&ShapeError::max), sum["final_tip_error"] = median(&ShapeError::tip);
    sum["final_samples"] = settled.size();
  } else if (m) {
    sum["final_shape_error"] = m->error.mean, sum["final_max_error"] = m->error.max, sum["final_tip_error"] = m->error.tip;
  } else {
    sum["final_shape_error"] = nullptr, sum["final_max_error"] = nullptr, sum["final_tip_error"] = nullptr;
    sum["final_shape_note"] = m.error().message();
  }
  std::vector<double> jitter;
  for (double p : periods) jitter.push_back(std::abs(p - period));
  sum["period_us"] = {{"p50", 1e6 * percentile(periods, 0.5)}, {"p99", 1e6 * percentile(periods, 0.99)}, {"max", 1e6 * percentile(periods, 1.0)}};
  sum["jitter_us"] = {{"p50", 1e6 * percentile(jitter, 0.5)}, {"p99", 1e6 * percentile(jitter, 0.99)}};
  loop.event(mono_s() - t0, "stop");
  out << dump_pretty(sum) << "\n";
  return 0;
}

}  // namespace ph::studio
