#include "app/cli.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <atomic>
#include <sstream>
#include <thread>

#include "core/gl_json.hpp"
#include "core/grasp_envelope.hpp"
#include "core/grasp_json.hpp"
#include "core/ikm_json.hpp"
#include "core/rod_json.hpp"
#include "core/scene_json.hpp"
#include "ui/grasp_model.hpp"

namespace ph::cli {
namespace {

constexpr int kOk = 0, kInternal = 1, kInvalid = 2;

struct Subcommand {
  const char* name;
  const char* summary;
  const char* usage;
  int (*run)(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err);
};

// One line on stderr, whatever the message holds: control characters are escaped and the line is cut.
int invalid(std::ostream& err, const std::string& message) {
  std::string line;
  for (unsigned char c : message) {
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      line += buf;
    } else {
      line += static_cast<char>(c);
    }
    if (line.size() > 400) {
      line += "...";
      break;
    }
  }
  err << "phstudio: " << line << "\n";
  return kInvalid;
}

constexpr std::size_t kMaxInput = 64u << 20;  // 64 MiB: far beyond any scene, and /dev/zero ends

// Reads at most kMaxInput bytes; false with a reason on a read error or a larger input.
bool read_all(std::istream& in, std::string& text, std::string& why) {
  char buf[1 << 16];
  try {
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
      text.append(buf, static_cast<std::size_t>(in.gcount()));
      if (text.size() > kMaxInput) {
        why = "is larger than 64 MiB";
        return false;
      }
      if (in.eof()) break;
    }
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (in.bad() || !why.empty()) {
    if (why.empty()) why = "cannot be read";
    return false;
  }
  return true;
}

// Reads the JSON input: the file named by the only positional argument, or standard input.
bool read_input(const std::vector<std::string>& args, std::istream& in, Json& j, std::ostream& err, int& code) {
  if (args.size() > 1) {
    code = invalid(err, "too many arguments (expected at most one input file)");
    return false;
  }
  std::string text, why, source = "standard input";
  bool ok;
  if (args.size() == 1) {
    source = "'" + args[0] + "'";
    std::error_code ec;
    if (std::filesystem::is_directory(args[0], ec)) {
      code = invalid(err, "cannot read input file " + source + ": it is a directory");
      return false;
    }
    std::ifstream f(args[0], std::ios::binary);
    if (!f) {
      code = invalid(err, "cannot read input file " + source);
      return false;
    }
    ok = read_all(f, text, why);
  } else {
    ok = read_all(in, text, why);
  }
  if (!ok) {
    code = invalid(err, "the input in " + source + " " + why);
    return false;
  }
  Result<Json> parsed = parse_json_text(text, source);
  if (!parsed) {
    code = invalid(err, parsed.error().message());
    return false;
  }
  j = std::move(parsed).value();
  return true;
}

int emit(const OrderedJson& j, std::ostream& out, std::ostream& err) {
  if (!ph::all_finite(j)) {
    err << "phstudio: internal error: the result holds a non-finite number; nothing written\n";
    return kInternal;
  }
  out << ph::dump_pretty(j) << "\n";
  out.flush();
  if (!out) {
    err << "phstudio: cannot write the output (standard output is closed or full)\n";
    return kInternal;
  }
  return kOk;
}

// Every command is: read JSON, turn it into a request (or a refusal), compute (or refuse), write JSON.
template <class Request, class Parse, class Answer>
int json_command(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err,
                 Parse parse, Answer answer) {
  Json j;
  int code = kOk;
  if (!read_input(args, in, j, err, code)) return code;
  Result<Request> request = parse(j);
  if (!request) return invalid(err, request.error().message());
  Result<OrderedJson> result = answer(*request);
  if (!result) return invalid(err, result.error().message());
  return emit(*result, out, err);
}

int run_ikm(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  return json_command<IkmProblem>(args, in, out, err, ikm_problem_from_json, [](const IkmProblem& p) -> Result<OrderedJson> {
    Result<IkmSolution> sol = solve_ikm(p);
    if (!sol) return sol.error();
    return ikm_solution_to_json(*sol, p.energy);
  });
}

int run_gl_polygon(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  return json_command<GlPolygonRequest>(args, in, out, err, gl_polygon_request_from_json,
                                        [](const GlPolygonRequest& r) -> Result<OrderedJson> { return gl_polygon_to_json(r); });
}

int run_gl_inverse(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  return json_command<GlInverseRequest>(args, in, out, err, gl_inverse_request_from_json,
                                        [](const GlInverseRequest& r) -> Result<OrderedJson> {
                                          Result<GlInverse> g = gl_inverse(r.polygon, r.options);
                                          if (!g) return g.error();
                                          return gl_inverse_to_json(*g);
                                        });
}

// One JSON object per line: the streaming form of the planner's trace.
bool emit_line(const OrderedJson& j, std::ostream& out, std::ostream& err, int& code) {
  if (!ph::all_finite(j)) {
    err << "phstudio: internal error: the result holds a non-finite number; stopped\n";
    code = kInternal;
    return false;
  }
  out << j.dump() << "\n";
  if (!out) {
    err << "phstudio: cannot write the output (standard output is closed or full)\n";
    code = kInternal;
    return false;
  }
  return true;
}

int run_plan(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  std::vector<std::string> files;
  std::optional<int> steps;
  std::optional<PlannerMode> mode;
  bool csv = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--format") {
      if (i + 1 == args.size()) return invalid(err, "--format: needs jsonl or csv");
      const std::string& v = args[++i];
      if (v != "jsonl" && v != "csv") return invalid(err, "--format: must be jsonl or csv, got '" + v + "'");
      csv = v == "csv";
    } else if (args[i] == "--mode") {
      if (i + 1 == args.size()) return invalid(err, "--mode: needs guided or thesis");
      const std::string& v = args[++i];
      if (v != "guided" && v != "thesis") return invalid(err, "--mode: must be guided or thesis, got '" + v + "'");
      mode = v == "thesis" ? PlannerMode::thesis : PlannerMode::guided;
    } else if (args[i] == "--steps") {
      if (i + 1 == args.size()) return invalid(err, "--steps: needs a number of steps");
      const std::string& v = args[++i];
      char* end = nullptr;
      errno = 0;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || errno != 0 || n < 1 || n > 1000000)
        return invalid(err, "--steps: must be an integer from 1 to 1000000, got '" + v + "'");
      steps = static_cast<int>(n);
    } else if (args[i].size() > 1 && args[i][0] == '-') {
      return invalid(err, "unknown option '" + args[i] + "' (phstudio plan --help)");
    } else {
      files.push_back(args[i]);
    }
  }
  Json j;
  int code = kOk;
  if (!read_input(files, in, j, err, code)) return code;
  Result<Scene> parsed = scene_from_json(j);
  if (!parsed) return invalid(err, parsed.error().message());
  Scene sc = *parsed;
  if (mode) sc.planner.mode = *mode;
  const Scene* scene = &sc;
  const int max_steps = steps.value_or(scene->planner.max_steps);
  PlannerState state = initial_state(*scene);
  PlanStep last;
  std::chrono::steady_clock::duration planning{};  // the steps alone, not the output
  do {
    const auto start = std::chrono::steady_clock::now();
    last = plan_step(*scene, state);
    planning += std::chrono::steady_clock::now() - start;
    if (csv) {  // the same fields, flattened, with their units in the header (core/scene_json.hpp)
      if (state.step == 1) out << plan_csv_header();
      if (!ph::all_finite(plan_step_to_json(last))) {
        err << "phstudio: internal error: the result holds a non-finite number; stopped\n";
        return kInternal;
      }
      out << plan_step_csv_row(last);
      continue;
    }
    if (!emit_line(plan_step_to_json(last), out, err, code)) return code;
  } while (!plan_done(*scene, state, max_steps));
  if (csv) {
    out.flush();
    if (!out) {
      err << "phstudio: cannot write the output (standard output is closed or full)\n";
      return kInternal;
    }
    return kOk;
  }
  PlanSummary summary = summarize(*scene, state, last);
  summary.planning_time = std::chrono::duration<double>(planning).count();
  if (!emit_line(plan_summary_to_json(summary), out, err, code)) return code;
  out.flush();
  return kOk;
}

