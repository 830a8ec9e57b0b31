// Pictures for papers (issue 21): a camera as JSON reproduces a figure exactly (render --camera, the
// studio's --camera, Copy camera / Paste camera, --dump-state's camera), and render and the studio's
// screenshots at 1x, 2x and 4x, refused above the GL's largest framebuffer. Headless (EGL, llvmpipe).
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

using nlohmann::json;

const std::string kSource = PHSTUDIO_SOURCE_DIR;
const std::string kScene = kSource + "/assets/scenes/three_obstacles.json";

std::string temp_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/phstudio_camera_XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  return dir;
}

// Runs phstudio with `args` (no display); the exit code, and stderr's text in `err`.
int phstudio(const std::string& args, std::string* err = nullptr) {
  const std::string e = temp_dir() + "/err";
  const int status = std::system(("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(PHSTUDIO_EXE) + " " + args + " > /dev/null 2> " + e).c_str());
  if (err) {
    std::ifstream f(e);
    std::stringstream ss;
    ss << f.rdbuf();
    *err = ss.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

json read_json(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return json::parse(ss.str());
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgba;
  const unsigned char* at(int x, int y) const { return &rgba[4 * (static_cast<std::size_t>(y) * w + x)]; }
};

Image load(const std::string& path) {
  Image im;
  int n = 0;
  unsigned char* p = stbi_load(path.c_str(), &im.w, &im.h, &n, 4);
  if (p) im.rgba.assign(p, p + 4 * static_cast<std::size_t>(im.w) * im.h), stbi_image_free(p);
  return im;
}

// A render of the scene: the PNG and its --meta.
Image render(const std::string& name, const std::string& extra, json* meta = nullptr, const std::string& scene = kScene) {
  const std::string png = temp_dir() + "/" + name + ".png", m = temp_dir() + "/" + name + ".meta.json";
  std::string err;
  EXPECT_EQ(phstudio("render " + scene + " --out " + png + " --meta " + m + " " + extra, &err), 0) << name << ": " << err;
  if (meta) *meta = read_json(m);
  return load(png);
}

// Pixels whose colour differs at all (RGB), of two images of one size.
int differing(const Image& a, const Image& b) {
  if (a.w != b.w || a.h != b.h) return -1;
  int n = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4) n += a.rgba[i] != b.rgba[i] || a.rgba[i + 1] != b.rgba[i + 1] || a.rgba[i + 2] != b.rgba[i + 2];
  return n;
}

// The mean absolute difference per RGB channel (0-255) of two images of one size.
double mean_difference(const Image& a, const Image& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4)
    for (int c = 0; c < 3; ++c) s += std::abs(a.rgba[i + c] - b.rgba[i + c]);
  return s / (3.0 * a.w * a.h);
}

// An image averaged over k x k blocks (the box filter that takes a kx picture back to 1x).
Image downsample(const Image& im, int k) {
  Image out;
  out.w = im.w / k, out.h = im.h / k;
  out.rgba.assign(4 * static_cast<std::size_t>(out.w) * out.h, 0);
  for (int y = 0; y < out.h; ++y)
    for (int x = 0; x < out.w; ++x)
      for (int c = 0; c < 4; ++c) {
        int s = 0;
        for (int v = 0; v < k; ++v)
          for (int u = 0; u < k; ++u) s += im.at(k * x + u, k * y + v)[c];
        out.rgba[4 * (static_cast<std::size_t>(y) * out.w + x) + c] = static_cast<unsigned char>((s + k * k / 2) / (k * k));
      }
  return out;
}

const std::string kRender = " --size 320x240 --panels off";
// A camera nobody frames: odd digits, off the studio's presets.
const char* kCamera = R"({"target": [0.412345678901234, -0.0987654321, 0.2718281828], "distance": 1.61803398875, "yaw": 0.5772156649, "pitch": 0.6180339887, "fov": 0.7853981634})";

// The issue's round trip: a camera JSON rendered (A); the studio given that camera, its camera copied
// (Copy camera's text in the status bar, and --dump-state's camera) and rendered again (B, C); pasted into
// a studio that opened on its own view and copied out (D). Every image is A's pixels exactly; the
// texts are the camera's numbers exactly. A different camera (the yaw 0.02 rad off, the pitch, the
// orthographic flag) changes the picture, so the comparison can fail.
TEST(RenderCamera, ACameraRoundTripsThroughTheStudioToTheSameImage) {
  const std::string cam0 = write("cam0.json", kCamera);
  json meta_a;
  const Image a = render("a", kRender + " --camera " + cam0, &meta_a);
  ASSERT_EQ(a.w, 320);
  EXPECT_EQ(meta_a["camera"], json::parse(kCamera));  // the camera used is the one given, bit for bit
  // the studio (headless, its own 1280x800 frame with panels) opened with --camera, then Copy camera
  const std::string script = write("copy.json", R"([{"action": "frames", "count": 2}, {"action": "copy_camera"}])");
  ASSERT_EQ(phstudio(kScene + " --headless --camera " + cam0 + " --script " + script + " --dump-state " + temp_dir() + "/st.json"), 0);
  const json st = read_json(temp_dir() + "/st.json");
  const std::string message = st["message"].get<std::string>(), prefix = "copied the camera: ";
  ASSERT_EQ(message.rfind(prefix, 0), 0u) << message;
  const std::string copied = message.substr(prefix.size());
  EXPECT_EQ(json::parse(copied), json::parse(kCamera));
  EXPECT_EQ(st["camera"], json::parse(kCamera));
  const Image b = render("b", kRender + " --camera " + write("cam1.json", copied));
  const Image c = render("c", kRender + " --camera " + write("cam2.json", st["camera"].dump()));
  EXPECT_EQ(differing(a, b), 0);
  EXPECT_EQ(differing(a, c), 0);
  EXPECT_EQ(a.rgba, b.rgba);
  // Paste camera into a studio on its opening view (the script's text: the menu's code), then copied out
  const std::string paste = write("paste.json", json::array({{{"action", "frames"}, {"count", 2}}, {{"action", "paste_camera"}, {"text", kCamera}},
                                                             {{"action", "frames"}, {"count", 1}}, {{"action", "copy_camera"}}})
                                                    .dump());
  ASSERT_EQ(phstudio(kScene + " --headless --script " + paste + " --dump-state " + temp_dir() + "/st2.json"), 0);
  const json st2 = read_json(temp_dir() + "/st2.json");
  EXPECT_EQ(st2["camera"], json::parse(kCamera));
  const Image d = render("d", kRender + " --camera " + write("cam3.json", st2["message"].get<std::string>().substr(prefix.size())));
  EXPECT_EQ(differing(a, d), 0);
  // other cameras, other pictures: 0.02 rad of yaw or pitch, or the same numbers orthographic
  json other = json::parse(kCamera);
  other["yaw"] = other["yaw"].get<double>() + 0.02;
  const int yaw_px = differing(a, render("e", kRender + " --camera " + write("cam4.json", other.dump())));
  other = json::parse(kCamera);
  other["pitch"] = other["pitch"].get<double>() + 0.02;
  const int pitch_px = differing(a, render("f", kRender + " --camera " + write("cam5.json", other.dump())));
  other = json::parse(kCamera);
  other["orthographic"] = true;
  const int ortho_px = differing(a, render("g", kRender + " --camera " + write("cam6.json", other.dump())));
  std::printf("a 0.02 rad yaw changes %d px, a 0.02 rad pitch %d px, orthographic %d px of %d\n", yaw_px, pitch_px, ortho_px, a.w * a.h);
  EXPECT_GT(yaw_px, a.w * a.h / 100);  // the arm, the obstacles and the grid move: more than 1 % of the pixels
  EXPECT_GT(pitch_px, a.w * a.h / 100);
  EXPECT_GT(ortho_px, a.w * a.h / 100);
}

// A plane view (orthographic, framed by the studio for its own viewport) copied from the studio renders
// as render's meta says it used: the same camera text, "orthographic": true.
TEST(RenderCamera, APlaneViewCopiedFromTheStudioKeepsItsProjection) {
  const std::string script = write("front.json", R"([{"action": "frames", "count": 2}, {"action": "view", "preset": "front"}, {"action": "copy_camera"}])");
  ASSERT_EQ(phstudio(kScene + " --headless --script " + script + " --dump-state " + temp_dir() + "/front_st.json"), 0);
  const json st = read_json(temp_dir() + "/front_st.json");
  ASSERT_TRUE(st["camera"].value("orthographic", false)) << st["camera"].dump();
  EXPECT_TRUE(st["view"]["orthographic"].get<bool>());
  json meta;
  const Image a = render("front_a", kRender + " --camera " + write("front_cam.json", st["camera"].dump()), &meta);
  EXPECT_EQ(meta["camera"], st["camera"]);
  const Image b = render("front_b", kRender + " --camera " + write("front_cam2.json", meta["camera"].dump()));
  EXPECT_EQ(differing(a, b), 0);
}

// Bad camera files: exit 2 and one line naming the file, the field, the value and the reason (render and
// the studio alike); --view with --camera is refused.
TEST(RenderCamera, BadCameraFilesExit2WithOneLine) {
  const std::string out = " --out " + temp_dir() + "/bad.png";
  struct Case {
    std::string text, says;
  };
  const std::vector<Case> cases = {
      {R"({"target": [0, 0, 0], "distance": 0, "yaw": 0, "pitch": 0, "fov": 0.7})", "camera.distance: must be > 0 m (the eye's distance from the target), got 0"},
      {R"({"target": [0, 0, 0], "distance": 1, "yaw": 0, "pitch": -1.5707963, "fov": 0.7})", "camera.pitch: must be within the camera's"},
      {R"({"target": [0, 0, 0], "distance": 1, "yaw": 0, "pitch": 0, "fov": 3.2})", "camera.fov: must be within [0.01, 3] rad"},
      {R"({"target": [0, 0], "distance": 1, "yaw": 0, "pitch": 0, "fov": 0.7})", "camera.target: must be an array of 3 numbers"},
      {R"({"target": [0, 0, 0], "distance": 1, "pitch": 0, "fov": 0.7})", "camera.yaw: is required"},
      {R"({"target": [0, 0, 0], "distance": 1, "yaw": 1e400, "pitch": 0, "fov": 0.7})", "number overflow"},
      {R"({"target": [0, 0, 0], )", "invalid JSON"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string file = write("bad" + std::to_string(k++) + ".json", c.text);
    for (const std::string& cmd : {"render " + kScene + out + " --camera " + file, kScene + " --headless --camera " + file}) {
      std::string err;
      EXPECT_EQ(phstudio(cmd, &err), 2) << cmd;
      EXPECT_NE(err.find(c.says), std::string::npos) << err;
      EXPECT_NE(err.find(file), std::string::npos) << err;  // the file is named
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    }
  }
  std::string err;
  EXPECT_EQ(phstudio("render " + kScene + out + " --view front --camera " + write("ok.json", kCamera), &err), 2);
  EXPECT_EQ(err, "phstudio: render: --view and --camera: give one (the camera sets the view)\n");
  EXPECT_EQ(phstudio("render " + kScene + out + " --camera /nonexistent.json", &err), 2);
  EXPECT_EQ(phstudio("render " + kScene + out + " --scale 3", &err), 2);
  EXPECT_EQ(err, "phstudio: render: --scale must be 1, 2 or 4, got '3'\n");
  EXPECT_EQ(phstudio(kScene + " --headless --screenshot-scale 3", &err), 2);
}

// Where a class of colour lies on an image: its pixels' centroid and count, in the 1x picture's pixels
// (a k-times image's pixel centres divided by k, its count by k^2).
struct Blob {
  double x = 0, y = 0, area = 0;
};
template <class Is>
Blob blob(const Image& im, int k, Is is) {
  Blob b;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x)
      if (is(im.at(x, y))) b.x += (x + 0.5) / k, b.y += (y + 0.5) / k, b.area += 1;
  if (b.area > 0) b.x /= b.area, b.y /= b.area;
  b.area /= double(k) * k;
  return b;
}
bool red(const unsigned char* p) { return p[0] > 150 && p[1] < 110 && p[2] < 110; }  // the obstacles' solid spheres
bool blue(const unsigned char* p) { return p[2] > p[0] + 60 && p[2] > p[1] + 30; }   // the arm's tube (low curvature)

// 1x, 2x, 4x: the picture at k times the pixels is the same picture. Pixel by pixel it cannot be: the 1x
// grid is aliased (1 px lines, jagged) while a k-times picture averaged back over k x k blocks is
// anti-aliased, so both differ by as much as a one-pixel shift does (printed). What must hold is where
// things are: the obstacles' solid spheres and the arm's tube have, at k x, their 1x centroid within 0.3
// of a 1x pixel and their 1x area within 10 %, while the same scene 0.05 rad of yaw away moves each
// centroid by more than 1 px (so the check can fail). Measured figures are printed.
TEST(RenderScale, TwoAndFourTimesAreTheSamePictureAtMorePixels) {
  const std::string cam = " --camera " + write("scale_cam.json", kCamera);
  json other = json::parse(kCamera);
  other["yaw"] = other["yaw"].get<double>() + 0.05;
  const std::string base = " --size 320x240 --panels off";
  const Image one = render("s1", base + cam), turned = render("s1_turned", base + " --camera " + write("scale_cam2.json", other.dump()));
  Image shifted = one;  // the 1x picture one pixel to the right
  for (int y = 0; y < one.h; ++y)
    for (int x = 1; x < one.w; ++x) std::copy_n(one.at(x - 1, y), 4, &shifted.rgba[4 * (static_cast<std::size_t>(y) * one.w + x)]);
  std::printf("mean difference per channel from the 1x picture: shifted by a pixel %.2f, turned 0.05 rad %.2f\n", mean_difference(one, shifted),
              mean_difference(one, turned));
  for (auto [name, is] : {std::pair<const char*, bool (*)(const unsigned char*)>{"obstacles", red}, {"arm", blue}}) {
    const Blob b1 = blob(one, 1, is), bt = blob(turned, 1, is);
    ASSERT_GT(b1.area, 100) << name;  // in view
    const double moved = std::hypot(bt.x - b1.x, bt.y - b1.y);
    std::printf("%s at 1x: centroid (%.2f, %.2f), %.0f px; turned 0.05 rad: moved %.2f px\n", name, b1.x, b1.y, b1.area, moved);
    EXPECT_GT(moved, 1.0) << name;
    for (int k : {2, 4}) {
      const Image big = render(std::string("s") + std::to_string(k), base + cam + " --scale " + std::to_string(k));
      ASSERT_EQ(big.w, 320 * k);
      ASSERT_EQ(big.h, 240 * k);
      const Blob bk = blob(big, k, is);
      const double off = std::hypot(bk.x - b1.x, bk.y - b1.y);
      std::printf("  at %dx: centroid off by (%.3f, %.3f) px, area %.0f px (%.1f %%); downsampled %d:1, mean difference %.2f\n", k, bk.x - b1.x, bk.y - b1.y, bk.area,
                  100.0 * (bk.area - b1.area) / b1.area, k, mean_difference(downsample(big, k), one));
      EXPECT_LT(off, 0.3) << name << " " << k;
      EXPECT_LT(std::abs(bk.area - b1.area), 0.1 * b1.area) << name << " " << k;
    }
  }
  json meta;
  render("s4_meta", base + cam + " --scale 4", &meta);
  EXPECT_EQ(meta["size"], json::array({1280, 960}));
  EXPECT_EQ(meta["scale"], 4);
  // with the panels: the UI scaled too (the 4x PNG 4x the frame's pixels), opaque
  const Image panels = render("s4_panels", " --size 320x240 --scale 4" + cam);
  EXPECT_EQ(panels.w, 1280);
  EXPECT_EQ(panels.h, 960);
  bool opaque = true;
  for (std::size_t i = 3; i < panels.rgba.size(); i += 4) opaque = opaque && panels.rgba[i] == 255;
  EXPECT_TRUE(opaque);
  // --transparent at 4x: the background's alpha 0
  const Image clear = render("s4_clear", base + cam + " --scale 4 --transparent");
  int transparent = 0;
  for (std::size_t i = 3; i < clear.rgba.size(); i += 4) transparent += clear.rgba[i] == 0;
  EXPECT_GT(transparent, clear.w * clear.h / 10);
}

// The studio's screenshot at 4x (F12's setting, --screenshot-scale 4): four times the width and height.
TEST(RenderScale, TheStudiosScreenshotAtFourTimes) {
  const std::string png = temp_dir() + "/studio4.png";
  const std::string script = write("shot.json", R"([{"action": "frames", "count": 1}])");
  ASSERT_EQ(phstudio(kScene + " --headless --size 400x300 --screenshot-scale 4 --screenshot " + png + " --script " + script), 0);
  const Image im = load(png);
  EXPECT_EQ(im.w, 1600);
  EXPECT_EQ(im.h, 1200);
}

// The limit, both sides: the GL's largest framebuffer side N (GL_MAX_RENDERBUFFER_SIZE and
// GL_MAX_VIEWPORT_DIMS, read from the refusal of a frame far above it): a 4x frame N/4 wide is made, N pixels
// wide; one pixel wider (4 pixels beyond N) is refused with exit 2 and the sizes.
TEST(RenderScale, FourTimesIsRefusedAboveTheLargestFramebuffer) {
  std::string err;
  ASSERT_EQ(phstudio("render " + kScene + " --out " + temp_dir() + "/huge.png --size 8192x64 --panels off --scale 4", &err), 2);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex("largest framebuffer side of ([0-9]+)"))) << err;
  const int limit = std::stoi(m[1]);
  std::printf("the largest framebuffer side here: %d px\n", limit);
  EXPECT_EQ(err, "phstudio: render: --scale 4 of --size 8192x64 is 32768 x 256 pixels, above this GL's largest framebuffer side of " +
                     std::to_string(limit) + " (GL_MAX_RENDERBUFFER_SIZE, GL_MAX_VIEWPORT_DIMS)\n");
  ASSERT_LE(limit / 4, 8192);  // else --size cannot reach the limit (its own cap is 8192)
  ASSERT_GE(limit / 4, 64);
  const std::string at = std::to_string(limit / 4) + "x64", beyond = std::to_string(limit / 4 + 1) + "x64";
  EXPECT_EQ(phstudio("render " + kScene + " --out " + temp_dir() + "/edge.png --size " + at + " --panels off --scale 4", &err), 0) << err;
  const Image edge = load(temp_dir() + "/edge.png");
  EXPECT_EQ(edge.w, limit / 4 * 4);
  EXPECT_EQ(edge.h, 256);
  EXPECT_EQ(phstudio("render " + kScene + " --out " + temp_dir() + "/beyond.png --size " + beyond + " --panels off --scale 4", &err), 2);
  EXPECT_NE(err.find("above this GL's largest framebuffer"), std::string::npos) << err;
}

}  // namespace
