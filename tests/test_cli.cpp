// The `phstudio` command-line contract, exercised on the real executable in child processes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

struct Outcome {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string temp_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/phstudio_cli_XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  return dir;
}

// Runs `phstudio ARGS` with `input` on standard input.
Outcome phstudio(const std::string& args, const std::string& input) {
  const std::string d = temp_dir(), in = d + "/in", out = d + "/out", err = d + "/err";
  std::ofstream(in, std::ios::binary) << input;
  const std::string cmd = std::string(PHSTUDIO_EXE) + " " + args + " < " + in + " > " + out + " 2> " + err;
  const int status = std::system(cmd.c_str());
  Outcome r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

const char* kValid = R"({"base": {"point": [0, 0, 0], "direction": [0, 0, 1]},
  "tip": {"point": [0.14, 0, 0.26], "direction": [1, 0, 0.2]}, "length": 0.33})";

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

void expect_refused(const Outcome& r, const std::string& message) {
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err, "phstudio: " + message + "\n");
}

TEST(Cli, HelpListsTheSubcommands) {
  const Outcome r = phstudio("--help", "");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("ikm"), std::string::npos);
  const Outcome s = phstudio("ikm --help", "");
  EXPECT_EQ(s.code, 0);
  EXPECT_NE(s.out.find("usage: phstudio ikm"), std::string::npos);
}

TEST(Cli, IkmWritesTheSolutionAsJson) {
  const Outcome r = phstudio("ikm", kValid);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["control_points"].size(), 6u);
  ASSERT_EQ(j["preimage"].size(), 3u);
  ASSERT_EQ(j["psi"].size(), 3u);
  EXPECT_TRUE(j["mu"].is_number());
  EXPECT_NEAR(j["length"].get<double>(), 0.33, 1e-12);
  EXPECT_TRUE(j["energy"].is_number());
  ASSERT_GE(j["branches"].size(), 1u);
  EXPECT_EQ(j["branches"][0]["energy"], j["energy"]);
  const auto& tip = j["control_points"][5];
  EXPECT_NEAR(tip[0].get<double>(), 0.14, 1e-12);
  EXPECT_NEAR(tip[2].get<double>(), 0.26, 1e-12);
}

TEST(Cli, IkmReadsAFileArgumentToo) {
  const Outcome r = phstudio(std::string("ikm ") + PHSTUDIO_SOURCE_DIR + "/assets/presets/cbha_ikm.json", "");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["control_points"].size(), 6u);
  expect_refused(phstudio("ikm /nonexistent/problem.json", ""), "cannot read input file '/nonexistent/problem.json'");
  expect_refused(phstudio("ikm a.json b.json", ""), "too many arguments (expected at most one input file)");
}

TEST(Cli, MalformedJsonIsRefusedWithOneLine) {
  const Outcome r = phstudio("ikm", "{\"base\": ");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(lines(r.err), 1);
  EXPECT_EQ(r.err.rfind("phstudio: invalid JSON in standard input: parse error at line 1, column 10", 0), 0u) << r.err;
  const Outcome e = phstudio("ikm", "");
  EXPECT_EQ(e.code, 2);
  EXPECT_EQ(lines(e.err), 1);
  const Outcome big = phstudio("ikm", R"({"length": 1e999})");  // overflows double
  EXPECT_EQ(big.code, 2);
  EXPECT_EQ(lines(big.err), 1);
  EXPECT_NE(big.err.find("number overflow"), std::string::npos) << big.err;
}

TEST(Cli, InvalidProblemsNameTheField) {
  expect_refused(phstudio("ikm", R"({"base": {"point": [0,0,0], "direction": [0,0,0]},
      "tip": {"point": [1,0,0], "direction": [1,0,0]}, "length": 2})"),
                 "base.direction: must be a non-zero vector, got [0, 0, 0]");
  expect_refused(phstudio("ikm", R"({"base": {"point": [0,0,0], "direction": [0,0,1]},
      "tip": {"point": [1,0,0], "direction": [1,0,0]}, "length": 0.5})"),
                 "length: must be longer than the chord |tip.point - base.point| = 1 (a curve cannot be shorter "
                 "than its chord), got 0.5");
  expect_refused(phstudio("ikm", R"({"base": {"point": [0,0,0], "direction": [0,0,1]},
      "tip": {"point": [1,0,0], "direction": [1,0,0]}, "length": 2, "mode": "fast"})"),
                 "mode: unknown field (expected base, tip, length, energy)");
  expect_refused(phstudio("ikm", "[1, 2]"), "(input): must be a JSON object, not an array, got [1,2]");
}

TEST(Cli, UsageErrorsExitTwo) {
  expect_refused(phstudio("frobnicate", ""), "unknown command 'frobnicate' (phstudio --help lists the commands)");
  expect_refused(phstudio("--frobnicate", ""), "unknown option '--frobnicate' (phstudio --help)");  // a studio option
  expect_refused(phstudio("ikm /tmp", ""), "cannot read input file '/tmp': it is a directory");
}

