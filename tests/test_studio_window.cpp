// The studio as a user runs it: a real GLFW window on a real X server (xvfb-run), and the EGL headless
// target with no display at all; each driven by --script and checked through --dump-state.
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ui/camera.hpp"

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

// ---- real input events in a real window (issue 20): xdotool under the same Xvfb ------------------------

// Runs the studio in a GLFW window under Xvfb with `--until GO`, and a shell `input` (xdotool commands)
// once it waits; `frames N` in the input waits until the studio has drawn N more frames (its GO.frame
// counter), so each event lands in a frame of its own. $W is the studio's window. Returns the exit code.
int studio_with_input(const std::string& args, const std::string& input, const std::string& state) {
  const std::string dir = temp_dir(), go = dir + "/go";
  for (const char* f : {"", ".ready", ".frame"}) std::filesystem::remove(go + f);
  const std::string sh = dir + "/input.sh";
  std::ofstream(sh) << "set -e\n"
                    << "F=" << go << ".frame\n"
                    << "count() { cat $F 2>/dev/null || echo 0; }\n"
                    << "frames() { n=$(( $(count) + $1 )); while [ \"$(count)\" -lt $n ]; do sleep 0.01; done; }\n"
                    << PHSTUDIO_EXE << " " << args << " --until " << go << " --dump-state " << state << " > " << dir << "/out 2> " << dir << "/err &\n"
                    << "pid=$!\n"
                    << "while [ ! -e " << go << ".ready ]; do kill -0 $pid 2>/dev/null || exit 90; sleep 0.02; done\n"
                    << "W=$(xdotool search --sync --name 'PH Shape Studio' | head -1)\n"
                    << input << "\n"
                    << "touch " << go << "\n"
                    << "wait $pid\n";
  const int status = std::system(("timeout 240 " + kXvfb + " sh " + sh).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kDefault = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json";

ph::ui::Camera camera_of(const json& s) {
  ph::ui::Camera c;
  const json& j = s.at("camera");
  c.target = ph::Vec3(j["target"][0], j["target"][1], j["target"][2]);
  c.distance = j["distance"], c.yaw = j["yaw"], c.pitch = j["pitch"], c.fov_y = j["fov"];
  c.orthographic = s["view"]["orthographic"];
  return c;
}
ph::ui::Vec2 viewport_size(const json& s) { return ph::ui::Vec2(s["view"]["viewport"][2], s["view"]["viewport"][3]); }
std::vector<ph::Vec3> points_of(const json& a) {
  std::vector<ph::Vec3> out;
  for (const json& p : a) out.emplace_back(p[0], p[1], p[2]);
  return out;
}
void expect_same_camera(const json& a, const json& b, const std::string& what) {
  for (const char* k : {"distance", "yaw", "pitch", "fov"}) EXPECT_NEAR(a["camera"][k].get<double>(), b["camera"][k].get<double>(), 1e-12) << what << " " << k;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a["camera"]["target"][k].get<double>(), b["camera"]["target"][k].get<double>(), 1e-12) << what;
}

// The untouched studio, the reference for the runs below (the opening view is deterministic).
const json& baseline() {
  static const json b = [] {
    const std::string state = temp_dir() + "/baseline.json";
    EXPECT_EQ(studio_with_input(kDefault, "frames 2", state), 0);
    return read_json(state);
  }();
  return b;
}

// A click on empty space, a click after the pointer's jump to it (the move and the press in one frame:
// the old bug), and a press with a 3 px motion (inside the 4 px dead zone) leave the camera as it was.
TEST(StudioInput, AClickWithoutMotionLeavesTheCameraUnchanged) {
  const json& b = baseline();
  const int vx = b["view"]["viewport"][0], vy = b["view"]["viewport"][1];
  const std::string e1 = std::to_string(vx + 10) + " " + std::to_string(vy + 10), e2 = std::to_string(vx + 200) + " " + std::to_string(vy + 12);
  const std::string state = temp_dir() + "/click.json";
  ASSERT_EQ(studio_with_input(kDefault,
                              "xdotool mousemove --window $W " + e1 + "; frames 2; xdotool click 1; frames 3\n"
                              "xdotool mousemove --window $W " + e2 + " click 1; frames 3\n"
                              "xdotool mousedown 1; frames 2; xdotool mousemove_relative 3 0; frames 2; xdotool mouseup 1; frames 2",
                              state),
            0);
  const json s = read_json(state);
  expect_same_camera(s, b, "after the clicks");
  EXPECT_EQ(s["planner"]["step"], 0);
}

// A drag on empty space orbits from the press point: 40 px right turns the yaw by -0.008 rad a pixel,
// exactly the 40 px (the dead zone does not eat the start of the motion); 6 px, just past it, orbits.
TEST(StudioInput, ADragOnEmptySpaceOrbitsFromThePress) {
  const json& b = baseline();
  const int vx = b["view"]["viewport"][0], vy = b["view"]["viewport"][1];
  const std::string state = temp_dir() + "/orbit.json";
  ASSERT_EQ(studio_with_input(kDefault,
                              "xdotool mousemove --window $W " + std::to_string(vx + 10) + " " + std::to_string(vy + 10) + "; frames 2\n"
                              "xdotool mousedown 1; frames 2\n"
                              "for i in 1 2 3 4 5 6 7 8; do xdotool mousemove_relative 5 0; frames 1; done\n"
                              "xdotool mouseup 1; frames 2\n"
                              "xdotool mousedown 1; frames 2; xdotool mousemove_relative 0 6; frames 2; xdotool mouseup 1; frames 2",
                              state),
            0);
  const json s = read_json(state);
  EXPECT_NEAR(s["camera"]["yaw"].get<double>(), b["camera"]["yaw"].get<double>() - 0.008 * 40, 1e-9);
  EXPECT_NEAR(s["camera"]["pitch"].get<double>(), b["camera"]["pitch"].get<double>() + 0.008 * 6, 1e-9);
  EXPECT_NEAR(s["camera"]["distance"].get<double>(), b["camera"]["distance"].get<double>(), 1e-12);
}

// One wheel notch up zooms by 0.88 towards the cursor: the point under it (in the plane through the
// orbit centre) keeps its pixel; one notch down undoes it exactly.
TEST(StudioInput, AWheelNotchZoomsTowardsTheCursorByABoundedFactor) {
  const json& b = baseline();
  const int vx = b["view"]["viewport"][0], vy = b["view"]["viewport"][1];
  const ph::ui::Vec2 px(180, 250);  // in the viewport, off its centre
  const std::string at = std::to_string(vx + int(px.x())) + " " + std::to_string(vy + int(px.y()));
  const std::string in = temp_dir() + "/wheel_in.json", back = temp_dir() + "/wheel_back.json";
  ASSERT_EQ(studio_with_input(kDefault, "xdotool mousemove --window $W " + at + "; frames 2; xdotool click 4; frames 3", in), 0);
  ASSERT_EQ(studio_with_input(kDefault, "xdotool mousemove --window $W " + at + "; frames 2; xdotool click 4; frames 3; xdotool click 5; frames 3", back), 0);
  const json s = read_json(in);
  const ph::ui::Camera c0 = camera_of(b), c1 = camera_of(s);
  EXPECT_NEAR(c1.distance / c0.distance, 0.88, 1e-12);
  const ph::ui::Vec2 vp = viewport_size(b);
  const ph::Vec3 fixed = ph::ui::drag_target(c0, c0.target, px, vp).value();
  EXPECT_LT((ph::ui::project(c1, fixed, vp).value() - px).norm(), 1e-6) << "the point under the cursor moved";
  EXPECT_GT((c1.target - c0.target).norm(), 1e-6) << "the zoom went to the orbit centre, not the cursor";
  expect_same_camera(read_json(back), b, "a notch in and out");
}

// F frames the arm (at least 300 px long at 1280 x 800); Home brings the whole scene into view; the
// opening view has the arm at least 100 px long and the target inside the view.
TEST(StudioInput, FFramesTheArmAndHomeTheScene) {
  const json& b = baseline();
  const ph::ui::Vec2 vp = viewport_size(b);
  const auto inside = [&](const ph::ui::Camera& c, const ph::Vec3& p) {
    const std::optional<ph::ui::Vec2> q = ph::ui::project(c, p, vp);
    return q && q->x() >= 0 && q->x() <= vp.x() && q->y() >= 0 && q->y() <= vp.y();
  };
  const std::vector<ph::Vec3> gl = points_of(b["gl_polygon"]);
  const ph::Vec3 target(b["scene"]["target"]["point"][0], b["scene"]["target"]["point"][1], b["scene"]["target"]["point"][2]);
  EXPECT_GE(ph::ui::projected_length(camera_of(b), gl, vp), 100.0);
  EXPECT_TRUE(inside(camera_of(b), target));
  const std::string f = temp_dir() + "/key_f.json", home = temp_dir() + "/key_home.json";
  ASSERT_EQ(studio_with_input(kDefault, "xdotool mousemove --window $W 640 400; frames 2; xdotool key f; frames 3", f), 0);
  ASSERT_EQ(studio_with_input(kDefault, "xdotool mousemove --window $W 640 400; frames 2; xdotool key f; frames 3; xdotool key Home; frames 3", home), 0);
  const double framed = ph::ui::projected_length(camera_of(read_json(f)), gl, vp);
  std::printf("the default preset's arm: %.0f px at the opening, %.0f px after F\n", ph::ui::projected_length(camera_of(b), gl, vp), framed);
  EXPECT_GE(framed, 300.0);
  const json h = read_json(home);
  EXPECT_TRUE(inside(camera_of(h), target));
  for (const json& o : h["scene"]["obstacles"]) EXPECT_TRUE(inside(camera_of(h), ph::Vec3(o["center"][0], o["center"][1], o["center"][2])));
  EXPECT_LT(ph::ui::projected_length(camera_of(h), gl, vp), framed);
}

// Shortcut letters typed into a text field (the File menu's path) do not act: no planner step, no view
// change; the same N outside a field steps the planner. Quick taps are all seen (the key queue): each
// down for 25 ms, often within one frame, and 25 ms apart (GLFW takes a release followed within 20 ms
// by a press of the same key for the X server's auto-repeat).
TEST(StudioInput, AShortcutTypedInATextFieldDoesNotAct) {
  const json& b = baseline();
  const std::string typed = temp_dir() + "/typed.json", taps = temp_dir() + "/taps.json";
  ASSERT_EQ(studio_with_input(kDefault,
                              "xdotool mousemove --window $W 18 9 click 1; frames 3\n"
                              "xdotool mousemove --window $W 120 36 click 1; frames 3\n"
                              "xdotool type --delay 0 'nr1f'; frames 12",
                              typed),
            0);
  const json s = read_json(typed);
  EXPECT_TRUE(s["view"]["text_input"].get<bool>()) << "the click did not focus the path field";
  EXPECT_EQ(s["planner"]["step"], 0);
  expect_same_camera(s, b, "typing in a field");
  ASSERT_EQ(studio_with_input(kDefault, "xdotool mousemove --window $W 640 400; frames 2; xdotool key --delay 50 n n n n n; frames 14", taps), 0);
  const json t = read_json(taps);
  EXPECT_FALSE(t["view"]["text_input"].get<bool>());
  EXPECT_EQ(t["planner"]["step"], 5) << "five quick taps of N";
}

// The timeline with real keys (issue 21): after a run of 40 steps scrubbed to step 20, Right, Right,
// Left in the 3D view show step 21; the same Left typed into a text field (the File menu's path) moves
// its cursor, not the playhead; Space plays from the step shown (along the timeline) and Space pauses.
TEST(StudioInput, ArrowKeysStepTheTimelineAndSpacePlays) {
  const std::string script = temp_dir() + "/timeline_script.json", arrows = temp_dir() + "/arrows.json", field = temp_dir() + "/arrows_field.json",
                    space = temp_dir() + "/space.json";
  std::ofstream(script) << json::array({{{"action", "play"}, {"steps", 40}}, {{"action", "scrub"}, {"step", 20}}}).dump();
  const std::string args = kDefault + " --script " + script;
  ASSERT_EQ(studio_with_input(args, "xdotool mousemove --window $W 640 400; frames 2; xdotool key Right; frames 3; xdotool key Right; frames 3; xdotool key Left; frames 3", arrows), 0);
  const json a = read_json(arrows);
  EXPECT_EQ(a["planner"]["playhead"], 21);
  EXPECT_EQ(a["planner"]["timeline_steps"], 40);
  ASSERT_EQ(studio_with_input(args,
                              "xdotool mousemove --window $W 18 9 click 1; frames 3\n"
                              "xdotool mousemove --window $W 120 36 click 1; frames 3\n"
                              "xdotool key Left; frames 3; xdotool key Left; frames 3; xdotool key Right; frames 3",
                              field),
            0);
  const json f = read_json(field);
  EXPECT_TRUE(f["view"]["text_input"].get<bool>()) << "the click did not focus the path field";
  EXPECT_EQ(f["planner"]["playhead"], 20);
  ASSERT_EQ(studio_with_input(args, "xdotool mousemove --window $W 640 400; frames 2; xdotool key space; frames 30; xdotool key space; frames 3", space), 0);
  const json p = read_json(space);
  EXPECT_FALSE(p["planner"]["playing"].get<bool>());
  EXPECT_GT(p["planner"]["playhead"].get<int>(), 20);
  EXPECT_GT(p["planner"]["playback"]["sim_s"].get<double>(), 0.0);
}

// The scrubber under the view reaches the start (issue 21 review: a float slider over t could not show
// step -1): a real drag (xdotool) from its middle past its left end shows the start (playhead -1, no step),
// past its right end the last step; the timeline is kept either way. (At 1280x800 the bar under the view
// spans x 447-782 at y 760, from the screenshot.)
TEST(StudioInput, TheScrubberReachesTheStartAndTheEnd) {
  const std::string script = temp_dir() + "/scrubber_script.json", left = temp_dir() + "/scrub_left.json", right = temp_dir() + "/scrub_right.json";
  std::ofstream(script) << json::array({{{"action", "play"}, {"steps", 40}}, {{"action", "scrub"}, {"step", 20}}}).dump();
  const std::string args = kDefault + " --script " + script;
  const auto drag = [](int to) {
    return "xdotool mousemove --window $W 615 760; frames 3; xdotool mousedown 1; frames 3; xdotool mousemove --window $W " + std::to_string((615 + to) / 2) +
           " 760; frames 3; xdotool mousemove --window $W " + std::to_string(to) + " 760; frames 3; xdotool mouseup 1; frames 3";
  };
  ASSERT_EQ(studio_with_input(args, drag(250), left), 0);
  const json l = read_json(left);
  EXPECT_EQ(l["planner"]["playhead"], -1);
  EXPECT_EQ(l["planner"]["timeline_steps"], 40);
  EXPECT_EQ(l["planner"]["shown_t"], 0.0);
  ASSERT_EQ(studio_with_input(args, drag(930), right), 0);
  const json r = read_json(right);
  EXPECT_EQ(r["planner"]["playhead"], 39);
  EXPECT_EQ(r["planner"]["timeline_steps"], 40);
}

// HiDPI: --ui-scale 2 draws the UI twice as large (the menu bar, so the viewport's top, doubles).
TEST(StudioInput, TheUiScalesForHiDpi) {
  const json& b = baseline();
  EXPECT_EQ(b["view"]["ui_scale"], 1.0);  // Xvfb's content scale
  const std::string state = temp_dir() + "/scaled.json";
  ASSERT_EQ(studio_with_input(kDefault + " --ui-scale 2", "frames 2", state), 0);
  const json s = read_json(state);
  EXPECT_EQ(s["view"]["ui_scale"], 2.0);
  EXPECT_NEAR(s["view"]["viewport"][1].get<double>(), 2.0 * b["view"]["viewport"][1].get<double>(), 1.0);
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

// F12 and --screenshot (issue 20): an opaque PNG by default, every alpha 255, also under the influence
// shells (whose blending took it down to 0.55 before); --transparent: the 3D view's background alpha 0
// and the arm opaque; --screenshot-scale 2: twice the width and height.
TEST(StudioHeadless, ScreenshotsAreOpaqueByDefaultTransparentOnRequestAndTwiceAsLarge) {
  const std::string scene = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json";
  const auto shoot = [&](const std::string& name, const std::string& extra, int& w, int& h) {
    const std::string png = temp_dir() + "/" + name + ".png", state = temp_dir() + "/" + name + ".json";
    EXPECT_EQ(studio("env -u DISPLAY -u WAYLAND_DISPLAY", scene + " --headless --size 640x400 --screenshot " + png + " " + extra,
                     json::array({{{"action", "frames"}, {"count", 1}}}), state),
              0)
        << name;
    int n = 0;
    unsigned char* px = stbi_load(png.c_str(), &w, &h, &n, 4);
    std::vector<unsigned char> out;
    if (px) out.assign(px, px + 4 * w * h), stbi_image_free(px);
    return out;
  };
  int w = 0, h = 0;
  const std::vector<unsigned char> opaque = shoot("opaque", "", w, h);
  ASSERT_EQ(opaque.size(), 4u * 640 * 400);
  EXPECT_EQ(w, 640);
  int not_opaque = 0;
  for (std::size_t i = 3; i < opaque.size(); i += 4) not_opaque += opaque[i] != 255;
  EXPECT_EQ(not_opaque, 0);
  const std::vector<unsigned char> clear = shoot("transparent", "--transparent", w, h);
  ASSERT_EQ(clear.size(), 4u * 640 * 400);
  int zero = 0, full = 0;
  for (std::size_t i = 3; i < clear.size(); i += 4) zero += clear[i] == 0, full += clear[i] == 255;
  EXPECT_GT(zero, 640 * 400 / 10) << "the 3D view's background";
  EXPECT_GT(full, 640 * 400 / 10) << "the panels and the arm";
  const std::vector<unsigned char> big = shoot("twice", "--screenshot-scale 2", w, h);
  EXPECT_EQ(w, 1280);
  EXPECT_EQ(h, 800);
  not_opaque = 0;
  for (std::size_t i = 3; i < big.size(); i += 4) not_opaque += big[i] != 255;
  EXPECT_EQ(not_opaque, 0);
  EXPECT_EQ(studio("env -u DISPLAY", "--headless --screenshot-scale 3", json::array(), temp_dir() + "/bad.json"), 2);
}

// The run's logs exported from the studio (headless, File > Export run log's script action) are what
// phstudio plan writes for the same scene: the CSV byte for byte; the JSON Lines byte for byte but for
// the summary's planning_time (the CLI's wall clock of its steps, which the studio does not time).
TEST(StudioHeadless, ExportedRunLogsAreThePlanCommands) {
  const std::string scene = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json", d = temp_dir();
  const json script = json::array({{{"action", "play"}, {"steps", 2000}}, {{"action", "scrub"}, {"time", 1.0}},
                                   {{"action", "export_logs"}, {"file", d + "/studio.csv"}}, {{"action", "export_logs"}, {"file", d + "/studio.jsonl"}}});
  ASSERT_EQ(studio("env -u DISPLAY -u WAYLAND_DISPLAY", scene + " --headless", script, d + "/export.json"), 0);
  EXPECT_EQ(read_json(d + "/export.json")["message"].get<std::string>().rfind("wrote " + d + "/studio.jsonl (", 0), 0u);
  ASSERT_EQ(std::system((std::string(PHSTUDIO_EXE) + " plan " + scene + " --format csv > " + d + "/cli.csv").c_str()), 0);
  ASSERT_EQ(std::system((std::string(PHSTUDIO_EXE) + " plan " + scene + " > " + d + "/cli.jsonl").c_str()), 0);
  const auto slurp = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  const std::string sc = slurp(d + "/studio.csv"), cc = slurp(d + "/cli.csv");
  EXPECT_GT(std::count(cc.begin(), cc.end(), '\n'), 100);
  EXPECT_EQ(sc, cc);
  std::istringstream sj(slurp(d + "/studio.jsonl")), cj(slurp(d + "/cli.jsonl"));
  std::string a, b;
  int lines = 0;
  while (std::getline(cj, b)) {
    ASSERT_TRUE(std::getline(sj, a)) << "line " << lines;
    if (b.rfind("{\"summary\"", 0) == 0) {
      json cli = json::parse(b), st = json::parse(a);
      EXPECT_TRUE(cli["summary"].contains("planning_time"));
      EXPECT_FALSE(st["summary"].contains("planning_time"));
      cli["summary"].erase("planning_time");
      EXPECT_EQ(st, cli);
      EXPECT_TRUE(cli["summary"]["reached"].get<bool>());
    } else {
      EXPECT_EQ(a, b) << "line " << lines;
    }
    ++lines;
  }
  EXPECT_FALSE(std::getline(sj, a));
}

// Real-time playback on the headless target: played at 1x (concave_trap: 18.8 s of run) for 1500 frames,
// the playback's accounting is exact whatever the machine's speed: the simulated time the frames' wall
// time owed (1x: the wall time itself, by the studio's own frame clock) is what it simulated plus what it
// chose not to (frames past kMaxFrameWall, steps a frame's 33 ms budget did not hold, the rest when the run
// ended) plus the remainder carried (under one dt); so sim + dropped is the wall time within one dt, to
// round-off. The achieved factor sim / wall depends on the machine and is only printed.
TEST(StudioHeadless, PlaybackAtOneXAccountsForTheWallTime) {
  const std::string scene = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/concave_trap.json", state = temp_dir() + "/realtime.json";
  const json script = json::array({{{"action", "speed"}, {"value", 1}}, {{"action", "play"}}, {{"action", "frames"}, {"count", 1500}}});
  ASSERT_EQ(studio("env -u DISPLAY -u WAYLAND_DISPLAY", scene + " --headless --size 640x400", script, state), 0);
  const json st = read_json(state);
  const json p = st["planner"]["playback"];
  const double wall = p["wall_s"].get<double>(), sim = p["sim_s"].get<double>(), owed = p["owed_s"].get<double>();
  const double dropped = p["dropped_s"].get<double>(), carry = p["carry_s"].get<double>();
  const double dt = st["scene"]["planner"]["dt"].get<double>();
  std::printf("[ measured ] 1x playback: %.3f s simulated, %.3f s dropped over %.3f s of frames (factor %.4f)\n", sim, dropped, wall, sim / wall);
  ASSERT_GT(wall, 0.0);
  EXPECT_GT(sim, 0.0);
  EXPECT_GE(dropped, 0.0);
  EXPECT_GE(carry, 0.0);
  EXPECT_LT(carry, dt);
  EXPECT_NEAR(owed, wall, 1e-12 * wall + 1e-12);  // 1x: owed is the wall time
  EXPECT_NEAR(sim + dropped + carry, owed, 1e-9 * owed);  // the identity, to round-off
  EXPECT_NEAR(sim + dropped, wall, dt);
}

// The status bar at a narrow width (issue 20): the newest message, cut with "..." to what fits, the whole
// of it in the log; at a wide one the same message whole. (A save to a folder that does not exist: its
// "cannot write ..." message; the script stops there with exit 2, after the frame that shows it.)
TEST(StudioHeadless, TheStatusBarElidesALongMessageAtANarrowWidth) {
  const std::string bad = "/nonexistent_folder_of_the_status_bar_test/a_scene_file_with_a_long_name.json";
  const json script = json::array({{{"action", "save_scene"}, {"file", bad}}});
  const auto bar = [&](const std::string& size, json& state) {
    const std::string png = temp_dir() + "/status_" + size + ".png", out = temp_dir() + "/status_" + size + ".json";
    EXPECT_EQ(studio("env -u DISPLAY -u WAYLAND_DISPLAY", "--headless --size " + size + " --screenshot " + png, script, out), 2);
    state = read_json(out);
    return state["status_bar"].get<std::string>();
  };
  json narrow, wide;
  const std::string cut = bar("480x320", narrow), whole = bar("1900x320", wide);
  const std::string message = "cannot write " + bad;
  EXPECT_EQ(narrow["message"], message);
  ASSERT_GE(cut.size(), 3u);
  EXPECT_EQ(cut.substr(cut.size() - 3), "...") << cut;
  const std::size_t bar_at = cut.find("| cannot");  // the figures, then the message
  ASSERT_NE(bar_at, std::string::npos) << cut;
  const std::string head = cut.substr(bar_at + 2, cut.size() - bar_at - 5);
  EXPECT_EQ(message.rfind(head, 0), 0u) << cut;
  EXPECT_LT(head.size(), message.size());
  EXPECT_EQ(narrow["log"].back()["text"], message) << "the log has the whole text";
  EXPECT_EQ(narrow["log"].back()["severity"], "error");
  EXPECT_NE(whole.find("| " + message), std::string::npos) << whole;
  EXPECT_NE(whole.substr(whole.size() - 3), "...") << whole;
}

// Numbers typed with real key events into the Scene panel's fields (xdotool in the GLFW window): obstacle
// 0's radius 0.8 and influence 0.33, each taken on Enter, are the doubles those digits name, and the
// scene as written (--dump-state's scene: the scene writer) has those digits, never 0.800000011920929.
TEST(StudioInput, TypedNumbersAreStoredAndWrittenExactly) {
  const json& b = baseline();
  ASSERT_TRUE(b.contains("fields") && b["fields"].contains("radius (m)") && b["fields"].contains("influence (m)")) << b["fields"].dump();
  const auto centre = [&](const char* label) {
    const json& r = b["fields"][label];
    return std::to_string(int(0.5 * (r[0].get<double>() + r[2].get<double>()))) + " " + std::to_string(int(0.5 * (r[1].get<double>() + r[3].get<double>())));
  };
  const auto type = [](const std::string& text) {
    std::string s;
    for (char c : text) s += std::string("xdotool key ") + (c == '.' ? "period" : std::string(1, c)) + "; frames 2\n";
    return s + "xdotool keydown Return; frames 2; xdotool keyup Return; frames 3\n";
  };
  const std::string state = temp_dir() + "/typed.json";
  ASSERT_EQ(studio_with_input(kDefault,
                              "xdotool mousemove --window $W " + centre("radius (m)") + "; frames 2; xdotool click 1; frames 3\n" + type("0.8") +
                                  "xdotool mousemove --window $W " + centre("influence (m)") + "; frames 2; xdotool click 1; frames 3\n" + type("0.33"),
                              state),
            0);
  const json s = read_json(state);
  const json& o = s["scene"]["obstacles"][0];
  EXPECT_EQ(o["radius"].get<double>(), 0.8) << o.dump();
  EXPECT_EQ(o["influence"].get<double>(), 0.33) << o.dump();
  std::ifstream f(state);
  std::stringstream text;
  text << f.rdbuf();
  EXPECT_NE(text.str().find("\"radius\": 0.8,"), std::string::npos);
  EXPECT_NE(text.str().find("\"influence\": 0.33"), std::string::npos);
  EXPECT_EQ(text.str().find("0.800000011920929"), std::string::npos);
  EXPECT_EQ(s["undo_depth"].get<int>(), b["undo_depth"].get<int>() + 2) << "one undoable edit a field";
}

// Standard text editing in a field, with real keys: Ctrl+A selects the field's whole text, so what is
// typed next replaces it (without it, "1" then "0.7" would read 10.7), and BackSpace edits it.
// Ctrl+A is held across frames, as a hand holds it. A chord sent in one go (xdotool key ctrl+a: every
// event within one frame) was missed now and then (the field kept its "1": 10.75, in about 3 of 5 full
// window-test runs), so the test was flaky; why the studio misses so fast a chord is not known.
TEST(StudioInput, CtrlASelectsAFieldsTextAndTypingReplacesIt) {
  const json& b = baseline();
  ASSERT_TRUE(b.contains("fields") && b["fields"].contains("radius (m)")) << b["fields"].dump();
  const json& r = b["fields"]["radius (m)"];
  const std::string centre = std::to_string(int(0.5 * (r[0].get<double>() + r[2].get<double>()))) + " " + std::to_string(int(0.5 * (r[1].get<double>() + r[3].get<double>())));
  const auto keys = [](const std::string& text) {
    std::string s;
    for (char c : text) s += std::string("xdotool key ") + (c == '.' ? "period" : std::string(1, c)) + "; frames 2\n";
    return s;
  };
  const std::string state = temp_dir() + "/ctrl_a.json";
  ASSERT_EQ(studio_with_input(kDefault,
                              "xdotool mousemove --window $W " + centre + "; frames 2; xdotool click 1; frames 3\n" + keys("1") +
                                  "xdotool keydown ctrl; frames 2; xdotool keydown a; frames 2; xdotool keyup a; frames 2; xdotool keyup ctrl; frames 2\n" + keys("0.79") + "xdotool key BackSpace; frames 2\n" + keys("5") +
                                  "xdotool keydown Return; frames 2; xdotool keyup Return; frames 3\n",
                              state),
            0);
  const json s = read_json(state);
  EXPECT_EQ(s["scene"]["obstacles"][0]["radius"].get<double>(), 0.75) << s["scene"]["obstacles"][0].dump();
}

// File > Export video... with real clicks (xdotool under Xvfb): File, the menu's item, the dialog's file and
// fps fields (Ctrl+A held, the text typed, Return), Start, and Cancel. On a run of 40 steps (dt 0.05 s:
// t = 0 to 1.95 s), 10 fps gives ceil(1.95 * 10) + 1 = 21 frames: Start writes them all at the dialog's
// 1280x720 (ffprobe). At 240 fps the export has 469 frames, a few a UI frame, so a Cancel clicked three
// frames after Start finds it running: it stops it, and neither the file nor its .part is left. Where to
// click is the last run's --dump-state "fields" (the layout is the same from run to run).
TEST(StudioInput, ExportVideoStartsAndCancelsWithRealClicks) {
  const std::string script = temp_dir() + "/video_play.json";
  std::ofstream(script) << json::array({{{"action", "play"}, {"steps", 40}}}).dump();
  const std::string args = kDefault + " --script " + script;
  const auto at = [](const json& s, const char* name) {
    const json& f = s["fields"];
    EXPECT_TRUE(f.contains(name)) << name << " not drawn: " << f.dump();
    if (!f.contains(name)) return std::string("0 0");
    const json& r = f[name];
    return std::to_string(int(0.5 * (r[0].get<double>() + r[2].get<double>()))) + " " + std::to_string(int(0.5 * (r[1].get<double>() + r[3].get<double>())));
  };
  const auto click = [](const std::string& where) { return "xdotool mousemove --window $W " + where + "; frames 2; xdotool click 1; frames 3\n"; };
  const auto retype = [&](const std::string& where, const std::string& text) {
    return click(where) + "xdotool keydown ctrl; frames 2; xdotool keydown a; frames 2; xdotool keyup a; frames 2; xdotool keyup ctrl; frames 2\n" +
           "xdotool type --delay 40 '" + text + "'; frames 3; xdotool keydown Return; frames 2; xdotool keyup Return; frames 3\n";
  };
  const std::string s0 = temp_dir() + "/video_0.json", s1 = temp_dir() + "/video_1.json";
  ASSERT_EQ(studio_with_input(args, click(at(baseline(), "File")), s0), 0);  // the menu open as the state is written
  const std::string open = click(at(baseline(), "File")) + click(at(read_json(s0), "Export video..."));
  ASSERT_EQ(studio_with_input(args, open, s1), 0);
  const json dialog = read_json(s1);
  const std::string file = temp_dir() + "/dialog.mp4";
  for (const std::string& f : {file, file + ".part", file + ".part.log"}) std::filesystem::remove(f);
  const std::string fill = open + retype(at(dialog, "file"), file);
  // Start, to the end
  const std::string s2 = temp_dir() + "/video_2.json";
  ASSERT_EQ(studio_with_input(args, fill + retype(at(dialog, "fps"), "10") + click(at(dialog, "Start")) +
                                        "i=0; while [ ! -e " + file + " ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i+1)); done; frames 3\n",
                              s2),
            0);
  const json done = read_json(s2);
  ASSERT_TRUE(done.contains("video")) << "Start made no export";
  EXPECT_EQ(done["video"]["state"], "finished") << done["video"].dump();
  EXPECT_EQ(done["video"]["total"], 21);
  EXPECT_EQ(done["video"]["done"], 21);
  FILE* p = popen(("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width,height -of csv=p=0 '" + file + "'").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[128] = "";
  if (!std::fgets(line, sizeof line, p)) line[0] = 0;
  pclose(p);
  EXPECT_EQ(std::string(line), "1280,720,21\n");
  std::filesystem::remove(file);
  // Start at 240 fps, then Cancel: where Cancel is drawn comes from a run written while the export runs
  const std::string fast = fill + retype(at(dialog, "fps"), "240") + click(at(dialog, "Start"));
  const std::string s3 = temp_dir() + "/video_3.json", s4 = temp_dir() + "/video_4.json";
  ASSERT_EQ(studio_with_input(args, fast, s3), 0);
  const json running = read_json(s3);
  ASSERT_EQ(running["video"]["state"], "running") << running["video"].dump();
  EXPECT_EQ(running["video"]["total"], 469);
  ASSERT_EQ(studio_with_input(args, fast + click(at(running, "Cancel")) + "frames 3\n", s4), 0);
  const json cancelled = read_json(s4);
  EXPECT_EQ(cancelled["video"]["state"], "cancelled") << cancelled["video"].dump();
  EXPECT_LT(cancelled["video"]["done"].get<int>(), 469);
  for (const std::string& f : {file, file + ".part", file + ".part.log"}) EXPECT_FALSE(std::filesystem::exists(f)) << f;
}

// A phone-sized display (under 720 px) draws the side panels as a drawer over the 3D view, which keeps
// the whole width; from 720 px they are columns beside it (each min(340, 28 % of the width)).
TEST(StudioHeadless, ANarrowDisplayHasTheSidePanelsAsADrawerOverTheView) {
  const auto viewport_width = [&](const std::string& size) {
    const std::string state = temp_dir() + "/drawer_" + size + ".json";
    EXPECT_EQ(studio("env -u DISPLAY -u WAYLAND_DISPLAY", "--headless --size " + size, json::array({{{"action", "frames"}, {"count", 1}}}), state), 0) << size;
    return read_json(state)["view"]["viewport"][2].get<int>();
  };
  EXPECT_EQ(viewport_width("390x844"), 390);
  EXPECT_EQ(viewport_width("719x600"), 719);
  EXPECT_EQ(viewport_width("720x600"), static_cast<int>(720 - 2 * (0.28f * 720)));  // the columns' 201.6 px each
  EXPECT_EQ(viewport_width("1280x800"), 1280 - 2 * 340);
}

// Tooltips with a real hover (xdotool): obstacle 0's radius field's tooltip lies beside the field, not on
// it, and inside the window; the Gripper window's 3D view's long tooltip is wrapped to fit the window.
TEST(StudioInput, TooltipsSitBesideTheirControlInsideTheWindow) {
  const json& b = baseline();
  const json& r = b["fields"]["radius (m)"];
  const std::string at = std::to_string(int(0.5 * (r[0].get<double>() + r[2].get<double>()))) + " " + std::to_string(int(0.5 * (r[1].get<double>() + r[3].get<double>())));
  const auto check = [](const json& s, const std::string& what) {
    ASSERT_FALSE(s["tooltip"].is_null()) << what << ": no tooltip shown";
    const json& t = s["tooltip"]["rect"];
    const json& i = s["tooltip"]["item"];
    EXPECT_GE(t[0].get<double>(), 0.0) << what;
    EXPECT_GE(t[1].get<double>(), 0.0) << what;
    EXPECT_LE(t[2].get<double>(), 1280.0) << what;
    EXPECT_LE(t[3].get<double>(), 800.0) << what;
    const bool overlaps = t[0] < i[2] && i[0] < t[2] && t[1] < i[3] && i[1] < t[3];
    EXPECT_FALSE(overlaps) << what << ": " << s["tooltip"].dump();
  };
  const std::string field = temp_dir() + "/tip_field.json";
  ASSERT_EQ(studio_with_input(kDefault, "xdotool mousemove --window $W " + at + "; frames 3; xdotool mousemove_relative 1 0; frames 40", field), 0);
  check(read_json(field), "the radius field");
  EXPECT_EQ(read_json(field)["tooltip"]["item"], r) << "the tooltip describes the field hovered";
  const std::string grasp = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/grasps/cap45_sphere.json", view = temp_dir() + "/tip_gripper.json";
  ASSERT_EQ(studio_with_input(grasp, "xdotool mousemove --window $W 300 350; frames 3; xdotool mousemove_relative 1 1; frames 40", view), 0);
  const json g = read_json(view);
  check(g, "the Gripper window's view");
  EXPECT_LT(g["tooltip"]["rect"][2].get<double>() - g["tooltip"]["rect"][0].get<double>(), 1280.0 * 0.6) << "wrapped";
}

// A click on the status bar opens the message log; a second closes it (real clicks, xdotool).
TEST(StudioInput, AClickOnTheStatusBarOpensTheMessageLog) {
  const json& b = baseline();
  EXPECT_FALSE(b["log_open"].get<bool>());
  const std::string once = temp_dir() + "/log_once.json", twice = temp_dir() + "/log_twice.json";
  const std::string bar = "xdotool mousemove --window $W 640 792; frames 3; xdotool mousedown 1; frames 2; xdotool mouseup 1; frames 3\n";
  ASSERT_EQ(studio_with_input(kDefault, bar, once), 0);
  EXPECT_TRUE(read_json(once)["log_open"].get<bool>());
  ASSERT_EQ(studio_with_input(kDefault, bar + bar, twice), 0);
  EXPECT_FALSE(read_json(twice)["log_open"].get<bool>());
}

// A real drag of GL point 3 (xdotool under Xvfb, issue 20): press on it in the opened scene, move 40 px
// right in 8 frames, release. Returns the opened state, the state after, and the handle's distance from
// the cursor (px).
struct RealPointDrag {
  json before, after;
  double off = 0.0;
};
RealPointDrag real_point_drag(const std::string& scene, const json& before, const std::string& name) {
  const int vx = before["view"]["viewport"][0], vy = before["view"]["viewport"][1];
  const ph::ui::Camera c = camera_of(before);
  const ph::ui::Vec2 vp = viewport_size(before);
  const ph::ui::Vec2 p0 = ph::ui::project(c, points_of(before["gl_polygon"])[3], vp).value();
  const std::string at = std::to_string(vx + int(std::lround(p0.x()))) + " " + std::to_string(vy + int(std::lround(p0.y())));
  const std::string state = temp_dir() + "/" + name + ".json";
  EXPECT_EQ(studio_with_input(scene,
                              "xdotool mousemove --window $W " + at + "; frames 2\n"
                              "xdotool mousedown 1; frames 2\n"
                              "for i in 1 2 3 4 5 6 7 8; do xdotool mousemove_relative 5 0; frames 1; done\n"
                              "frames 2; xdotool mouseup 1; frames 2",
                              state),
            0);
  RealPointDrag r;
  r.before = before, r.after = read_json(state);
  const ph::ui::Vec2 cursor(std::lround(p0.x()) + 40.0, std::lround(p0.y()));
  r.off = (ph::ui::project(c, points_of(r.after["gl_polygon"])[3], vp).value() - cursor).norm();
  std::printf("real drag of GL point 3 (%s): the handle %.2f px from the cursor; reason: '%s'; max curvature %.3g 1/m, branch %d -> %d of %d\n",
              name.c_str(), r.off, r.after["drag_reason"].get<std::string>().c_str(), before["max_curvature"].get<double>(), before["branch"].get<int>(),
              r.after["branch"].get<int>(), r.after["branches"].get<int>());
  return r;
}

// On the default preset the handle ends within 3 px of the cursor (it is reachable: no reason excuses
// it); the length stays L, the camera does not move.
TEST(StudioInput, ARealDragKeepsTheHandleUnderTheCursor) {
  const json& b = baseline();
  const RealPointDrag d = real_point_drag(kDefault, b, "point_drag");
  expect_same_camera(d.after, b, "a handle drag does not orbit");
  EXPECT_LE(d.off, 3.0) << "reason: " << d.after["drag_reason"];
  EXPECT_GT((points_of(d.after["gl_polygon"])[3] - points_of(b["gl_polygon"])[3]).norm(), 0.0) << "the point moved";
  EXPECT_NEAR(d.after["length"].get<double>(), d.after["prescribed_length"].get<double>(), 1e-9);
}

// The default preset's opening arm is nearly straight (kappa L = 0.04): there the septics of its polygon
// cluster around the straight one (docs/gl.md, "nearly straight arms") and the branch index, the nearest
// of them in energy order, is no identity. On a bent arm (kappa L > 0.1, checked) a real drag keeps the
// branch index: the drag is continuous (drag_shape) and never picks another.
TEST(StudioInput, ARealDragOfABentArmKeepsItsBranch) {
  const std::string scene = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/cbha_table.json", opened = temp_dir() + "/bent_opened.json";
  ASSERT_EQ(studio_with_input(scene, "frames 2", opened), 0);
  const json b = read_json(opened);
  ASSERT_GT(b["max_curvature"].get<double>() * b["prescribed_length"].get<double>(), 0.1) << "the preset's arm is bent";
  const RealPointDrag d = real_point_drag(scene, b, "bent_drag");
  EXPECT_GT((points_of(d.after["gl_polygon"])[3] - points_of(b["gl_polygon"])[3]).norm(), 0.0) << "the point moved";
  EXPECT_EQ(d.after["branch"], b["branch"]);
  EXPECT_NEAR(d.after["length"].get<double>(), d.after["prescribed_length"].get<double>(), 1e-9);
}

// The tip direction ring, dragged for real: 30 px up in 6 frames turns the tip's tangent with the tip
// point held (to 1e-6 L, drag_shape's "reached": 1e-3 px here) and the length L; the camera does not move.
TEST(StudioInput, ARealDragOfTheTipRingTurnsTheTip) {
  const json& b = baseline();
  const int vx = b["view"]["viewport"][0], vy = b["view"]["viewport"][1];
  const ph::ui::Camera c = camera_of(b);
  const ph::ui::Vec2 vp = viewport_size(b);
  const std::vector<ph::Vec3> h = points_of(json::array({b["tip_direction_handle"]}));
  const ph::ui::Vec2 p0 = ph::ui::project(c, h[0], vp).value();
  const std::string at = std::to_string(vx + int(std::lround(p0.x()))) + " " + std::to_string(vy + int(std::lround(p0.y())));
  const std::string state = temp_dir() + "/ring_drag.json";
  ASSERT_EQ(studio_with_input(kDefault,
                              "xdotool mousemove --window $W " + at + "; frames 2\n"
                              "xdotool mousedown 1; frames 2\n"
                              "for i in 1 2 3 4 5 6; do xdotool mousemove_relative 0 -5; frames 1; done\n"
                              "frames 2; xdotool mouseup 1; frames 2",
                              state),
            0);
  const json s = read_json(state);
  expect_same_camera(s, b, "a ring drag does not orbit");
  const double L = s["prescribed_length"].get<double>();
  const ph::Vec3 t0 = points_of(json::array({b["tip_direction"]}))[0], t1 = points_of(json::array({s["tip_direction"]}))[0];
  const ph::Vec3 tip0 = points_of(json::array({b["tip"]}))[0], tip1 = points_of(json::array({s["tip"]}))[0];
  std::printf("ring drag: the tip turned %.3f rad, moved %.3g m; reason '%s'\n", std::acos(std::clamp(t0.dot(t1), -1.0, 1.0)), (tip1 - tip0).norm(),
              s["drag_reason"].get<std::string>().c_str());
  EXPECT_GT(std::acos(std::clamp(t0.dot(t1), -1.0, 1.0)), 0.05);
  EXPECT_LT((tip1 - tip0).norm(), 1e-6 * L) << s["drag_reason"];
  EXPECT_NEAR(s["length"].get<double>(), L, 1e-9);
}

// File > Copy camera / Paste camera with real keys (issue 21) through GLFW's clipboard (the X selection,
// under Xvfb): Ctrl+Shift+C copies the opening camera (the log's "copied the camera: ..." is its JSON
// exactly), the front view (key 1) changes it, Ctrl+Shift+V gives the opening camera back bit for bit.
TEST(StudioInput, CopyAndPasteCameraWithRealKeysThroughGlfwsClipboard) {
  const json& b = baseline();
  const std::string out = temp_dir() + "/camera_keys.json", front = temp_dir() + "/camera_front.json";
  // each key down and up in a frame of its own, the modifiers held around the letter (xdotool's key
  // chord sends all six events at once)
  const auto chord = [](const std::string& letter) {
    return "xdotool keydown ctrl; frames 2; xdotool keydown shift; frames 2; xdotool keydown " + letter + "; frames 2; xdotool keyup " + letter +
           "; frames 2; xdotool keyup shift; frames 2; xdotool keyup ctrl; frames 2; ";
  };
  ASSERT_EQ(studio_with_input(kDefault, "xdotool mousemove --window $W 640 400; frames 2; " + chord("c") + "xdotool key 1; frames 3", front), 0);
  EXPECT_NE(read_json(front)["camera"], b["camera"]);  // the front view is another camera
  ASSERT_EQ(studio_with_input(kDefault, "xdotool mousemove --window $W 640 400; frames 2; " + chord("c") + "xdotool key 1; frames 3; " + chord("v"), out), 0);
  const json s = read_json(out);
  EXPECT_EQ(s["camera"], b["camera"]);
  EXPECT_FALSE(s["view"]["orthographic"].get<bool>());
  std::string copied;
  for (const json& e : s["log"])
    if (e["text"].get<std::string>().rfind("copied the camera: ", 0) == 0) copied = e["text"].get<std::string>().substr(19);
  ASSERT_FALSE(copied.empty()) << s["log"].dump();
  EXPECT_EQ(json::parse(copied), b["camera"]);
  EXPECT_EQ(s["message"], "pasted the camera");
}

}  // namespace