// "segments": "PATH" takes the segments (and, unless given, the line density) of an actuator preset
// file such as assets/actuators/cbha.json, read relative to the current directory.
bool resolve_actuator(Json& j, std::ostream& err, int& code) {
  if (!j.is_object() || !j.contains("segments") || !j["segments"].is_string()) return true;
  const std::string path = j["segments"].get<std::string>();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    code = invalid(err, "segments: the actuator preset '" + path + "' is not a readable file");
    return false;
  }
  Json preset;
  std::istringstream none;
  std::ostringstream why;
  if (!read_input({path}, none, preset, why, code)) {
    const std::string line = why.str().substr(0, why.str().find('\n'));
    code = invalid(err, "segments: the actuator preset cannot be used: " + line.substr(line.rfind("phstudio: ", 0) == 0 ? 10 : 0));
    return false;
  }
  if (!preset.is_object() || !preset.contains("segments") || !preset["segments"].is_array()) {
    code = invalid(err, "segments: the actuator preset '" + path + "' has no \"segments\" array");
    return false;
  }
  if (auto e = check_fields(preset, path, {"name", "description", "segments", "line_density", "tip_force", "tip_moment", "gravity", "moment_model",
                                           "steps_per_segment", "solver"}, {"segments"})) {
    code = invalid(err, "segments: the actuator preset: " + e->message());
    return false;
  }
  j["segments"] = preset["segments"];
  if (!j.contains("line_density") && preset.contains("line_density")) j["line_density"] = preset["line_density"];
  return true;
}