// Inputs found by a hostile tester: each is refused with exit 2 and exactly one line.
TEST(Cli, HostileInputsAreRefusedOnOneLine) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  expect_refused(phstudio("ikm", deep), "invalid JSON in standard input: nested deeper than 256 levels");
  const std::string deep_value = R"({"base": {"point": [0,0,0], "direction": [0,0,1]},
      "tip": {"point": [1,0,0], "direction": [1,0,0]}, "length": )" + std::string(200, '[') + std::string(200, ']') + "}";
  const Outcome d = phstudio("ikm", deep_value);
  EXPECT_EQ(d.code, 2);
  EXPECT_EQ(lines(d.err), 1) << d.err;
  const Outcome k = phstudio("ikm", "{\"e\\nx\": 1}");  // a key holding a newline
  EXPECT_EQ(k.code, 2);
  EXPECT_EQ(lines(k.err), 1) << k.err;
  expect_refused(phstudio("ikm", std::string(kValid) + std::string(1, '\0') + "garbage"),
                 "invalid JSON in standard input: a NUL byte at offset " + std::to_string(std::string(kValid).size()));
  expect_refused(phstudio("ikm", R"({"length": 1, "length": 2})"), "invalid JSON in standard input: duplicate key \"length\"");
  const Outcome big = phstudio("ikm", "{\"" + std::string(100000, 'x') + "\": 1}");
  EXPECT_EQ(big.code, 2);
  EXPECT_LT(big.err.size(), 500u);
}

TEST(Cli, AFailedWriteIsNotASuccess) {
  const std::string in = temp_dir() + "/valid.json";
  std::ofstream(in) << kValid;
  const int status = std::system((std::string(PHSTUDIO_EXE) + " ikm " + in + " > /dev/full 2> /dev/null").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
}

}  // namespace

namespace {

TEST(Cli, GlPolygonThenGlInverseRoundTrip) {
  const Outcome p = phstudio("gl-polygon", R"({"preimage": [[1,0,0,0.2],[0.9,0.1,0,0],[1,0,0.1,0],[0.8,0,0,-0.1]],
      "origin": [0.1,0.2,0.3], "nodes": 5})");
  ASSERT_EQ(p.code, 0) << p.err;
  const nlohmann::json poly = nlohmann::json::parse(p.out);
  ASSERT_EQ(poly["polygon"].size(), 6u);
  EXPECT_TRUE(poly["rectifying"].get<bool>());
  EXPECT_NEAR(poly["length"].get<double>(), poly["arc_length"].get<double>(), 1e-14);
  const Outcome g = phstudio("gl-inverse", nlohmann::json{{"polygon", poly["polygon"]}}.dump());
  ASSERT_EQ(g.code, 0) << g.err;
  const nlohmann::json inv = nlohmann::json::parse(g.out);
  EXPECT_TRUE(inv["exact"].get<bool>());
  ASSERT_GE(inv["solutions"].size(), 2u);
  double prev = 0.0;
  for (const auto& s : inv["solutions"]) {
    EXPECT_EQ(s["control_points"].size(), 8u);
    EXPECT_EQ(s["preimage"].size(), 4u);
    EXPECT_LE(s["residual"].get<double>(), 1e-9);
    EXPECT_GE(s["energy"].get<double>(), prev);
    prev = s["energy"].get<double>();
  }
}

TEST(Cli, GlCommandsRefuseBadInput) {
  expect_refused(phstudio("gl-polygon", R"({"preimage": [[1,0,0,0]], "nodes": 1})"),
                 "nodes: must be an integer from 2 to 64 (the Gauss-Lobatto nodes, = edges), got 1");
  expect_refused(phstudio("gl-polygon", R"({"preimage": [], "nodes": 5})"),
                 "preimage: must be an array of 1 to 9 quaternions [w, x, y, z] (degree 0 to 8), got []");
  expect_refused(phstudio("gl-polygon", R"({"preimage": [[1,0,0]], "nodes": 5})"),
                 "preimage[0]: must be an array of 4 numbers, got [1,0,0]");
  expect_refused(phstudio("gl-inverse", R"({"polygon": [[0,0,0],[1,0,0]]})"),
                 "polygon: must have 6 points (5 edges, the m = 5 Gauss-Lobatto polygon), got 2 points");
  expect_refused(phstudio("gl-inverse", R"({"polygon": [[0,0,0],[1,0,0],[1,0,0],[2,0,0],[3,0,0],[4,0,0]]})"),
                 "polygon[2]: coincides with polygon[1] (a zero-length edge), got [1, 0, 0]");
  expect_refused(phstudio("gl-inverse", R"({"polygon": [[0,0,0],[1,0,0],[1,1,0],[2,0,"x"],[3,0,0],[4,0,0]]})"),
                 "polygon[3][2]: must be a number, not a string, got \"x\"");
  expect_refused(phstudio("gl-inverse", "{\"polygon\": "), "invalid JSON in standard input: parse error at line 1, "
                 "column 13: syntax error while parsing value - unexpected end of input; expected '[', '{', or a literal");
}

TEST(Cli, GlInverseOfAnUnrealizablePolygonSaysSo) {
  // A long thin zigzag: no septic PH curve has it as its GL polygon (the least-squares curve misses it by
  // 15 % of its length), while the square spiral above it has four exact realizations.
  const Outcome bad = phstudio("gl-inverse", R"({"polygon": [[0,0,0],[0.1,0,0],[0.1,2,0],[0.1,2,0.1],[-3,2,0.1],[-3,2.1,0.1]]})");
  ASSERT_EQ(bad.code, 0) << bad.err;
  const nlohmann::json b = nlohmann::json::parse(bad.out);
  EXPECT_FALSE(b["exact"].get<bool>());
  ASSERT_EQ(b["solutions"].size(), 1u);
  EXPECT_GT(b["solutions"][0]["residual"].get<double>(), 0.01);
  EXPECT_EQ(b["note"], "no septic PH curve has this Gauss-Lobatto polygon");
  const Outcome good = phstudio("gl-inverse", R"({"polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0,0,0.5],[1,0,0.5]]})");
  const nlohmann::json g = nlohmann::json::parse(good.out);
  EXPECT_TRUE(g["exact"].get<bool>());
  for (const auto& s : g["solutions"]) EXPECT_LE(s["residual"].get<double>(), 1e-9);
}

