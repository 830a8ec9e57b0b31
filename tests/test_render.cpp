// Headless rendering (issue 7): `phstudio render` with EGL surfaceless and no X server, against golden
// images of every preset (tests/golden/cases.txt; `make update-golden` regenerates them), semantic
// checks on rendered frames, and proof that a wrong render fails the comparison.
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

using nlohmann::json;

const std::string kSource = PHSTUDIO_SOURCE_DIR;

std::string temp_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/phstudio_render_XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  return dir;
}

int render(const std::string& scene, const std::string& out, const std::string& extra) {
  const std::string cmd = "env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(PHSTUDIO_EXE) + " render " + scene + " --out " + out +
                          " --size 320x240 --panels off " + extra + " > /dev/null 2> " + temp_dir() + "/err";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return &rgb[3 * (static_cast<std::size_t>(y) * w + x)]; }
};

Image load(const std::string& path) {
  Image im;
  int n = 0;
  unsigned char* p = stbi_load(path.c_str(), &im.w, &im.h, &n, 3);
  if (!p) return im;
  im.rgb.assign(p, p + 3 * im.w * im.h);
  stbi_image_free(p);
  return im;
}

// The comparison. A pixel is wrong when no pixel of the other image within one pixel of it has
// nearly its colour (sum of channel differences <= 60): rasterisers differ by sub-pixel edge
// placement and rounding, which this tolerates, while a moved curve, a missing obstacle or another
// colour map changes whole runs of pixels. Wrong pixels beyond 0.1 % of the image fail.
struct Comparison {
  int wrong = 0, total = 0;
  Image diff;  // wrong pixels red on a darkened copy of the expectation
  bool ok() const { return wrong <= total / 1000; }
};

Comparison compare(const Image& expect, const Image& actual) {
  Comparison c;
  c.total = expect.w * expect.h;
  if (expect.w != actual.w || expect.h != actual.h || expect.rgb.empty()) {
    c.wrong = c.total;
    return c;
  }
  c.diff = expect;
  const auto near = [&](const Image& a, int x, int y, const Image& b) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = std::clamp(x + dx, 0, b.w - 1), v = std::clamp(y + dy, 0, b.h - 1);
        int d = 0;
        for (int k = 0; k < 3; ++k) d += std::abs(a.at(x, y)[k] - b.at(u, v)[k]);
        if (d <= 60) return true;
      }
    return false;
  };
  for (int y = 0; y < expect.h; ++y)
    for (int x = 0; x < expect.w; ++x) {
      unsigned char* px = &c.diff.rgb[3 * (static_cast<std::size_t>(y) * expect.w + x)];
      if (!near(expect, x, y, actual) || !near(actual, x, y, expect)) {
        ++c.wrong;
        px[0] = 255, px[1] = 0, px[2] = 0;
      } else {
        for (int k = 0; k < 3; ++k) px[k] /= 3;
      }
    }
  return c;
}

struct Case {
  std::string name, scene, view;
  int steps;
};

std::vector<Case> cases() {
  std::ifstream f(kSource + "/tests/golden/cases.txt");
  std::vector<Case> out;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    Case c;
    in >> c.name >> c.scene >> c.view >> c.steps;
    out.push_back(c);
  }
  return out;
}

// Every preset, two views and step counts each, against its golden image; on failure the actual and
// the diff images are written next to the expectation.
TEST(Render, GoldenImagesOfEveryPreset) {
  const std::vector<Case> all = cases();
  ASSERT_GE(all.size(), 14u);
  for (const Case& c : all) {
    const std::string golden = kSource + "/tests/golden/" + c.name + ".png", actual = kSource + "/tests/golden/" + c.name + ".actual.png";
    ASSERT_EQ(render(kSource + "/assets/scenes/" + c.scene + ".json", actual, "--view " + c.view + " --steps " + std::to_string(c.steps)), 0) << c.name;
    const Comparison r = compare(load(golden), load(actual));
    if (r.ok()) {
      std::remove(actual.c_str());
      std::remove((kSource + "/tests/golden/" + c.name + ".diff.png").c_str());
    } else {
      stbi_write_png((kSource + "/tests/golden/" + c.name + ".diff.png").c_str(), r.diff.w, r.diff.h, 3, r.diff.rgb.data(), r.diff.w * 3);
    }
    EXPECT_TRUE(r.ok()) << c.name << ": " << r.wrong << " of " << r.total << " pixels differ; see tests/golden/" << c.name << ".actual.png and .diff.png";
  }
}

