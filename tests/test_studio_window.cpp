// The studio as a user runs it: a real GLFW window on a real X server (xvfb-run), and the EGL headless
// target with no display at all; each driven by --script and checked through --dump-state.
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

using nlohmann::json;

std::string temp_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/phstudio_window_XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  return dir;
}

json read_json(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return json::parse(ss.str());
}

// Runs the studio under `prefix` (xvfb-run, or env -u DISPLAY) with a script; returns the exit code.
int studio(const std::string& prefix, const std::string& args, const json& script, const std::string& state) {
  const std::string s = temp_dir() + "/script.json";
  std::ofstream(s) << script.dump();
  const std::string cmd = prefix + " " + PHSTUDIO_EXE + " " + args + " --script " + s + " --dump-state " + state + " > " + temp_dir() +
                          "/out 2> " + temp_dir() + "/err";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kXvfb = "xvfb-run -a -s \"-screen 0 1280x800x24\"";

std::vector<std::string> presets() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes"))
    if (e.path().extension() == ".json") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Every preset opens in a real window; a scripted tip drag (the IKM) moves the tip by what was asked
// and keeps the length at L.
TEST(StudioWindow, EveryPresetOpensAndADragKeepsTheLength) {
  const std::vector<std::string> all = presets();
  ASSERT_GE(all.size(), 7u);
  for (const std::string& p : all) {
    const double L = read_json(p)["robot"]["length"].get<double>();
    const std::string before = temp_dir() + "/before.json", after = temp_dir() + "/after.json";
    ASSERT_EQ(studio(kXvfb, p, json::array({{{"action", "frames"}, {"count", 1}}}), before), 0) << p;
    const json b = read_json(before);
    EXPECT_EQ(b["platform"], "glfw") << p;
    const json by = {-0.05 * L, 0.06 * L, 0.0};
    ASSERT_EQ(studio(kXvfb, p, json::array({{{"action", "drag"}, {"point", 5}, {"by", by}}}), after), 0) << p;
    const json a = read_json(after);
    EXPECT_NEAR(a["length"].get<double>(), a["prescribed_length"].get<double>(), 1e-9) << p;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a["tip"][k].get<double>(), b["tip"][k].get<double>() + by[k].get<double>(), 1e-9) << p << " " << k;
    EXPECT_EQ(a["message"], "") << p;
  }
}

// The default scene played in the window: the planner drives the base until the tip reaches the target.
TEST(StudioWindow, APlannerRunReachesTheTarget) {
  const std::string state = temp_dir() + "/played.json";
  ASSERT_EQ(studio(kXvfb, std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json",
                   json::array({{{"action", "play"}, {"steps", 2000}}, {{"action", "frames"}, {"count", 2}}}), state),
            0);
  const json s = read_json(state);
  EXPECT_TRUE(s["planner"]["reached"].get<bool>());
  EXPECT_LE(s["tip_error"].get<double>(), 1e-3);
  EXPECT_NEAR(s["length"].get<double>(), 0.33, 1e-9);
}

// No display at all: the same frames through EGL surfaceless, written as a PNG of the asked size that
// is not blank (the 3D view and the panels differ from the clear colour).
TEST(StudioHeadless, RendersWithoutADisplay) {
  const std::string png = temp_dir() + "/headless.png", state = temp_dir() + "/headless.json";
  ASSERT_EQ(studio("env -u DISPLAY -u WAYLAND_DISPLAY", "--size 640x400", json::array({{{"action", "screenshot"}, {"file", png}}}), state), 0);
  EXPECT_EQ(read_json(state)["platform"], "egl-surfaceless");
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(png.c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 400);
  int differing = 0;
  for (int i = 0; i < w * h; ++i)
    if (std::abs(px[3 * i] - px[0]) + std::abs(px[3 * i + 1] - px[1]) + std::abs(px[3 * i + 2] - px[2]) > 30) ++differing;
  stbi_image_free(px);
  EXPECT_GT(differing, w * h / 10);
}