// `phstudio plan`: JSON Lines, one object per step with the documented fields, then the summary.
TEST(Cli, PlanWritesJsonLinesAndASummary) {
  const std::string scene = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json";
  const Outcome r = phstudio("plan " + scene + " --steps 5", "");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty());
  std::istringstream in(r.out);
  std::string line;
  int steps = 0;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("summary")) {
      EXPECT_EQ(j["summary"]["steps"], 5);
      EXPECT_FALSE(j["summary"]["reached"].get<bool>());
      for (const char* k : {"reached", "stalled", "steps", "final_tip_error", "final_backbone_tip_error", "rom_curvature_violations", "min_clearance"})
        EXPECT_TRUE(j["summary"].contains(k)) << k;
      EXPECT_EQ(j["summary"]["mode"], "guided");  // the default planner
      EXPECT_GT(j["summary"]["planning_time"].get<double>(), 0.0);
      continue;
    }
    EXPECT_EQ(j["mode"], "guided");
    EXPECT_EQ(j["route"], "found");
    for (const char* k : {"t", "base", "heading", "control_points", "tip", "tip_error", "min_clearance", "rom_max_curvature", "rom_curvature_ok",
                          "backbone_tip", "backbone_tip_error", "backbone_min_clearance", "max_curvature", "length", "energy", "sigma_max"})
      EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_EQ(j["control_points"].size(), 8u);
    EXPECT_EQ(j["tip"], j["control_points"].back());  // the reported curve's end
    EXPECT_EQ(j["rom_curvature_ok"].get<bool>(), j["rom_max_curvature"].get<double>() <= 1.05 * 2.0);  // kappa_max 2, constant
    EXPECT_NEAR(j["length"].get<double>(), 0.33, 1e-9);
    ++steps;
  }
  EXPECT_EQ(steps, 5);
}

// `phstudio plan --format csv` (issue 21): the same steps as the JSON Lines, flattened, every header
// naming its unit; each field is the JSON's number text (or word), empty for null; no summary line.
TEST(Cli, PlanCsvIsTheJsonLinesFlattenedWithUnits) {
  const std::string scene = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/moving_obstacle.json";
  const Outcome c = phstudio("plan " + scene + " --steps 7 --format csv", ""), j = phstudio("plan " + scene + " --steps 7", "");
  ASSERT_EQ(c.code, 0) << c.err;
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_TRUE(c.err.empty());
  std::istringstream cs(c.out), jin(j.out);
  std::string header, row, line;
  std::getline(cs, header);
  const auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (!l.empty() && l.back() == ',') f.push_back("");
    return f;
  };
  const std::vector<std::string> names = split(header);
  EXPECT_EQ(names.front(), "t_s");
  EXPECT_EQ(names[1], "base_x_m");
  EXPECT_EQ(names.back(), "yaw_rate_rad_per_s");
  for (const char* n : {"cp0_x_m", "cp7_z_m", "tip_error_m", "min_clearance_m", "rom_max_curvature_per_m", "base_velocity_y_m_per_s", "heading_rad", "energy_per_m", "sigma_max", "route"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  int rows = 0;
  while (std::getline(cs, row)) {
    ASSERT_TRUE(std::getline(jin, line));
    const nlohmann::ordered_json o = nlohmann::ordered_json::parse(line);
    std::vector<std::string> want;  // the JSON's fields in order, flattened
    for (const auto& [k, v] : o.items()) {
      const auto text = [](const nlohmann::ordered_json& x) { return x.is_null() ? std::string() : x.is_string() ? x.get<std::string>() : x.dump(); };
      if (k == "control_points") for (const auto& p : v) for (const auto& x : p) want.push_back(text(x));
      else if (v.is_array()) for (const auto& x : v) want.push_back(text(x));
      else want.push_back(text(v));
    }
    EXPECT_EQ(split(row), want) << "row " << rows;
    EXPECT_EQ(split(row).size(), names.size());
    ++rows;
  }
  EXPECT_EQ(rows, 7);
  ASSERT_TRUE(std::getline(jin, line));
  EXPECT_TRUE(nlohmann::json::parse(line).contains("summary"));  // the JSON Lines' last line; the CSV has none
  expect_refused(phstudio("plan --format xml", "{}"), "--format: must be jsonl or csv, got 'xml'");
  expect_refused(phstudio("plan --format", "{}"), "--format: needs jsonl or csv");
}

TEST(Cli, PlanRefusesBadScenesAndOptions) {
  expect_refused(phstudio("plan", R"({"version": 1, "robot": {"kind": "fixed", "length": 0.33, "kappa_max": 2,
    "base": {"point": [0,0,0], "direction": [0,0,1]}}, "target": {"point": [0,0,0.3]},
    "obstacles": [{"center": [0,0,0], "radius": -1, "influence": 0.05}]})"),
                 "obstacles[0].radius: must be > 0, got -1");
  expect_refused(phstudio("plan", R"({"version": 1, "robot": {}, "target": {}, "extra": 1})"),
                 "extra: unknown field (expected version, name, robot, target, obstacles, planner, actuator)");
  expect_refused(phstudio("plan --steps 0", "{}"), "--steps: must be an integer from 1 to 1000000, got '0'");
  expect_refused(phstudio("plan --fast", "{}"), "unknown option '--fast' (phstudio plan --help)");
  expect_refused(phstudio("plan --mode fast", "{}"), "--mode: must be guided or thesis, got 'fast'");
  expect_refused(phstudio("plan --mode", "{}"), "--mode: needs guided or thesis");
  expect_refused(phstudio("plan", R"({"version": 1, "robot": {"kind": "fixed", "length": 0.33, "kappa_max": 2, "base": {"point": [0,0,0], "direction": [1,0,0]}},
                                      "target": {"point": [0.3, 0, 0]}, "planner": {"mode": "apf"}})"),
                 "planner.mode: must be \"guided\" or \"thesis\", got \"apf\"");
}