json scene_json(const std::string& name) {
  std::ifstream f(kSource + "/assets/scenes/" + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  return json::parse(ss.str());
}

// A deliberately wrong render fails: the arm's base moved by 3 cm (a shifted curve), an obstacle taken
// away, each against the unchanged golden image.
TEST(Render, AWrongRenderFailsTheComparison) {
  const Image golden = load(kSource + "/tests/golden/three_obstacles_iso_0.png");
  json shifted = scene_json("three_obstacles"), missing = scene_json("three_obstacles");
  shifted["robot"]["base"]["point"][1] = 0.03;
  missing["obstacles"].erase(2);
  for (const auto& [what, scene] : {std::pair{"shifted", shifted}, std::pair{"missing", missing}}) {
    const std::string path = temp_dir() + "/" + what + ".json", png = temp_dir() + "/" + what + ".png";
    std::ofstream(path) << scene.dump();
    ASSERT_EQ(render(path, png, "--view iso --steps 0"), 0);
    const Comparison r = compare(golden, load(png));
    EXPECT_FALSE(r.ok()) << what << ": only " << r.wrong << " pixels differ";
  }
  // ...while the same scene rendered again passes (the renderer is deterministic)
  const std::string again = temp_dir() + "/again.png";
  ASSERT_EQ(render(kSource + "/assets/scenes/three_obstacles.json", again, "--view iso --steps 0"), 0);
  EXPECT_EQ(compare(golden, load(again)).wrong, 0);
}

// Independent of golden files: where the scene says things are, the frame shows them. The target
// marker is green at its projected pixel (where the tip's handle does not cover it); every sample of the curve projects inside the bounding box
// of its projected control points (the convex hull property of Bezier curves) and lands on a drawn
// pixel, not the background.
TEST(Render, SemanticChecksOnRenderedFrames) {
  for (const char* scene : {"three_obstacles", "cbha_table", "finger_two"}) {
    for (const char* view : {"iso", "top"}) {
      const std::string png = temp_dir() + "/sem.png", meta = temp_dir() + "/sem.json";
      ASSERT_EQ(render(kSource + "/assets/scenes/" + scene + ".json", png, std::string("--view ") + view + " --meta " + meta), 0);
      const Image im = load(png);
      std::ifstream f(meta);
      std::stringstream ss;
      ss << f.rdbuf();
      const json m = json::parse(ss.str());
      ASSERT_EQ(im.w, 320);
      const unsigned char* bg = im.at(0, 0);
      // the target: green dominates at its pixel
      ASSERT_TRUE(m["target"].is_array());
      const int tx = static_cast<int>(std::lround(m["target"][0].get<double>())), ty = static_cast<int>(std::lround(m["target"][1].get<double>()));
      // (unless the tip is on the target: its handle, drawn on top, 0.025 L in radius, covers the marker)
      const json& tip = m["control_points"].back();
      const bool under_tip = std::hypot(tip[0].get<double>() - m["target"][0].get<double>(), tip[1].get<double>() - m["target"][1].get<double>()) < 12.0;
      if (tx >= 0 && ty >= 0 && tx < im.w && ty < im.h && !under_tip) {
        const unsigned char* t = im.at(tx, ty);
        EXPECT_GT(t[1], t[0] + 40) << scene << " " << view;
        EXPECT_GT(t[1], t[2] + 40) << scene << " " << view;
      }
      double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
      for (const json& p : m["control_points"]) {
        x0 = std::min(x0, p[0].get<double>()), x1 = std::max(x1, p[0].get<double>());
        y0 = std::min(y0, p[1].get<double>()), y1 = std::max(y1, p[1].get<double>());
      }
      int drawn = 0, inside = 0, n = 0;
      for (const json& p : m["curve"]) {
        const double x = p[0].get<double>(), y = p[1].get<double>();
        ++n;
        if (x >= x0 - 1 && x <= x1 + 1 && y >= y0 - 1 && y <= y1 + 1) ++inside;
        const int u = static_cast<int>(std::lround(x)), v = static_cast<int>(std::lround(y));
        if (u < 0 || v < 0 || u >= im.w || v >= im.h) continue;
        int d = 0;
        for (int k = 0; k < 3; ++k) d += std::abs(im.at(u, v)[k] - bg[k]);
        if (d > 30) ++drawn;
      }
      EXPECT_EQ(inside, n) << scene << " " << view;
      EXPECT_EQ(drawn, n) << scene << " " << view;  // the tube (or a handle over it) covers its own centreline
    }
  }
}

TEST(Render, RefusesBadOptionsAndSaysWhenEglIsMissing) {
  EXPECT_EQ(render(kSource + "/assets/scenes/three_obstacles.json", temp_dir() + "/x.png", "--view diagonal"), 2);
  EXPECT_EQ(render("/nonexistent.json", temp_dir() + "/x.png", ""), 2);
  // no EGL vendor library at all: a clear message and exit 1, never a crash
  const std::string cmd = "env -u DISPLAY __EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json " + std::string(PHSTUDIO_EXE) + " render " + kSource +
                          "/assets/scenes/three_obstacles.json --out " + temp_dir() + "/y.png > /dev/null 2> " + temp_dir() + "/egl_err";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream f(temp_dir() + "/egl_err");
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line.rfind("phstudio: render: EGL is unavailable: ", 0), 0u) << line;
}

}  // namespace