TEST(StudioHeadless, BadScriptsAndOptionsExitTwoWithOneLine) {
  const std::string state = temp_dir() + "/bad.json";
  EXPECT_EQ(studio("env -u DISPLAY", "--headless", json::array({{{"action", "teleport"}}}), state), 2);
  std::ifstream f(temp_dir() + "/err");
  std::string line, rest;
  std::getline(f, line);
  EXPECT_NE(line.find("script[0].action"), std::string::npos) << line;
  EXPECT_FALSE(std::getline(f, rest));
  EXPECT_EQ(studio("env -u DISPLAY", "--headless --size 10x10", json::array(), state), 2);
  // a well-formed action that cannot be applied stops the script with exit 2, naming it
  EXPECT_EQ(studio("env -u DISPLAY", "--headless", json::array({{{"action", "move_obstacle"}, {"index", 50}, {"to", {0, 0, 0}}}}), state), 2);
  std::ifstream g(temp_dir() + "/err");
  std::getline(g, line);
  EXPECT_EQ(line, "phstudio: --script: script[0] (move_obstacle): move_obstacle: no obstacle 50 (the scene has 3)");
}

// The Gripper window's envelope, scripted: a two-cap sweep computed to the end (the script waits), the
// map drawn in the Envelope tab (each cell its verdict's colour), then a cell opened as a click would:
// the dumped state has every cell's verdict, the cap now the cell's, and the marker on it.
TEST(StudioHeadless, TheGripperEnvelopeMapsASweepAndOpensACell) {
  const std::string src = PHSTUDIO_SOURCE_DIR;
  const std::string scene = temp_dir() + "/short_grasp.json", png = temp_dir() + "/envelope.png", before = temp_dir() + "/fingers.png";
  json g = read_json(src + "/assets/grasps/cap45_sphere.json");
  g["gripper"] = src + "/assets/grippers/three_finger.json";
  g["control"]["duration"] = 4.0;  // a short regulation, no push: each cap's grasp well under 2 s
  g.erase("push");
  std::ofstream(scene) << g.dump();
  const json script = json::array({
      {{"action", "grasp"}, {"request", "open"}, {"file", scene}},
      {{"action", "frames"}, {"count", 2}},
      {{"action", "screenshot"}, {"file", before}},
      {{"action", "grasp"}, {"request", "envelope"}, {"sweep", {{"diameters", {38, 50, 2}}, {"depths", 32}, {"rims", 130}, {"push", 0}}}, {"wait", true}},
      {{"action", "grasp"}, {"request", "open_cell"}, {"cell", {0, 0, 0, 0}}},
      {{"action", "frames"}, {"count", 2}},
      {{"action", "screenshot"}, {"file", png}}});
  const std::string state = temp_dir() + "/envelope.json";
  ASSERT_EQ(studio("env -u DISPLAY -u WAYLAND_DISPLAY", "--headless --size 1200x800", script, state), 0);
  const json s = read_json(state);
  const json& e = s["gripper"]["envelope"];
  EXPECT_EQ(e["state"], "done");
  ASSERT_EQ(e["cells"].size(), 2u);
  int holds = 0;
  for (const json& c : e["cells"]) {
    EXPECT_NE(c["verdict"], "pending");
    EXPECT_EQ(c["verdict"] == "holds", c["holds"].get<bool>());
    holds += c["holds"].get<bool>();
  }
  EXPECT_EQ(e["holds"], holds);
  EXPECT_EQ(e["current"], 0);  // the opened cell
  EXPECT_EQ(s["gripper"]["cap"]["diameter"], 0.038);
  EXPECT_EQ(s["gripper"]["cap"]["depth"], 0.032);
  EXPECT_LT(s["gripper"]["time"].get<double>(), 0.5) << "opening a cell restarts the grasp (the clock a few frames in)";
  // the map's cells in their verdicts' colours: holds green, a failure its cause's; more of them than
  // on the Fingers tab before
  const auto count = [](const std::string& path, int r, int gr, int b) {
    int w = 0, h = 0, n = 0, k = 0;
    unsigned char* px = stbi_load(path.c_str(), &w, &h, &n, 3);
    if (!px) return -1;
    for (int i = 0; i < w * h; ++i)
      if (std::abs(px[3 * i] - r) + std::abs(px[3 * i + 1] - gr) + std::abs(px[3 * i + 2] - b) <= 30) ++k;
    stbi_image_free(px);
    return k;
  };
  ASSERT_GE(holds, 1) << e.dump();  // the 38 and 50 mm caps at 32 mm without a push: the gripper's range
  EXPECT_GT(count(png, 70, 185, 95), count(before, 70, 185, 95) + 1500 * holds);
}

}  // namespace