int mechanics_command(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err,
                      Result<OrderedJson> (*answer)(const Json&)) {
  Json j;
  int code = kOk;
  if (!read_input(args, in, j, err, code)) return code;
  if (!resolve_actuator(j, err, code)) return code;
  Result<OrderedJson> result = answer(j);
  if (!result) return invalid(err, result.error().message());
  return emit(*result, out, err);
}

int run_eb_forward(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  return mechanics_command(args, in, out, err, eb_forward_json);
}

int run_eb_inverse(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  return mechanics_command(args, in, out, err, eb_inverse_json);
}

// The gripper or grasp scene grasp-envelope starts from: a gripper file (its caps come from the sweep,
// the control from the defaults) or a grasp scene (its gripper, flesh, control; its cap and push replaced).
Result<gripper::GraspScene> envelope_base(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string text, why;
  if (!f) return Error{"", "", "cannot read input file '" + path + "'"};
  if (!read_all(f, text, why)) return Error{"", "", "the input in " + path + " " + why};
  Result<Json> j = parse_json_text(text, "'" + path + "'");
  if (!j) return j.error();
  if (gripper::is_grasp_scene(*j)) return ui::load_grasp_text(text, path);
  const std::string abs = std::filesystem::absolute(path).string();
  const Json scene = {{"version", 1}, {"kind", "grasp"}, {"name", "envelope"}, {"gripper", abs}, {"cap", {{"shape", "sphere"}, {"diameter", 0.045}, {"depth", 0.032}}}};
  return ui::load_grasp_text(scene.dump(), abs);
}