namespace {

// Pixels within `tol` (sum of channel differences) of a colour.
int count_colour(const Image& im, int r, int g, int b, int tol = 40) {
  int n = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) {
      const unsigned char* p = im.at(x, y);
      if (std::abs(p[0] - r) + std::abs(p[1] - g) + std::abs(p[2] - b) <= tol) ++n;
    }
  return n;
}

json run_studio_script(const std::string& script, const std::string& extra = "") {
  const std::string s = temp_dir() + "/grasp_script.json", state = temp_dir() + "/grasp_state.json";
  std::ofstream(s) << script;
  const std::string cmd = "env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(PHSTUDIO_EXE) + " " + extra + " --headless --size 1000x700 --script " + s +
                          " --dump-state " + state + " > /dev/null 2> " + temp_dir() + "/err";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream f(state);
  std::stringstream ss;
  ss << f.rdbuf();
  return json::parse(ss.str());
}

}  // namespace

// The Gripper window on a real headless frame: the three fingers in their colours and the cap's lines
// are drawn while it is open, far more of each than the arm's view alone shows once it is closed; the
// script's push reaches the model.
TEST(Render, TheGripperWindowShowsTheFingersAndTheCap) {
  const std::string open = temp_dir() + "/grip_open.png", closed = temp_dir() + "/grip_closed.png";
  const json st = run_studio_script(R"([{"action": "grasp", "request": "open", "file": ")" + kSource + R"(/assets/grasps/cap45_sphere.json"},
    {"action": "grasp", "request": "seek", "time": 3.0}, {"action": "frames", "count": 2}, {"action": "screenshot", "file": ")" + open + R"("},
    {"action": "grasp", "request": "push", "force": [-1.5, 0, 0]}, {"action": "grasp", "request": "seek", "time": 100},
    {"action": "grasp", "request": "close"},
    {"action": "frames", "count": 2}, {"action": "screenshot", "file": ")" + closed + R"("}])");
  ASSERT_TRUE(st["gripper"]["loaded"].get<bool>());
  EXPECT_TRUE(st["gripper"]["pushed"].get<bool>());
  // the seek ran the regulation to its end, which the push at 2.26 s (3 s less the approach) extended past 8 s
  EXPECT_NEAR(st["gripper"]["time"].get<double>(), st["gripper"]["computed_until"].get<double>(), 1e-9);
  EXPECT_GE(st["gripper"]["computed_until"].get<double>() - st["gripper"]["approach_time"].get<double>(), 8.0 - 1e-9);
  EXPECT_TRUE(st["gripper"]["summary"]["holds"].get<bool>()) << st["gripper"]["summary"]["messages"].dump();
  const Image a = load(open), b = load(closed);
  ASSERT_EQ(a.w, 1000);
  ASSERT_EQ(b.w, 1000);
  const int colours[4][3] = {{240, 150, 60}, {70, 200, 190}, {170, 120, 240}, {205, 175, 135}};  // thumb, index, middle, the cap
  for (const auto& c : colours) {
    EXPECT_GT(count_colour(a, c[0], c[1], c[2]), count_colour(b, c[0], c[1], c[2]) + 150) << c[0] << "," << c[1] << "," << c[2];
  }
}

// A grasp scene given to the studio opens in the Gripper window; a broken one is refused on one line.
TEST(Render, TheStudioOpensAGraspSceneInTheGripperWindow) {
  const json st = run_studio_script(R"([{"action": "frames", "count": 1}])", kSource + "/assets/grasps/cap45_flat.json");
  EXPECT_TRUE(st["gripper"]["loaded"].get<bool>());
  EXPECT_EQ(st["gripper"]["summary"]["name"], "A flat 45 mm cap");
  const std::string bad = temp_dir() + "/bad_grasp.json";
  std::ofstream(bad) << R"({"version": 1, "kind": "grasp", "gripper": "no_such_gripper.json", "cap": {"shape": "sphere", "diameter": 0.04, "depth": 0.03}})";
  const int status = std::system(("env -u DISPLAY " + std::string(PHSTUDIO_EXE) + " --headless " + bad + " > /dev/null 2> " + temp_dir() + "/err").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream f(temp_dir() + "/err");
  std::string line;
  std::getline(f, line);
  EXPECT_NE(line.find("/no_such_gripper.json' is not a readable file"), std::string::npos) << line;  // relative to the scene's folder
}