// `phstudio eb-forward`: one pressurized chamber, no load, is the arc of curvature
// k = Psi p / ((E + p) I); the output carries the documented fields and its PH model.
TEST(Cli, EbForwardGivesTheChamberArc) {
  const Outcome r = phstudio("eb-forward", R"({"segments": [{"length": 0.087, "E": 400000, "I": 6.72e-9,
      "moment_arm": 1.28e-6, "pressure": 50000}]})");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double k = 1.28e-6 * 5e4 / (4.5e5 * 6.72e-9), L = 0.087;
  EXPECT_EQ(j["solver"], "planar");
  const auto& tip = j["tip"]["point"];
  EXPECT_NEAR(tip[0].get<double>(), std::sin(k * L) / k, 1e-9 * L);
  EXPECT_NEAR(tip[1].get<double>(), (1 - std::cos(k * L)) / k, 1e-9 * L);
  EXPECT_NEAR(j["tip"]["direction"][0].get<double>(), std::cos(k * L), 1e-12);
  EXPECT_EQ(j["backbone"].size(), 201u);
  ASSERT_EQ(j["control_points"].size(), 6u);
  EXPECT_NEAR(j["control_points"][5][0].get<double>(), tip[0].get<double>(), 1e-12);
  EXPECT_GT(j["ph_error"].get<double>(), 0.0);    // a PH quintic is not a circle...
  EXPECT_LT(j["ph_error"].get<double>(), 1e-3 * L);  // ...but close to one
  EXPECT_TRUE(j["warnings"].empty());
  EXPECT_NEAR(j["segment_curvature"][0][2].get<double>(), k, 1e-9 * k);
}

// A rod curled into a full circle has no PH quintic of its tip pose and length: the rod is still the
// answer (exit 0), with no PH model and a warning saying why.
TEST(Cli, EbForwardOfAClosedCircleHasNoPhModel) {
  const double p = 2 * 3.14159265358979323846 * 4e5 * 6.72e-9 / (0.087 * 1.28e-6 - 2 * 3.14159265358979323846 * 6.72e-9);  // k L = 2 pi
  const Outcome r = phstudio("eb-forward", R"({"segments": [{"length": 0.087, "E": 400000, "I": 6.72e-9, "moment_arm": 1.28e-6, "pressure": )" +
                                               std::to_string(p) + "}]}");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["control_points"].is_null());
  EXPECT_NEAR(j["tip"]["point"][0].get<double>(), 0.0, 1e-6);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(j["warnings"][0].get<std::string>().rfind("no PH model: ", 0), 0u) << j["warnings"][0];
}

// A preset by path, and the CBHA's three-chamber sections: the spatial solver.
TEST(Cli, EbForwardTakesAnActuatorPreset) {
  const std::string preset = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/actuators/cbha.json";
  const Outcome r = phstudio("eb-forward", R"({"segments": ")" + preset + R"(", "gravity": [-9.81, 0, 0]})");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["solver"], "spatial");
  EXPECT_NEAR(j["length"].get<double>(), 0.33, 1e-12);
  EXPECT_EQ(j["segment_curvature"].size(), 2u);
  const Outcome direct = phstudio("eb-forward " + preset, "");  // a preset is itself an eb-forward input
  ASSERT_EQ(direct.code, 0) << direct.err;
}

// `phstudio eb-inverse` of the IKM curve (via `phstudio ikm`) to the tip pose of an arc of length L
// turning theta, for one Agilus-like chamber with the given upper pressure limit; `extra` adds fields
// to the input (loads, compensate_load).
Outcome arc_inverse(double L, double theta, double p_max, const nlohmann::json& extra = nlohmann::json::object()) {
  const nlohmann::json ikm_in = {{"base", {{"point", {0, 0, 0}}, {"direction", {1, 0, 0}}}},
                                 {"tip", {{"point", {std::sin(theta) / theta * L, (1 - std::cos(theta)) / theta * L, 0}},
                                          {"direction", {std::cos(theta), std::sin(theta), 0}}}},
                                 {"length", L}};
  const Outcome ikm = phstudio("ikm", ikm_in.dump());
  if (ikm.code != 0) return ikm;
  nlohmann::json in = {{"control_points", nlohmann::json::parse(ikm.out)["control_points"]},
                       {"segments", {{{"length", L}, {"E", 4e5}, {"I", 6.72e-9}, {"moment_arm", 1.28e-6}, {"pressure_range", {0, p_max}}}}}};
  in.update(extra);
  return phstudio("eb-inverse", in.dump());
}