// grasp-envelope GRIPPER.json [--diameters A:B:N --depths A:B:N --rims A:B:N --shapes LIST --push N
// --push-direction DEG --jobs N]: JSON Lines, one cap a line, then the summary.
int run_grasp_envelope(const std::vector<std::string>& args, std::istream&, std::ostream& out, std::ostream& err) {
  gripper::EnvelopeSpec spec;
  std::vector<std::string> files;
  unsigned jobs = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::string> seen;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) {
      files.push_back(a);
      continue;
    }
    if (std::find(seen.begin(), seen.end(), a) != seen.end()) return invalid(err, a + ": given twice");
    seen.push_back(a);
    if (i + 1 >= args.size()) return invalid(err, a + ": needs a value");
    const std::string& v = args[++i];
    Result<gripper::Sweep> w = gripper::Sweep{};
    char* end = nullptr;
    if (a == "--diameters") {
      if (!(w = gripper::parse_sweep(v, a, 0.005, 0.2))) return invalid(err, w.error().message() + " (metres)");
      spec.diameters = *w;
    } else if (a == "--depths") {
      if (!(w = gripper::parse_sweep(v, a, 0.001, 0.3))) return invalid(err, w.error().message() + " (metres)");
      spec.depths = *w;
    } else if (a == "--rims") {
      if (!(w = gripper::parse_sweep(v, a, 95.0, 175.0))) return invalid(err, w.error().message() + " (degrees)");
      spec.rims = *w;
    } else if (a == "--shapes") {
      spec.shapes.clear();
      std::stringstream list(v);
      for (std::string name; std::getline(list, name, ',');) {
        if (name == "sphere") spec.shapes.push_back(gripper::CapShape::sphere);
        else if (name == "ellipsoid") spec.shapes.push_back(gripper::CapShape::ellipsoid);
        else return invalid(err, "--shapes: '" + name + "' is not sphere or ellipsoid");
      }
      if (spec.shapes.empty()) return invalid(err, "--shapes: needs sphere, ellipsoid or both (comma-separated)");
    } else if (a == "--push") {
      spec.push = std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size() || !(spec.push >= 0 && spec.push <= 20)) return invalid(err, "--push: '" + v + "' must be a force from 0 to 20 N");
    } else if (a == "--push-direction") {
      spec.push_direction = std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(spec.push_direction)) return invalid(err, "--push-direction: '" + v + "' must be an angle in degrees");
    } else if (a == "--jobs") {
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || end != v.c_str() + v.size() || n < 1 || n > 64) return invalid(err, "--jobs: '" + v + "' must be a whole number from 1 to 64");
      jobs = static_cast<unsigned>(n);
    } else {
      return invalid(err, "unknown option '" + a + "' (phstudio grasp-envelope --help)");
    }
  }
  if (files.size() != 1) return invalid(err, "grasp-envelope takes one gripper (or grasp scene) file, got " + std::to_string(files.size()));
  Result<gripper::GraspScene> base = envelope_base(files[0]);
  if (!base) return invalid(err, base.error().message());
  const std::vector<gripper::EnvelopeCap> caps = gripper::envelope_caps(spec, base->cap);
  std::vector<gripper::EnvelopeRow> rows(caps.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t k; (k = next++) < caps.size();) rows[k] = gripper::envelope_row(*base, spec, caps[k]);
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < std::min<std::size_t>(jobs, caps.size()); ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const gripper::EnvelopeRow& r : rows) out << gripper::envelope_row_json(r).dump() << "\n";
  OrderedJson summary = gripper::envelope_summary_json(spec, rows);
  summary["summary"]["wall_time"] = wall;
  summary["summary"]["jobs"] = jobs;
  out << summary.dump() << "\n";
  return kOk;
}

// grasp [SCENE.json] [--samples]: the gripper's summary; --samples adds the regulation every 0.1 s.
int run_grasp(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  std::vector<std::string> files;
  bool samples = false;
  for (const std::string& a : args) {
    if (a == "--samples") {
      if (samples) return invalid(err, "--samples: given twice");
      samples = true;
    } else if (a.rfind("--", 0) == 0) {
      return invalid(err, "unknown option '" + a + "' (phstudio grasp --help)");
    } else {
      files.push_back(a);
    }
  }
  if (files.size() > 1) return invalid(err, "grasp takes one scene file, got " + std::to_string(files.size()));
  std::string text, why, source = "standard input";
  bool ok = false;
  if (files.size() == 1) {
    source = files[0];
    std::error_code ec;
    if (std::filesystem::is_directory(files[0], ec)) return invalid(err, "cannot read input file '" + files[0] + "': it is a directory");
    std::ifstream f(files[0], std::ios::binary);
    if (!f) return invalid(err, "cannot read input file '" + files[0] + "'");
    ok = read_all(f, text, why);
  } else {
    ok = read_all(in, text, why);
  }
  if (!ok) return invalid(err, "the input in " + source + " " + why);
  Result<gripper::GraspScene> scene = ui::load_grasp_text(text, source);
  if (!scene) return invalid(err, scene.error().message());
  // the rated load's directions on the machine's cores (at most 8 threads; the result does not depend on it)
  Result<gripper::GraspResult> r = gripper::simulate_grasp(*scene, static_cast<int>(std::max(1u, std::min(8u, std::thread::hardware_concurrency()))));
  if (!r) return invalid(err, r.error().message());
  OrderedJson j = gripper::grasp_summary_json(*scene, *r);
  if (samples) {
    OrderedJson list = OrderedJson::array();
    const int every = std::max(1, static_cast<int>(std::lround(0.1 / scene->control.dt)));
    for (std::size_t n = 0; n < r->samples.size(); n += every) {
      const gripper::GraspSample& s = r->samples[n];
      OrderedJson o;
      o["t"] = s.t;
      o["cap_shift"] = {s.cap_shift.x(), s.cap_shift.y()};
      o["push"] = vec_json(s.push);
      OrderedJson fsr = OrderedJson::array(), setpoint = OrderedJson::array(), p = OrderedJson::array(), bend = OrderedJson::array();
      for (const gripper::FingerSample& f : s.fingers) fsr.push_back(f.fsr), setpoint.push_back(f.setpoint), p.push_back(f.pressures), bend.push_back(f.bend);
      o["fsr"] = fsr;
      o["setpoint"] = setpoint;
      o["pressures"] = p;
      o["bend"] = bend;
      list.push_back(o);
    }
    j["samples"] = list;
  }
  return emit(j, out, err);
}