// `phstudio eb-inverse` of the IKM curve to an arc's tip pose: one segment's equivalent curvature is
// the tangent's whole turn over its length, theta / L (exact, whatever the curve in between), and the
// pressure the closed form E I k / (Psi - I k) [4.24].
TEST(Cli, EbInverseGivesTheClosedFormPressure) {
  const double L = 0.087, theta = 1.2;
  const Outcome r = arc_inverse(L, theta, 1.5e5);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double k = theta / L;
  EXPECT_NEAR(j["equivalent_curvature"][0].get<double>(), k, 1e-9 * k);
  EXPECT_NEAR(j["pressures"][0][0].get<double>(), 4e5 * 6.72e-9 * k / (1.28e-6 - 6.72e-9 * k), 1e-6);
  EXPECT_TRUE(j["achievable"].get<bool>());
  EXPECT_TRUE(j["messages"].empty());
  EXPECT_LT(j["predicted"]["max_error"].get<double>(), 1e-3 * L);  // the arc against the PH curve
}

TEST(Cli, EbInverseReportsAnUnreachableShape) {
  const double L = 0.087, theta = 4.5;  // 51.7 1/m asked; 1 bar gives at most ~40 1/m
  const Outcome r = arc_inverse(L, theta, 1e5);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["achievable"].get<bool>());
  EXPECT_EQ(j["pressures"][0][0].get<double>(), 1e5);
  EXPECT_GT(j["segments"][0]["required_pressures"][0].get<double>(), 1e5);
  ASSERT_EQ(j["messages"].size(), 1u);
  EXPECT_NE(j["messages"][0].get<std::string>().find("above the limit 100000 Pa (1 bar); achievable: "), std::string::npos) << j["messages"][0];
}

// The load compensation's flags agree with `achievable`: on a load-free input there is nothing to
// compensate (no_load: converged, no forward solve, the uncompensated pressures); a load runs it on the
// rod; without compensate_load the fields are absent.
TEST(Cli, EbInverseLoadCompensationFlagsAgree) {
  const double L = 0.087, theta = 1.2;
  const Outcome plain = arc_inverse(L, theta, 1.5e5);
  const Outcome none = arc_inverse(L, theta, 1.5e5, {{"compensate_load", true}});
  const Outcome loaded = arc_inverse(L, theta, 1.5e5, {{"compensate_load", true}, {"tip_force", {0, -0.01, 0}}});
  ASSERT_EQ(plain.code, 0) << plain.err;
  ASSERT_EQ(none.code, 0) << none.err;
  ASSERT_EQ(loaded.code, 0) << loaded.err;
  const nlohmann::json p = nlohmann::json::parse(plain.out), n = nlohmann::json::parse(none.out), l = nlohmann::json::parse(loaded.out);
  EXPECT_FALSE(p.contains("load_converged"));
  EXPECT_FALSE(p.contains("load_compensation"));
  EXPECT_EQ(n["load_compensation"], "no_load");
  EXPECT_TRUE(n["load_converged"].get<bool>());
  EXPECT_EQ(n["load_iterations"].get<int>(), 0);
  EXPECT_TRUE(n["achievable"].get<bool>());
  EXPECT_EQ(n["pressures"], p["pressures"]);
  EXPECT_EQ(l["load_compensation"], "converged");
  EXPECT_TRUE(l["load_converged"].get<bool>());
  EXPECT_GT(l["load_iterations"].get<int>(), 0);
  EXPECT_TRUE(l["achievable"].get<bool>()) << l["messages"];
  const Outcome ignored = arc_inverse(L, theta, 1.5e5, {{"tip_force", {0, -0.01, 0}}});  // the load left out
  ASSERT_EQ(ignored.code, 0) << ignored.err;
  EXPECT_LT(l["predicted"]["max_error"].get<double>(), 0.5 * nlohmann::json::parse(ignored.out)["predicted"]["max_error"].get<double>());
}