const Subcommand kSubcommands[] = {
    {"ikm", "length-constrained PH quintic through two poses (inverse kinematics, thesis 3.2)",
     "usage: phstudio ikm [FILE]\n"
     "  Reads {\"base\": {\"point\": [x,y,z], \"direction\": [x,y,z]}, \"tip\": {...}, \"length\": L,\n"
     "         \"energy\": \"bending\"|\"darboux\"} (SI units) from FILE or standard input and writes\n"
     "  the energy-optimal interpolant and every branch as JSON. See docs/cli.md.\n",
     run_ikm},
    {"gl-polygon", "Gauss-Lobatto control polygon of a PH curve given by its preimage (thesis 3.3)",
     "usage: phstudio gl-polygon [FILE]\n"
     "  Reads {\"preimage\": [[w,x,y,z], ...], \"origin\": [x,y,z], \"nodes\": m} and writes\n"
     "  {\"polygon\": [[x,y,z] x (m+1)], \"length\": L, \"arc_length\": ..., \"rectifying\": bool}.\n",
     run_gl_polygon},
    {"gl-inverse", "every septic PH curve with a given 5-edge Gauss-Lobatto polygon (forward kinematics)",
     "usage: phstudio gl-inverse [FILE]\n"
     "  Reads {\"polygon\": [[x,y,z] x 6], \"energy\": \"bending\"|\"darboux\"} and writes {\"exact\": bool,\n"
     "  \"solutions\": [{\"control_points\", \"preimage\", \"energy\", \"residual\", ...}]}, lowest energy first.\n",
     run_gl_inverse},
    {"plan", "mobile soft manipulator reaching a target among obstacles: APF + sliding mode (thesis 3.4-3.5)",
     "usage: phstudio plan [SCENE.json] [--steps N] [--mode guided|thesis] [--format jsonl|csv]\n"
     "  Reads a scene (format v1, docs/scene-format.md) from SCENE.json or standard input and writes JSON\n"
     "  Lines: one object per step {t, base, heading, control_points, tip, tip_error, min_clearance, ...}\n"
     "  and a last line {\"summary\": {mode, reached, stalled, steps, final_tip_error, min_clearance, safety,\n"
     "  reason (why a run that did not reach ended: a stall, a collision, max_steps), planning_time (s, wall\n"
     "  clock of the steps)}}.\n"
     "  --steps N caps the steps (default: the scene's planner.max_steps).\n"
     "  --mode overrides the scene's planner.mode: guided (the default planner) or thesis (the thesis's law).\n"
     "  --format csv writes the steps as CSV instead: a header naming each field and its unit (t_s, base_x_m,\n"
     "  cp0_x_m, ..., yaw_rate_rad_per_s), one row per step with the JSON Lines' digits, no summary line.\n",
     run_plan},
    {"eb-forward", "Euler-Bernoulli rod under chamber pressures and loads, and its PH model (thesis 4.2-4.3)",
     "usage: phstudio eb-forward [FILE]\n"
     "  Reads {\"segments\": [{\"length\", \"E\", \"I\", \"moment_arm\", \"pressure\"} or a preset path],\n"
     "         \"tip_force\", \"tip_moment\", \"line_density\", \"gravity\", \"moment_model\"} (SI units; base at\n"
     "  the origin along +x) and writes {\"backbone\", \"tip\", \"control_points\" (the PH quintic of the\n"
     "  rod's tip pose and length), \"ph_error\", ...}. See docs/mechanics.md.\n",
     run_eb_forward},
    {"grasp", "three-finger gripper grasping a mushroom cap: goals, APF approach, contact, force regulation (thesis 5)",
     "usage: phstudio grasp [SCENE.json] [--samples]\n"
     "  Reads a grasp scene (docs/gripper.md; presets in assets/grasps) and writes {\"holds\", \"messages\",\n"
     "  \"fingers\": [{\"name\", \"length\", \"pressures\" (Pa), \"conformity_error\" (m), \"contact_force\" (N),\n"
     "  \"reachable\", \"approach\", ...}], \"cap_shift\"}. --samples adds the regulation every 0.1 s.\n"
     "  Paths in the scene (\"gripper\", \"actuator\") are relative to the file that names them.\n",
     run_grasp},
    {"grasp-envelope", "the gripper over a grid of caps: which hold, why the others fail, the rated load per direction",
     "usage: phstudio grasp-envelope GRIPPER.json [--diameters A:B:N] [--depths A:B:N] [--rims A:B:N]\n"
     "                               [--shapes sphere,ellipsoid] [--push N] [--push-direction DEG] [--jobs N]\n"
     "  Runs the grasp (docs/gripper.md) on every cap of the grid: diameters and depths (m; defaults\n"
     "  0.03:0.06:7 and 0.028:0.036:5), rim angles (deg; 120:140:3), spheres and/or ellipsoids (height 0.6 x\n"
     "  the radius), a push of N newtons (default 1) for 1 s at t = 3 s from DEG about z (default 180: away\n"
     "  from the thumb). GRIPPER.json is a gripper file or a grasp scene (its control and flesh then apply).\n"
     "  Writes JSON Lines: one object per cap {cap, index, holds, refused, causes, messages, worst_shape_error,\n"
     "  worst_force_deviation, rated_load: [{direction_deg, load (N), limit}]}, then {\"summary\": {caps,\n"
     "  holds, refused, hold_rate, by_cause, rated_load (the least per direction over the caps that hold),\n"
     "  wall_time, jobs, ...}}. --jobs runs that many caps at once (default: the cores, at most 8).\n",
     run_grasp_envelope},
    {"eb-inverse", "chamber pressures that give a desired PH shape (inverse Euler-Bernoulli, thesis 4.3.2)",
     "usage: phstudio eb-inverse [FILE]\n"
     "  Reads {\"control_points\": [[x,y,z], ...], \"segments\": [...] or a preset path, loads as for\n"
     "  eb-forward, \"compensate_load\": bool, \"moment_model\"} and writes {\"equivalent_curvature\",\n"
     "  \"pressures\", \"achievable\", \"messages\", \"segments\", \"predicted\"}. See docs/mechanics.md.\n",
     run_eb_inverse},
};