TEST(Cli, MechanicsCommandsRefuseBadInput) {
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": -0.1, "E": 1e6, "I": 1e-9}]})"),
                 "segments[0].length: must be from 1e-06 to 100 m, got -0.1");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 0, "I": 1e-9}]})"),
                 "segments[0].E: must be above 0 and at most 1000000000000 Pa, got 0");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6}]})"),
                 "segments[0]: needs exactly one of I (m^4) or cross_section");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6, "I": 1e-9, "pressure": 1e4}]})"),
                 "segments[0]: has a pressure but no chamber (moment_arm, chamber or chambers)");
  expect_refused(phstudio("eb-forward", R"({"segments": []})"), "segments: must be an array of 1 to 16 segments, got []");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6, "I": 1e-9}], "moment_model": "sum"})"),
                 "moment_model: must be \"local\" (a chamber bends its own segment) or \"cumulative\" (thesis [4.24]), got \"sum\"");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6, "I": 1e-9, "chambers": [{"angle": 0, "moment_arm": 1e-7}],
      "pressures": [1, 2]}]})"),
                 "segments[0].pressures: must be an array of 1 pressures (Pa), one per chamber, got [1,2]");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6, "I": 1e-9}], "tip_force": [0, 1e300, 0]})"),
                 "tip_force: must have components within ±1000000 N, got [0, 1e+300, 0]");
  expect_refused(phstudio("eb-forward", R"({"segments": "/nonexistent/preset.json"})"),
                 "segments: the actuator preset '/nonexistent/preset.json' is not a readable file");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6, "I": 1e-9}], "tip_force": [0, -1e4, 0]})"),
                 "loads: bend the rod beyond the solver's validated range (at most 50): beyond it the shooting can no longer tell the "
                 "stable equilibrium from looped ones, got (L |F| + L^2 |w| / 2) L / EI = 100000");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6, "I": 1e-9}], "gravity": [0, 0, -9.81]})"),
                 "gravity: weighs nothing without line_density (kg/m): give it, or leave gravity out, got [0, 0, -9.81]");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "material": {"E": 1e6, "yeoh_C1": 1e5, "nu": 0.45}, "I": 1e-9}]})"),
                 "segments[0].material: give E or yeoh_C1 (with nu), not both");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6, "cross_section": {"width": 0.02, "height": 0.014},
      "chamber": {"shape": "rectangular", "width": 0.03, "height": 0.002, "offset": 0.003}}]})"),
                 "segments[0].chamber: must be narrower than the section's width 0.02 m, got width 0.03 m");
  expect_refused(phstudio("eb-forward", R"({"segments": [{"length": 0.1, "E": 1e6, "cross_section": {"width": 0.02, "height": 0.014},
      "chamber": {"shape": "rectangular", "width": 0.01, "height": 0.012, "offset": 0.003}}]})"),
                 "segments[0].chamber: must stay below the section's height 0.014 m, got top at 0.015 m");
  expect_refused(phstudio("eb-inverse", R"({"control_points": [[0,0,0],[0.05,0,0],[0.1,0,0]],
      "segments": [{"length": 0.1, "E": 4e5, "I": 1e-9, "moment_arm": 1e-7, "pressure_range": [-4e5, 1e5]}]})"),
                 "segments[0].pressure_range[0]: must be finite and above -E = -400000 Pa (the stiffness (E + p) I must stay positive), got -400000");
  expect_refused(phstudio("eb-inverse", R"({"control_points": [[0,0,0],[0.05,0,0],[0.1,0,0]],
      "segments": [{"length": 0.1, "E": 1e6, "I": 1e-9, "moment_arm": 1e-7}], "compensate_load": "yes"})"),
                 "compensate_load: must be true or false, got \"yes\"");
  expect_refused(phstudio("eb-inverse", R"({"control_points": [[0,0,0],[0.05,0,0],[0.12,0,0]],
      "segments": [{"length": 0.1, "E": 1e6, "I": 1e-9, "moment_arm": 1e-7}]})"),
                 "control_points: must equal the segments' total length 0.1 m (to 1e-6 relative), got arc length 0.12 m");
  expect_refused(phstudio("eb-inverse", R"({"control_points": [[0,0,0],[0,0.05,0],[0,0.1,0]],
      "segments": [{"length": 0.1, "E": 1e6, "I": 1e-9, "moment_arm": 1e-7}]})"),
                 "control_points[1]: must lie on the +x axis beyond the base (the clamp's tangent is +x), got [0, 0.05, 0]");
}

}  // namespace

// phstudio grasp on every preset: the summary's numbers checked against the scene's own (the finger
// lengths from the actuator presets, the set point, the pressure ranges), every force held.
TEST(Cli, GraspSummarisesEveryPreset) {
  const std::string dir = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/";
  const char* names[] = {"thumb", "index", "middle"};
  for (const char* preset : {"cap30_sphere", "cap45_sphere", "cap60_sphere", "cap45_flat", "cap50_contour"}) {
    const Outcome r = phstudio("grasp " + dir + "grasps/" + preset + ".json", "");
    ASSERT_EQ(r.code, 0) << preset << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const nlohmann::json scene = nlohmann::json::parse(slurp(dir + "grasps/" + preset + ".json"));
    const double set = scene["control"]["force_setpoint"];
    EXPECT_TRUE(j["holds"].get<bool>()) << preset << " " << j["messages"].dump();
    ASSERT_EQ(j["fingers"].size(), 3u);
    for (int i = 0; i < 3; ++i) {
      const nlohmann::json& f = j["fingers"][i];
      const nlohmann::json act = nlohmann::json::parse(slurp(dir + "actuators/dragonskin_" + names[i] + ".json"));
      double L = 0;
      for (const auto& s : act["segments"]) L += s["length"].get<double>();
      EXPECT_EQ(f["name"], names[i]);
      EXPECT_NEAR(f["length"].get<double>(), L, 1e-12);
      EXPECT_TRUE(f["reachable"].get<bool>());
      EXPECT_LT(f["conformity_error"].get<double>(), 0.03 * L) << preset << " " << names[i];
      EXPECT_GT(f["conformity_error"].get<double>(), 0.0);
      // each finger holds its own set point, chosen with the pressures within [0.5, 2] x force_setpoint
      EXPECT_GE(f["setpoint"].get<double>(), 0.5 * set) << preset << " " << names[i];
      EXPECT_LE(f["setpoint"].get<double>(), 2.0 * set) << preset << " " << names[i];
      EXPECT_NEAR(f["contact_force"].get<double>(), f["setpoint"].get<double>(), 0.1 * f["setpoint"].get<double>()) << preset << " " << names[i];
      ASSERT_EQ(f["pressures"].size(), act["segments"].size());
      for (std::size_t k = 0; k < f["pressures"].size(); ++k) {
        EXPECT_GE(f["pressures"][k].get<double>(), act["segments"][k]["pressure_range"][0].get<double>());
        EXPECT_LE(f["pressures"][k].get<double>(), act["segments"][k]["pressure_range"][1].get<double>());
      }
      EXPECT_TRUE(f["approach"]["converged"].get<bool>());
      EXPECT_GE(f["approach"]["min_clearance"].get<double>(), 0.0);
      // the shape is in the verdict: the bound in metres is the fraction of this finger's length
      EXPECT_NEAR(f["shape_bound"].get<double>(), j["shape_bound"].get<double>() * L, 1e-15);
      EXPECT_LE(f["achieved_error"].get<double>(), f["shape_bound"].get<double>()) << preset << " " << names[i];
      EXPECT_NEAR(f["achieved_error_relative"].get<double>(), f["achieved_error"].get<double>() / L, 1e-15);
      ASSERT_EQ(f["curvature_tracking"].size(), act["segments"].size());
      for (std::size_t k = 0; k < f["curvature_tracking"].size(); ++k) {
        EXPECT_EQ(f["curvature_tracking"][k]["reference"], f["goal_curvature"][k]);
        EXPECT_EQ(f["curvature_tracking"][k]["achieved"], f["bend"][k]);
      }
      EXPECT_TRUE(f["optimum"]["force_met"].get<bool>());
      EXPECT_LE(f["optimum"]["error"].get<double>(), f["optimum"]["start_error"].get<double>());
    }
    EXPECT_EQ(j["mode"], "optimal");
    EXPECT_EQ(j["shape_bound"], 0.05);
    EXPECT_EQ(j["force_band"], 0.1);
  }
}