void print_help(std::ostream& out) {
  out << "phstudio: shape control of soft continuum manipulators with PH curves\n\n"
         "usage: phstudio <command> [args]   (phstudio <command> --help for details)\n\ncommands:\n";
  for (const Subcommand& s : kSubcommands) out << "  " << s.name << "\t" << s.summary << "\n";
  out << "\nthe studio (docs/studio.md):\n"
         "  phstudio [SCENE.json] [--script FILE] [--dump-state FILE] [--screenshot FILE] [--screenshot-scale 1|2|4]\n"
         "           [--transparent] [--size WxH] [--headless] [--frames N] [--timing] [--play] [--ui-scale S]\n"
         "           [--until FILE] [--out-dir DIR] [--camera FILE]\n"
         "  opens the interactive studio (default scene: assets/scenes/three_obstacles.json). Without a display (no\n"
         "  DISPLAY, no WAYLAND_DISPLAY) or with --headless, and none of --script, --dump-state, --screenshot, --timing,\n"
         "  --until, --frames (and not a grasp scene), it does the main job offscreen (EGL): the scene played to its\n"
         "  verdict, DIR/SCENE.png (the studio at the verdict, --size) and DIR/SCENE.mp4 (the run, by ffmpeg) in --out-dir\n"
         "  (default phstudio_run; make run: build/run), the verdict and the files on stdout; exit 2 without ffmpeg (the\n"
         "  picture and the verdict still written). --camera FILE: the camera JSON of File > Copy camera for both.\n"
         "  With one of those flags it renders the frames offscreen and prints a JSON summary. --script replays UI actions\n"
         "  (ui/script.hpp), --dump-state writes the final state as JSON, --frames N renders N headless frames,\n"
         "  --screenshot FILE writes the last frame as a PNG (--screenshot-scale: at 2 or 4 times the pixels,\n"
         "  --transparent: the background's alpha 0).\n"
         "  --timing prints the frame times (median, 99th percentile) as JSON, --play starts the planner, --ui-scale S\n"
         "  scales the UI (HiDPI; default: the monitor's content scale), --until FILE runs on after the script until FILE\n"
         "  exists. View: drag to orbit (past a 4 px dead zone), wheel/pinch zoom towards the cursor, F frames the\n"
         "  selection or the arm, Home the scene.\n"
         "\nthe hardware bridge (docs/bridge-protocol.md):\n"
         "  rig-sim\ta simulated rig on a UDP port: a finger, two-phalange finger or CBHA, with fault injection\n"
         "  bridge\tthe console's closed loop to a rig without a window, logged, with a JSON summary\n";
}

}  // namespace

int run(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  if (args.empty()) return invalid(err, "no command given (phstudio --help lists the commands)");
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help(out);
    return kOk;
  }
  for (const Subcommand& s : kSubcommands) {
    if (args[0] != s.name) continue;
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    if (!rest.empty() && (rest[0] == "--help" || rest[0] == "-h")) {
      out << s.usage;
      return kOk;
    }
    try {
      return s.run(rest, in, out, err);
    } catch (const std::exception& e) {
      err << "phstudio: internal error: " << e.what() << "\n";
      return kInternal;
    }
  }
  return invalid(err, "unknown command '" + args[0] + "' (phstudio --help lists the commands)");
}

}  // namespace ph::cli