// grasp-envelope: one JSON line per cap (shape slowest, rim fastest), then the summary, whose counts are
// the lines'; the same rows whatever the number of jobs; refusals name the option.
TEST(Cli, GraspEnvelopeWritesOneLinePerCapAndASummary) {
  const std::string gripper = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grippers/three_finger.json";
  const std::string args = "grasp-envelope " + gripper + " --diameters 0.035:0.05:2 --depths 0.032 --rims 125:135:2 --push 1 --push-direction 90";
  const Outcome a = phstudio(args + " --jobs 2", ""), b = phstudio(args + " --jobs 1", "");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  std::vector<nlohmann::json> lines, other;
  std::istringstream sa(a.out), sb(b.out);
  for (std::string l; std::getline(sa, l);) lines.push_back(nlohmann::json::parse(l));
  for (std::string l; std::getline(sb, l);) other.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(lines.size(), 5u);
  ASSERT_EQ(other.size(), 5u);
  int holds = 0;
  std::map<std::string, int> causes;
  for (int k = 0; k < 4; ++k) {
    const nlohmann::json& r = lines[k];
    EXPECT_EQ(r, other[k]) << "the rows do not depend on the jobs";
    EXPECT_NEAR(r["cap"]["diameter"].get<double>(), k < 2 ? 0.035 : 0.05, 1e-15);
    EXPECT_NEAR(r["cap"]["rim_angle_deg"].get<double>(), k % 2 ? 135.0 : 125.0, 1e-12);
    EXPECT_EQ(r["index"], nlohmann::json::array({0, k / 2, 0, k % 2}));
    EXPECT_EQ(r["holds"].get<bool>(), r["causes"].empty());
    EXPECT_EQ(r["messages"].size(), r["causes"].size());
    EXPECT_EQ(r["rated_load"].size(), 8u);
    holds += r["holds"].get<bool>();
    std::set<std::string> seen;
    for (const auto& c : r["causes"]) seen.insert(c.get<std::string>());
    for (const std::string& c : seen) ++causes[c];
  }
  const nlohmann::json& sum = lines[4]["summary"];
  EXPECT_EQ(sum["caps"], 4);
  EXPECT_EQ(sum["holds"], holds);
  EXPECT_NEAR(sum["hold_rate"].get<double>(), holds / 4.0, 1e-15);
  for (const auto& [c, n] : causes) EXPECT_EQ(sum["by_cause"][c], n) << c;
  EXPECT_EQ(sum["push_direction_deg"], 90.0);
  EXPECT_EQ(sum["jobs"], 2);
  if (holds > 0) {
    ASSERT_EQ(sum["rated_load"].size(), 8u);
    for (std::size_t d = 0; d < 8; ++d) {
      double least = INFINITY;
      for (int k = 0; k < 4; ++k)
        if (lines[k]["holds"].get<bool>()) least = std::min(least, lines[k]["rated_load"][d]["load"].get<double>());
      EXPECT_EQ(sum["rated_load"][d]["load"].get<double>(), least);
    }
  }
  expect_refused(phstudio("grasp-envelope " + gripper + " --diameters 0.03:0.02:3", ""), "--diameters: needs to > from when the count is above 1, got 0.03:0.02:3 (metres)");
  expect_refused(phstudio("grasp-envelope " + gripper + " --shapes cube", ""), "--shapes: 'cube' is not sphere or ellipsoid");
  expect_refused(phstudio("grasp-envelope " + gripper + " --push -1", ""), "--push: '-1' must be a force from 0 to 20 N");
  expect_refused(phstudio("grasp-envelope " + gripper + " --jobs 0", ""), "--jobs: '0' must be a whole number from 1 to 64");
  expect_refused(phstudio("grasp-envelope " + gripper + " --rims", ""), "--rims: needs a value");
  expect_refused(phstudio("grasp-envelope", ""), "grasp-envelope takes one gripper (or grasp scene) file, got 0");
  expect_refused(phstudio("grasp-envelope /nonexistent.json", ""), "cannot read input file '/nonexistent.json'");
}

// control.mode: "thesis" runs 5.5.2's regulation (no optimum in the summary), anything else is refused by name.
TEST(Cli, GraspControlModes) {
  const std::string gripper = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grippers/three_finger.json";
  const std::string scene = R"({"version": 1, "kind": "grasp", "gripper": ")" + gripper + R"(", "cap": {"shape": "sphere", "diameter": 0.045, "depth": 0.032}, "control": {"mode": "thesis", "duration": 4}})";
  const Outcome r = phstudio("grasp", scene);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mode"], "thesis");
  EXPECT_TRUE(j["fingers"][0]["optimum"].is_null());
  std::string bad = scene;
  bad.replace(bad.find("\"thesis\""), 8, "\"best\"");
  expect_refused(phstudio("grasp", bad), "control.mode: must be \"optimal\" (the pressures chosen for the shape under contact) or \"thesis\" (5.5.2's regulation), got \"best\"");
  bad = scene;
  bad.replace(bad.find("\"duration\": 4"), 13, "\"shape_bound\": 0");
  expect_refused(phstudio("grasp", bad), "control.shape_bound: must be from 0.0001 to 1 (a fraction of the finger's length), got 0");
}

// control.setpoints: "equal" holds every finger at force_setpoint, "optimal" (the default) chooses them with
// the pressures (their mean force_setpoint, each within [0.5, 2] x); anything else is refused by name. The
// summary says which, and each finger's set point; --samples has them at every sample.
TEST(Cli, GraspSetpoints) {
  const std::string gripper = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grippers/three_finger.json";
  const auto scene = [&](const std::string& setpoints) {
    return R"({"version": 1, "kind": "grasp", "gripper": ")" + gripper + R"(", "cap": {"shape": "sphere", "diameter": 0.045, "depth": 0.032}, "control": {)" +
           setpoints + R"("duration": 4}})";
  };
  const Outcome equal = phstudio("grasp --samples", scene(R"("setpoints": "equal", )"));
  ASSERT_EQ(equal.code, 0) << equal.err;
  const nlohmann::json e = nlohmann::json::parse(equal.out);
  EXPECT_EQ(e["setpoints"], "equal");
  for (const auto& f : e["fingers"]) EXPECT_EQ(f["setpoint"], 0.5);
  for (const auto& smp : e["samples"]) EXPECT_EQ(smp["setpoint"], nlohmann::json::array({0.5, 0.5, 0.5}));
  const Outcome chosen = phstudio("grasp --samples", scene(""));
  ASSERT_EQ(chosen.code, 0) << chosen.err;
  const nlohmann::json c = nlohmann::json::parse(chosen.out);
  EXPECT_EQ(c["setpoints"], "optimal");
  double mean = 0.0;
  for (const auto& f : c["fingers"]) {
    EXPECT_GE(f["setpoint"].get<double>(), 0.25);
    EXPECT_LE(f["setpoint"].get<double>(), 1.0);
    mean += f["setpoint"].get<double>() / 3;
  }
  EXPECT_NEAR(mean, 0.5, 1e-3 * 0.5);  // the set points ramp together: their mean stays the targets' (0.5 N to 0.1 % / 3)
  EXPECT_NE(c["fingers"][0]["setpoint"], c["fingers"][1]["setpoint"]);
  EXPECT_EQ(c["samples"].back()["setpoint"].size(), 3u);
  expect_refused(phstudio("grasp", scene(R"("setpoints": "balanced", )")),
                 "control.setpoints: must be \"optimal\" (chosen with the pressures, their mean force_setpoint) or \"equal\" (every finger at force_setpoint), got \"balanced\"");
  expect_refused(phstudio("grasp", scene(R"("setpoints": true, )")),
                 "control.setpoints: must be \"optimal\" (chosen with the pressures, their mean force_setpoint) or \"equal\" (every finger at force_setpoint), got true");
}

TEST(Cli, GraspSamplesAndRefusals) {
  const std::string preset = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grasps/cap45_flat.json";
  const Outcome r = phstudio("grasp " + preset + " --samples", "");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["samples"].size(), 81u);  // 8 s every 0.1 s
  EXPECT_NEAR(j["samples"][30]["t"].get<double>(), 3.0, 1e-9);
  EXPECT_EQ(j["samples"][35]["push"][0].get<double>(), -1.0);  // the push, 3 to 4 s
  EXPECT_EQ(j["samples"][45]["push"][0].get<double>(), 0.0);
  expect_refused(phstudio("grasp " + preset + " --bogus", ""), "unknown option '--bogus' (phstudio grasp --help)");
  expect_refused(phstudio("grasp /nonexistent.json", ""), "cannot read input file '/nonexistent.json'");
  expect_refused(phstudio("grasp", R"({"version": 1, "kind": "grasp", "gripper": {"fingers": []}, "cap": {"shape": "sphere", "depth": 0.03, "diameter": 0.04}})"),
                 "gripper.fingers: must be an array of 1 to 8 fingers, got []");
  expect_refused(phstudio("grasp", R"({"version": 1, "kind": "grasp", "gripper": "nowhere.json", "cap": {"shape": "sphere", "depth": 0.03, "diameter": 0.04}})"),
                 "gripper: 'nowhere.json' is not a readable file");
  expect_refused(phstudio("grasp", "{"), "invalid JSON in 'standard input': parse error at line 1, column 2: syntax error while parsing object key - unexpected end of input; expected string literal");
}
