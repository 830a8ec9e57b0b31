// The studio's executable glue: options, the GLFW window or the EGL headless target (the platform
// seam), the script player, --dump-state. Everything above the platform is ui/ and core/.
#include "app/studio_main.hpp"

#include "ui/gl.hpp"  // first: the GL prototypes

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <iomanip>
#include <sstream>

#include "app/bridge_console.hpp"
#include "app/video_encoder.hpp"
#include "core/json_io.hpp"
#include "core/scene_json.hpp"
#include "ui/camera_json.hpp"
#include "ui/screenshot.hpp"
#include "ui/script.hpp"
#include "ui/studio_ui.hpp"
#include "ui/video.hpp"

namespace ph::studio {
namespace {

constexpr int kInvalid = 2, kFailed = 1;

double now_us() {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// assets/ next to the working directory, else the source tree's.
std::string asset_dir() {
  std::error_code ec;
  if (std::filesystem::is_directory("assets/scenes", ec)) return "assets";
  return PHSTUDIO_ASSET_DIR;
}

std::vector<std::string> presets_in(const std::string& folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(asset_dir() + "/" + folder, ec))
    if (e.path().extension() == ".json") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> scene_presets() { return presets_in("scenes"); }

bool read_json_file(const std::string& path, Json& j, std::string& why) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    why = "cannot read '" + path + "'";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  Result<Json> r = parse_json_text(ss.str(), "'" + path + "'");
  if (!r) {
    why = r.error().message();
    return false;
  }
  j = *r;
  return true;
}

// A camera file (ui/camera_json.hpp: File > Copy camera's JSON); false and why not.
bool read_camera_file(const std::string& path, ui::Camera& c, std::string& why) {
  Json j;
  if (!read_json_file(path, j, why)) return false;
  Result<ui::Camera> r = ui::camera_from_json(j);
  if (!r) {
    why = path + ": " + r.error().message();
    return false;
  }
  c = *r;
  return true;
}

struct Options {
  std::string scene, script, dump_state, screenshot;
  int width = 1280, height = 800, frames = 3;
  bool headless = false;
  bool timing = false;  // print the frame times' median and 99th percentile
  bool play = false;    // the planner plays from the first frame
  std::string until;    // after the script: run until this file exists (FILE.ready says when waiting)
  double ui_scale = 0;  // 0: the monitor's content scale
  int screenshot_scale = 1;           // --screenshot-scale 1|2|4: the PNGs' pixels per frame pixel
  std::string camera;                 // --camera FILE: the view's camera (ui/camera_json.hpp) instead of the opening view
  bool screenshot_transparent = false;  // --transparent: the 3D view's background alpha 0 (default opaque)
  bool frames_given = false;          // --frames N: that many headless frames, then the summary (not the main job)
  std::string out_dir = "phstudio_run";  // --out-dir: where the main job without a display writes (make run: build/run)
};

// WxH with 64 <= W, H <= 8192 (both --size options).
bool parse_size(const std::string& v, int& w, int& h) {
  char x = 0, rest = 0;
  int a = 0, b = 0;
  if (std::sscanf(v.c_str(), "%d%c%d%c", &a, &x, &b, &rest) != 3 || x != 'x' || a < 64 || b < 64 || a > 8192 || b > 8192) return false;
  w = a, h = b;
  return true;
}

// "" or the usage error.
std::string parse_options(const std::vector<std::string>& args, Options& o) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&](std::string& out) {
      if (i + 1 == args.size()) return false;
      out = args[++i];
      return true;
    };
    if (a == "--script") {
      if (!value(o.script)) return "--script: needs a file";
    } else if (a == "--dump-state") {
      if (!value(o.dump_state)) return "--dump-state: needs a file";
    } else if (a == "--screenshot") {
      if (!value(o.screenshot)) return "--screenshot: needs a file";
    } else if (a == "--headless") {
      o.headless = true;
    } else if (a == "--screenshot-scale") {
      std::string v;
      if (!value(v) || (v != "1" && v != "2" && v != "4")) return "--screenshot-scale: must be 1, 2 or 4, got '" + v + "'";
      o.screenshot_scale = std::stoi(v);
    } else if (a == "--camera") {
      if (!value(o.camera)) return "--camera: needs a JSON file (File > Copy camera's text)";
    } else if (a == "--transparent") {
      o.screenshot_transparent = true;
    } else if (a == "--timing") {
      o.timing = true;
    } else if (a == "--play") {
      o.play = true;
    } else if (a == "--until") {
      if (!value(o.until)) return "--until: needs a file";
    } else if (a == "--ui-scale") {
      std::string v;
      if (!value(v)) return "--ui-scale: needs a number";
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(x >= 0.5 && x <= 4.0)) return "--ui-scale: must be a number from 0.5 to 4, got '" + v + "'";
      o.ui_scale = x;
    } else if (a == "--size") {
      std::string v;
      if (!value(v)) return "--size: needs WxH";
      if (!parse_size(v, o.width, o.height)) return "--size: must be WxH with 64 <= W, H <= 8192, got '" + v + "'";
    } else if (a == "--frames") {
      std::string v;
      if (!value(v)) return "--frames: needs a number";
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end || n < 1 || n > 100000) return "--frames: must be an integer from 1 to 100000, got '" + v + "'";
      o.frames = static_cast<int>(n);
      o.frames_given = true;
    } else if (a == "--out-dir") {
      if (!value(o.out_dir) || o.out_dir.empty()) return "--out-dir: needs a folder";
    } else if (!a.empty() && a[0] == '-') {
      return "unknown option '" + a + "' (phstudio --help)";
    } else if (o.scene.empty()) {
      o.scene = a;
    } else {
      return "too many arguments (one scene file at most)";
    }
  }
  return "";
}

// ------------------------------------------------------------------ platforms -------------------------

// A frame source: make the context current, begin the backend frame, present.
struct Platform {
  virtual ~Platform() = default;
  virtual bool open(int w, int h, std::string& why) = 0;
  virtual bool alive() = 0;
  virtual void begin_frame(int& fb_w, int& fb_h) = 0;
  virtual void end_frame() = 0;
  virtual bool gles() const { return false; }
  virtual const char* name() const = 0;
  virtual float ui_scale() const { return 1.0f; }
};

// Keys. ImGui 1.86 reads key state once a frame, so a key pressed and released between two frames (a
// quick tap, xdotool's key) would be missed. The events are queued and handed to ImGui in order, at
// most one change per key per frame (a tap is down for one frame and up the next), as in the browser
// (app/web_main.cpp).
struct KeyEvent {
  int key, scancode, action, mods;
};
using KeyQueue = std::deque<KeyEvent>;  // the window's own (its GLFW user pointer), not a global
void queue_key(GLFWwindow* window, int key, int scancode, int action, int mods) {
  if (auto* q = static_cast<KeyQueue*>(glfwGetWindowUserPointer(window))) q->push_back({key, scancode, action, mods});
}
void feed_keys(GLFWwindow* window, KeyQueue& keys) {
  std::vector<int> changed;
  while (!keys.empty()) {
    const KeyEvent e = keys.front();
    if (e.action != GLFW_REPEAT && std::find(changed.begin(), changed.end(), e.key) != changed.end()) break;  // the next frame
    ImGui_ImplGlfw_KeyCallback(window, e.key, e.scancode, e.action, e.mods);
    changed.push_back(e.key);
    keys.pop_front();
  }
}

// HiDPI: the UI drawn `scale` times larger than at 96 dpi. The framebuffer's own ratio to the window
// (macOS, Wayland) is already in ImGui's DisplayFramebufferScale; the rest (X11's and Windows' content
// scale) scales the font, rasterised at its drawn size, and the style.
void scale_ui(float scale, float framebuffer_ratio) {
  ImGuiIO& io = ImGui::GetIO();
  io.Fonts->Clear();
  ImFontConfig cfg;
  cfg.SizePixels = std::round(13.0f * scale * framebuffer_ratio);
  io.Fonts->AddFontDefault(&cfg);
  io.FontGlobalScale = 1.0f / framebuffer_ratio;
  ImGui::GetStyle().ScaleAllSizes(scale);
}

struct GlfwPlatform : Platform {
  GLFWwindow* window = nullptr;
  KeyQueue keys;
  float ui_scale_ = 0.0f;  // the asked scale (0: the content scale), then the one in use
  explicit GlfwPlatform(double scale) : ui_scale_(static_cast<float>(scale)) {}
  bool open(int w, int h, std::string& why) override {
    if (!glfwInit()) {
      why = "GLFW cannot start (no display?)";
      return false;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    window = glfwCreateWindow(w, h, "PH Shape Studio", nullptr, nullptr);
    if (!window) {
      why = "cannot open an OpenGL 3.3 core window";
      glfwTerminate();
      return false;
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    glfwSetWindowUserPointer(window, &keys);
    glfwSetKeyCallback(window, queue_key);  // in front of the backend's (feed_keys calls it)
    ImGui_ImplOpenGL3_Init("#version 330");
    float xs = 1.0f, ys = 1.0f;
    glfwGetWindowContentScale(window, &xs, &ys);
    int ww = 1, wh = 1, fw = 1, fh = 1;
    glfwGetWindowSize(window, &ww, &wh);
    glfwGetFramebufferSize(window, &fw, &fh);
    const float ratio = ww > 0 ? std::max(1.0f, static_cast<float>(fw) / ww) : 1.0f;
    if (!(ui_scale_ > 0.0f)) ui_scale_ = std::clamp(xs / ratio, 0.5f, 4.0f);
    scale_ui(ui_scale_, ratio);
    return true;
  }
  bool alive() override { return !glfwWindowShouldClose(window); }
  void begin_frame(int& fb_w, int& fb_h) override {
    glfwPollEvents();
    feed_keys(window, keys);
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
  }
  void end_frame() override { glfwSwapBuffers(window); }
  const char* name() const override { return "glfw"; }
  float ui_scale() const override { return ui_scale_; }
  ~GlfwPlatform() override {
    if (!window) return;
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    glfwDestroyWindow(window);
    glfwTerminate();
  }
};

// EGL surfaceless (Mesa), a framebuffer object of its own: no window system, no GPU needed.
struct EglPlatform : Platform {
  EGLDisplay dpy = EGL_NO_DISPLAY;
  EGLContext ctx = EGL_NO_CONTEXT;
  ui::Offscreen target;
  int w = 0, h = 0;
  bool open(int width, int height, std::string& why) override {
    w = width, h = height;
    auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_display) {
      why = "EGL has no eglGetPlatformDisplayEXT (install libegl-mesa0)";
      return false;
    }
    dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor)) {
      why = "EGL surfaceless display unavailable (install libegl-mesa0 and libgl1-mesa-dri)";
      return false;
    }
    const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                              EGL_DEPTH_SIZE, 24, EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!eglChooseConfig(dpy, attribs, &config, 1, &n) || n < 1) {
      why = "EGL has no OpenGL config";
      return false;
    }
    eglBindAPI(EGL_OPENGL_API);
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, ctx_attribs);
    if (ctx == EGL_NO_CONTEXT || !eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
      why = "EGL cannot make an OpenGL 3.3 core context current";
      return false;
    }
    if (!ui::make_offscreen(w, h, target)) {
      why = "the offscreen framebuffer is incomplete";
      return false;
    }
    ImGui_ImplOpenGL3_Init("#version 330");
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(static_cast<float>(w), static_cast<float>(h));
    io.DeltaTime = 1.0f / 60.0f;
    return true;
  }
  bool alive() override { return true; }
  void begin_frame(int& fb_w, int& fb_h) override {
    fb_w = w, fb_h = h;
    glBindFramebuffer(GL_FRAMEBUFFER, target.fbo);
    ImGui::GetIO().DisplaySize = ImVec2(static_cast<float>(w), static_cast<float>(h));
    ImGui_ImplOpenGL3_NewFrame();
  }
  void end_frame() override { glFinish(); }
  const char* name() const override { return "egl-surfaceless"; }
  ~EglPlatform() override {
    if (ctx == EGL_NO_CONTEXT) return;
    ImGui_ImplOpenGL3_Shutdown();
    ui::delete_offscreen(target);
    eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy, ctx);
    eglTerminate(dpy);
  }
};

bool has_display() {
  const char* d = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (d && *d) || (w && *w);
}

// The main job without a display (make run on a server, issue 21): the scene played to its verdict as the
// studio plays it, the studio's picture at the verdict (render --steps N) and the run's video (render
// --video, the 3D view at half the picture's size, 30 frames per simulated second) in out_dir, and on
// stdout where they are and the verdict with the numbers it rests on.
int main_job(const Scene& scene, const std::string& scene_path, const std::string& name, const Options& o, std::ostream& out, std::ostream& err) {
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return err << "phstudio: --out-dir: cannot make '" << o.out_dir << "': " << ec.message() << "\n", kFailed;
  ui::Studio s = ui::make_studio(scene);
  for (int n = -1; n != ui::timeline_size(s);) n = ui::timeline_size(s), ui::planner_step(s);  // to plan_done
  const int n = ui::timeline_size(s);
  if (n == 0 || !s.run.last) return err << "phstudio: " << scene_path << ": the run has no step\n", kFailed;
  const PlanSummary sum = summarize(scene, s.run.planner, *s.run.last);
  const double dt = scene.planner.dt, t_end = (n - 1) * dt, tol = scene.planner.tolerance;
  const std::string png = (std::filesystem::path(o.out_dir) / (name + ".png")).string();
  const std::string mp4 = (std::filesystem::path(o.out_dir) / (name + ".mp4")).string();
  const int vw = std::max(64, o.width / 2 / 2 * 2), vh = std::max(64, o.height / 2 / 2 * 2);
  std::vector<std::string> picture = {scene_path, "--out", png, "--size", std::to_string(o.width) + "x" + std::to_string(o.height), "--steps", std::to_string(n)};
  std::vector<std::string> video = {scene_path, "--video", mp4, "--size", std::to_string(vw) + "x" + std::to_string(vh), "--panels", "off", "--fps", "30"};
  if (!o.camera.empty()) picture.insert(picture.end(), {"--camera", o.camera}), video.insert(video.end(), {"--camera", o.camera});
  std::ostringstream quiet;
  const int picture_rc = render(picture, quiet, err);
  // the video's error (no ffmpeg, ...) on stderr, the verdict still printed; none tried after the picture failed
  const int video_rc = picture_rc != 0 ? picture_rc : render(video, quiet, err);
  ui::VideoSchedule sc;
  sc.to = t_end, sc.fps = 30, sc.dt = dt, sc.steps = n;
  const auto fixed = [](double v, int digits) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(digits) << v;
    return o.str();
  };
  // the error and the tolerance (mm) with the same digits, the fewest from 2 on at which the printed
  // numbers compare as the values do (rounding keeps a <= b; a > b may need more digits: 1.2501 > 1.25)
  const bool above = sum.final_tip_error > tol;
  int digits = 2;
  while (digits < 12 && (std::stod(fixed(1e3 * sum.final_tip_error, digits)) > std::stod(fixed(1e3 * tol, digits))) != above) ++digits;
  const std::string err_mm = fixed(1e3 * sum.final_tip_error, digits), tol_mm = fixed(1e3 * tol, digits);
  std::ostringstream line;
  line << "phstudio: " << (o.headless && has_display() ? "headless" : "no display") << ": " << scene_path << " played to its verdict (headless, EGL)\n";
  if (sum.reached) {
    line << "verdict: reached: the tip within the tolerance " << tol_mm << " mm of the target for " << fixed(scene.planner.settle_time, 1) << " s; final tip error "
         << err_mm << " mm <= " << tol_mm << " mm at t = " << fixed(t_end, 2) << " s (step " << n << ")\n";
  } else {
    const char* what = sum.collided ? "collided" : sum.stalled ? "stalled" : "not reached";
    line << "verdict: " << what << ": final tip error " << err_mm << " mm " << (above ? ">" : "<=") << " the tolerance " << tol_mm << " mm at t = " << fixed(t_end, 2)
         << " s (step " << n << "): " << sum.reason << "\n";
  }
  if (sum.min_clearance) line << "         the arm's least clearance to an obstacle " << fixed(1e3 * *sum.min_clearance, 1) << " mm\n";
  if (picture_rc == 0) line << "picture: " << png << " (" << o.width << "x" << o.height << ", the studio at the verdict)\n";
  else line << "picture: not written (the error above)\n";
  if (video_rc == 0)
    line << "video:   " << mp4 << " (" << sc.frames() << " frames, t = 0 to " << fixed(t_end, 2) << " s at 30 frames per simulated second, " << vw << "x" << vh
         << ", the 3D view)\n";
  else line << "video:   not written (the error above)\n";
  out << line.str();
  return picture_rc != 0 ? picture_rc : video_rc;
}

}  // namespace

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  Options o;
  if (std::string e = parse_options(args, o); !e.empty()) {
    err << "phstudio: " << e << "\n";
    return kInvalid;
  }
  std::string scene_path = o.scene.empty() ? asset_dir() + "/scenes/three_obstacles.json" : o.scene;
  Json sj;
  std::string why;
  if (!read_json_file(scene_path, sj, why)) {
    err << "phstudio: " << why << "\n";
    return kInvalid;
  }
  std::string grasp_path;  // a grasp scene opens in the Gripper window, over the default arm scene
  if (gripper::is_grasp_scene(sj)) {
    Result<gripper::GraspScene> g = ui::load_grasp_file(scene_path);
    if (!g) {
      err << "phstudio: " << scene_path << ": " << g.error().message() << "\n";
      return kInvalid;
    }
    grasp_path = scene_path;
    scene_path = asset_dir() + "/scenes/three_obstacles.json";
    if (!read_json_file(scene_path, sj, why)) {
      err << "phstudio: " << why << "\n";
      return kInvalid;
    }
  }
  Result<Scene> scene = scene_from_json(sj);
  if (!scene) {
    err << "phstudio: " << scene_path << ": " << scene.error().message() << "\n";
    return kInvalid;
  }
  std::optional<ui::Camera> camera;  // --camera, checked before anything runs (the main job's renders too)
  if (!o.camera.empty()) {
    ui::Camera c;
    if (!read_camera_file(o.camera, c, why)) {
      err << "phstudio: --camera " << why << "\n";
      return kInvalid;
    }
    camera = c;
  }
  // No display and nothing else asked (make run on a server): the main job, a picture and a video of
  // the scene played to its verdict, with `render`'s own code.
  if ((o.headless || !has_display()) && grasp_path.empty() && o.script.empty() && o.dump_state.empty() && o.screenshot.empty() &&
      !o.timing && o.until.empty() && !o.frames_given)
    return main_job(*scene, scene_path, o.scene.empty() ? "default" : std::filesystem::path(scene_path).stem().string(), o, out, err);
  std::deque<ui::ScriptAction> script;
  if (!o.script.empty()) {
    Json j;
    if (!read_json_file(o.script, j, why)) {
      err << "phstudio: --script: " << why << "\n";
      return kInvalid;
    }
    Result<std::vector<ui::ScriptAction>> parsed = ui::parse_script(j);
    if (!parsed) {
      err << "phstudio: --script " << o.script << ": " << parsed.error().message() << "\n";
      return kInvalid;
    }
    script.assign(parsed->begin(), parsed->end());
  }
  const bool headless = o.headless || !has_display();
  auto app = std::make_unique<ui::StudioApp>();
  app->studio = ui::make_studio(*scene);
  app->studio.scene_path = scene_path;
  ui::set_view(*app, ui::PresetView::iso);
  if (camera) app->view.camera = *camera, app->pending_view.reset();  // --camera: that view, not the opening one
  app->host.presets = scene_presets();
  app->host.grasp_presets = presets_in("grasps");
  if (!grasp_path.empty()) {
    app->host.message = ui::open_grasp(*app, grasp_path);
    if (app->host.message.rfind("opened ", 0) != 0) {
      err << "phstudio: " << app->host.message << "\n";
      return kInvalid;
    }
  }
  app->host.recent = {scene_path};
  app->screenshot_scale = o.screenshot_scale, app->screenshot_transparent = o.screenshot_transparent;
  app->host.clock_us = now_us;
  app->host.files = true;
  app->host.open_video = [](const std::string& path, int w, int h, double fps, std::string& e) { return open_ffmpeg(path, w, h, fps, e); };
  app->host.draw_video_frame = [](ui::StudioApp& a, const ui::Studio& s, const ui::ViewState& v, int w, int h) {
    return ui::draw_view_pixels(a.renderer, s, v, w, h);
  };
  app->host.key_f1 = GLFW_KEY_F1, app->host.key_f12 = GLFW_KEY_F12, app->host.key_estop = GLFW_KEY_F9;
  BridgeSession bridge_session;  // the Bridge panel's link (a 1 kHz thread once connected)
  app->host.bridge = &bridge_session;

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ui::WidgetScope widgets;  // the widgets' state, this context's (ui/plot.hpp)
  ImGui::GetIO().IniFilename = nullptr;  // deterministic layout: no imgui.ini
  ImGui::StyleColorsDark();
  std::unique_ptr<Platform> platform;
  if (headless) platform = std::make_unique<EglPlatform>();
  else platform = std::make_unique<GlfwPlatform>(o.ui_scale);
  if (!platform->open(o.width, o.height, why)) {
    err << "phstudio: cannot start the studio (" << platform->name() << "): " << why << "\n";
    platform.reset();
    ImGui::DestroyContext();
    return kFailed;
  }
  if (headless && o.ui_scale > 0) scale_ui(static_cast<float>(o.ui_scale), 1.0f);
  app->host.ui_scale = headless ? static_cast<float>(o.ui_scale > 0 ? o.ui_scale : 1.0) : platform->ui_scale();
  if (o.play) app->studio.run.playing = true;
  if (std::optional<std::string> e = app->renderer.init(platform->gles())) {
    err << "phstudio: " << *e << "\n";
    platform.reset();
    ImGui::DestroyContext();
    return kFailed;
  }
  std::vector<double> frame_ms;
  int wait_frames = 0, headless_frames = o.frames, action_index = -1, held_frames = 0, go_frames = 0;
  std::string failure, script_error;
  double last = now_us();
  while (platform->alive() && !app->host.quit) {
    // the script: one action per frame (model actions), or the view actions it names
    if (wait_frames > 0) {
      --wait_frames;
    } else if (!script.empty()) {
      const ui::ScriptAction a = script.front();
      script.pop_front();
      ++action_index;
      std::string message;
      if (!ui::apply_app_action(*app, a, message)) {
        if (a.action == "frames") wait_frames = a.count;
        else if (a.action == "screenshot") app->host.screenshot_path = a.file;
      }
      if (!message.empty()) {  // an action that could not be applied ends the script: exit 2 after the state
        app->host.message = message;
        script_error = "--script: script[" + std::to_string(action_index) + "] (" + a.action + "): " + message;
        script.clear();
      }
    }
    int fw = 0, fh = 0;
    platform->begin_frame(fw, fh);
    ui::studio_frame(*app, fw, fh);
    if (!app->host.screenshot_path.empty()) {
      const std::string e = ui::capture_png(*app, app->host.screenshot_path, fw, fh, app->screenshot_scale, app->screenshot_transparent);
      ui::notify(*app, e.empty() ? "wrote " + app->host.screenshot_path : e);  // the log too, each time
      if (!e.empty()) failure = e;
      app->host.screenshot_path.clear();
    }
    if (app->video.job && app->video.job->running()) {  // File > Export video: frames until 30 ms of this frame are spent
      const double start = now_us();                    // (or exactly the script's frames_per_frame: no clock)
      const int cap = app->video.frames_per_frame;
      int drawn = 0;  // asked before each frame after the first
      ui::video_export_frame(*app, [&] { return cap > 0 ? ++drawn >= cap : now_us() - start > 30000.0; });
    }
    platform->end_frame();
    const double t = now_us();
    app->host.frame_ms = (t - last) / 1000.0;
    frame_ms.push_back(app->host.frame_ms);
    last = t;
    const bool scripted = !o.script.empty();
    if (!o.until.empty()) {  // held after the script until the file appears, then ten more frames
      std::error_code ec;
      {  // FILE.frame: the frames drawn so far (written whole, then renamed), for a driver to wait on
        std::ofstream(o.until + ".frame.tmp") << frame_ms.size() << "\n";
        std::filesystem::rename(o.until + ".frame.tmp", o.until + ".frame", ec);
      }
      if (!script.empty() || wait_frames > 0) continue;
      if (++held_frames == 3) std::ofstream(o.until + ".ready") << "ready\n";
      if (held_frames > 3 && go_frames == 0 && std::filesystem::exists(o.until, ec)) go_frames = 1;
      if (go_frames > 0 && ++go_frames > 10) break;
      continue;
    }
    if (scripted && script.empty() && wait_frames == 0) break;
    if (!scripted && headless && --headless_frames <= 0) break;
  }
  if (!o.screenshot.empty()) {  // the final frame, once more
    int fw = 0, fh = 0;
    platform->begin_frame(fw, fh);
    ui::studio_frame(*app, fw, fh);
    const std::string e = ui::capture_png(*app, o.screenshot, fw, fh, app->screenshot_scale, app->screenshot_transparent);
    if (!e.empty()) failure = e;
    platform->end_frame();
  }
  OrderedJson state = ui::state_json(app->studio);
  std::vector<double> sorted = frame_ms;
  std::sort(sorted.begin(), sorted.end());
  state["platform"] = platform->name();
  state["frames"] = frame_ms.size();
  state["frame_ms_median"] = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
  state["camera"] = ui::camera_json(app->view.camera);
  OrderedJson view;  // the 3D viewport in the framebuffer (pixels), the projection, the UI's scale, text focus
  view["viewport"] = {app->view.vx, app->view.vy, app->view.vw, app->view.vh};
  view["orthographic"] = app->view.camera.orthographic;
  view["ui_scale"] = app->host.ui_scale;
  view["text_input"] = ImGui::GetIO().WantTextInput;
  view["follow_arm"] = app->follow_arm;
  state["view"] = view;
  OrderedJson timing;  // --timing: the frames after the first 5 (shader compilation, first uploads)
  {
    std::vector<double> t(frame_ms.begin() + std::min<std::size_t>(5, frame_ms.size()), frame_ms.end());
    std::sort(t.begin(), t.end());
    const auto at = [&](double q) { return t.empty() ? 0.0 : t[std::min(t.size() - 1, static_cast<std::size_t>(std::ceil(q * t.size())) - (q > 0 ? 1 : 0))]; };
    timing["platform"] = platform->name();
    timing["size"] = {o.width, o.height};
    timing["frames_timed"] = t.size();
    timing["median_ms"] = at(0.5);
    timing["p99_ms"] = at(0.99);
    timing["max_ms"] = t.empty() ? 0.0 : t.back();
    timing["planner_step"] = app->studio.run.planner.step;
    if (o.timing) state["timing"] = timing;
  }
  state["message"] = app->host.message;
  state["status_bar"] = app->status_text;  // as shown in the last frame (elided to its width)
  state["log_open"] = app->show_log;       // the message log's window (a click on the status bar)
  OrderedJson fields = OrderedJson::object();  // each number field's rectangle (display px), for input tests
  for (const auto& [label, b] : ui::field_rects()) fields[label] = {b.x0, b.y0, b.x1, b.y1};
  state["fields"] = fields;
  if (const std::optional<ui::TipPlacement> t = ui::last_tooltip())  // the tooltip shown in the last frame, and its item
    state["tooltip"] = {{"rect", {t->tip.x0, t->tip.y0, t->tip.x1, t->tip.y1}}, {"item", {t->item.x0, t->item.y0, t->item.x1, t->item.y1}}};
  else
    state["tooltip"] = nullptr;
  state["bridge"] = ui::bridge_state_json(*app);
  state["gripper"] = ui::grasp_state_json(app->grasp.model);
  if (app->video.job) {  // File > Export video's last export: how far it got
    const ui::VideoExport& v = *app->video.job;
    static const char* const states[] = {"running", "finished", "cancelled", "failed"};
    state["video"] = {{"file", v.path()}, {"state", states[static_cast<int>(v.state())]}, {"done", v.done()}, {"total", v.total()}, {"error", v.error()}};
  }
  bridge_session.disconnect();  // vents the rig
  ui::cancel_video_export(*app);  // an export still running when the studio closes: no partial file left
  app->renderer.shutdown();
  platform.reset();
  ImGui::DestroyContext();
  if (!o.dump_state.empty()) {
    std::ofstream f(o.dump_state);
    f << dump_pretty(state) << "\n";
    if (!f) {
      err << "phstudio: --dump-state: cannot write '" << o.dump_state << "'\n";
      return kFailed;
    }
  }
  if (o.timing) {
    out << timing.dump() << "\n";
  } else if (headless && o.dump_state.empty()) {  // the summary (make run without a display)
    OrderedJson sum;
    for (const char* k : {"platform", "frames", "length", "prescribed_length", "energy", "tip_error", "planner", "pressures", "warnings"}) sum[k] = state[k];
    sum["scene"] = scene_path;
    if (!o.screenshot.empty()) sum["screenshot"] = o.screenshot;
    out << dump_pretty(sum) << "\n";
  }
  if (!script_error.empty()) {
    err << "phstudio: " << script_error << "\n";
    return kInvalid;
  }
  if (!failure.empty()) {
    err << "phstudio: " << failure << "\n";
    return kFailed;
  }
  return 0;
}

namespace {

// ------------------------------------------------------------------ render --video -------------------

struct VideoOptions {
  std::string path;                  // --video FILE (.mp4, .mov, .mkv)
  double fps = 30.0;                 // --fps: frames per simulated second
  bool fps_given = false;
  std::optional<double> from, to;    // --from, --to (s of simulated time; default the whole run)
};

// A video flag (true) and its value's error in `e` ("" when it parsed); false: not a video flag.
template <class Value>
bool parse_video_option(const std::string& a, Value&& value, VideoOptions& v, std::string& e) {
  if (a != "--video" && a != "--fps" && a != "--from" && a != "--to") return false;
  std::string text;
  if (!value(text)) return e = a + (a == "--video" ? ": needs a file (.mp4, .mov or .mkv)" : ": needs a number"), true;
  if (a == "--video") return v.path = text, true;
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || *end || !std::isfinite(x)) return e = a + ": must be a number, got '" + text + "'", true;
  if (a == "--fps") v.fps = x, v.fps_given = true;
  else if (a == "--from") v.from = x;
  else v.to = x;
  return true;
}

// What the flags allow together, before anything is computed: "" or one line naming the flag.
std::string check_video_flags(const VideoOptions& v, const std::string& out_path, int steps, int width, int height, bool scale_given,
                              bool transparent) {
  if (v.path.empty()) {
    if (v.fps_given) return "--fps: only with --video";
    if (v.from) return "--from: only with --video";
    if (v.to) return "--to: only with --video";
    return "";
  }
  if (!out_path.empty()) return "--out and --video: give one (a picture or a video)";
  if (steps > 0) return "--steps: not with --video (--from and --to choose the steps it shows)";
  if (scale_given) return "--scale: not with --video (--size is the video's size)";
  if (transparent) return "--transparent: not with --video (a video has no alpha)";
  const std::string ext = v.path.size() > 4 ? v.path.substr(v.path.size() - 4) : "";
  if (ext != ".mp4" && ext != ".mov" && ext != ".mkv") return "--video: the file must end in .mp4, .mov or .mkv, got '" + v.path + "'";
  if (std::string e = ui::check_video_size(width, height); !e.empty()) return e;
  if (!std::isfinite(v.fps) || !(v.fps >= ui::kMinVideoFps) || v.fps > ui::kMaxVideoFps) return ui::check_video_range(v.fps, 0, 0, 0);
  if (std::string e = check_video_folder(v.path); !e.empty()) return "--video: " + e;
  if (find_ffmpeg().empty()) return "--video: ffmpeg is not installed (no ffmpeg on PATH; Debian's package ffmpeg, which make deps installs)";
  return "";
}

// Plays the run to its verdict (plan_done: reached, stalled, collided, max_steps) or to --to, whichever
// comes first, and schedules the frames over [from, to] (default: 0 to the last step's time).
std::optional<ui::VideoSchedule> video_schedule(ui::Studio& s, const VideoOptions& v, std::string& why) {
  const double dt = s.doc.scene.planner.dt;
  for (;;) {
    const int n = ui::timeline_size(s);
    if (v.to && n > 0 && (n - 1) * dt >= *v.to - 1e-6 * dt) break;  // the step at --to is computed
    ui::planner_step(s);
    if (ui::timeline_size(s) == n) break;  // the verdict (or the timeline's cap)
  }
  const int n = ui::timeline_size(s);
  if (n == 0) return why = "--video: the run has no step to show", std::nullopt;
  ui::VideoSchedule sc;
  sc.dt = dt, sc.steps = n, sc.fps = v.fps;
  const double run_end = (n - 1) * dt;
  sc.from = v.from.value_or(0.0), sc.to = v.to.value_or(std::max(run_end, sc.from));  // no --to: a --from past the end is that
  if (std::string e = ui::check_video_range(sc.fps, sc.from, sc.to, run_end); !e.empty()) return why = e, std::nullopt;
  return sc;
}

// Draws and encodes every frame of the schedule: the step each shows (scrub_to), a studio frame exactly as
// `render --steps step+1` draws it (the camera the first frame set), its pixels piped to ffmpeg.
int encode_video(ui::StudioApp& app, Platform& platform, const ui::VideoSchedule& sc, const VideoOptions& v, const std::string& meta_path,
                 std::ostream& out, std::ostream& err) {
  int fw = 0, fh = 0;
  platform.begin_frame(fw, fh);  // the frame's size (the platform's)
  ui::studio_frame(app, fw, fh);
  platform.end_frame();
  std::string why, codec;
  std::unique_ptr<ui::VideoEncoder> enc = open_ffmpeg(v.path, fw, fh, sc.fps, why, &codec);
  if (!enc) return err << "phstudio: render: --video: " << why << "\n", kFailed;
  const double t0 = now_us();
  OrderedJson frames = OrderedJson::array();
  for (int k = 0, n = sc.frames(); k < n; ++k) {
    ui::scrub_to(app.studio, sc.step(k));
    platform.begin_frame(fw, fh);
    ui::studio_frame(app, fw, fh);
    platform.end_frame();
    const std::vector<unsigned char> px = ui::read_pixels(fw, fh);
    if (std::string e = enc->write(px.data()); !e.empty()) return err << "phstudio: render: --video " << v.path << ": " << e << "\n", kFailed;
    frames.push_back({{"frame", k}, {"t", sc.time(k)}, {"step", sc.step(k)}});
  }
  if (std::string e = enc->finish(); !e.empty()) return err << "phstudio: render: --video " << v.path << ": " << e << "\n", kFailed;
  const double seconds = (now_us() - t0) / 1e6;
  if (!meta_path.empty()) {
    OrderedJson meta;
    meta["video"] = v.path;
    meta["codec"] = codec;
    meta["size"] = {fw, fh};
    meta["fps"] = sc.fps;
    meta["from"] = sc.from, meta["to"] = sc.to;
    meta["dt"] = sc.dt;
    meta["frames"] = sc.frames();
    meta["camera"] = ui::camera_to_json(app.view.camera);  // render --camera takes it back: the same frame
    meta["encode_s"] = seconds;  // drawing, reading back and encoding every frame (wall clock)
    meta["schedule"] = frames;   // each frame's t and the timeline step it shows (render --steps step + 1)
    std::ofstream f(meta_path);
    f << dump_pretty(meta) << "\n";
    if (!f) return err << "phstudio: render: cannot write '" << meta_path << "'\n", kFailed;
  }
  out << v.path << "\n";
  return 0;
}

}  // namespace

int render(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string scene_path, out_path, meta_path, panels = "on", view = "iso", camera_path;
  int width = 640, height = 400, steps = 0, scale = 1;
  bool view_given = false, transparent = false, scale_given = false;
  VideoOptions video;  // --video FILE [--fps F] [--from T] [--to T]
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&](std::string& v) {
      if (i + 1 == args.size()) return false;
      v = args[++i];
      return true;
    };
    std::string v;
    if (std::string e; parse_video_option(a, value, video, e)) {
      if (!e.empty()) return err << "phstudio: render: " << e << "\n", kInvalid;
    } else if (a == "--out") {
      if (!value(out_path)) return err << "phstudio: render: --out needs a PNG file\n", kInvalid;
    } else if (a == "--meta") {
      if (!value(meta_path)) return err << "phstudio: render: --meta needs a file\n", kInvalid;
    } else if (a == "--size") {
      if (!value(v) || !parse_size(v, width, height))
        return err << "phstudio: render: --size must be WxH with 64 <= W, H <= 8192, got '" << v << "'\n", kInvalid;
    } else if (a == "--steps") {
      char* end = nullptr;
      if (!value(v)) return err << "phstudio: render: --steps needs a number\n", kInvalid;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end || n < 0 || n > 100000) return err << "phstudio: render: --steps must be an integer from 0 to 100000, got '" << v << "'\n", kInvalid;
      steps = static_cast<int>(n);
    } else if (a == "--panels") {
      if (!value(panels) || (panels != "on" && panels != "off")) return err << "phstudio: render: --panels must be on or off, got '" << panels << "'\n", kInvalid;
    } else if (a == "--view") {
      if (!value(view) || (view != "front" && view != "side" && view != "top" && view != "iso"))
        return err << "phstudio: render: --view must be front, side, top or iso, got '" << view << "'\n", kInvalid;
      view_given = true;
    } else if (a == "--camera") {
      if (!value(camera_path)) return err << "phstudio: render: --camera needs a JSON file (File > Copy camera's text)\n", kInvalid;
    } else if (a == "--scale") {
      if (!value(v) || (v != "1" && v != "2" && v != "4")) return err << "phstudio: render: --scale must be 1, 2 or 4, got '" << v << "'\n", kInvalid;
      scale = std::stoi(v), scale_given = true;
    } else if (a == "--transparent") {
      transparent = true;
    } else if (!a.empty() && a[0] == '-') {
      return err << "phstudio: render: unknown option '" << a << "' (phstudio render --help)\n", kInvalid;
    } else if (scene_path.empty()) {
      scene_path = a;
    } else {
      return err << "phstudio: render: too many arguments (one scene file)\n", kInvalid;
    }
  }
  if (scene_path.empty()) return err << "phstudio: render: needs a scene file (phstudio render SCENE.json --out FILE.png)\n", kInvalid;
  if (out_path.empty() && video.path.empty()) return err << "phstudio: render: --out FILE.png or --video FILE.mp4 is required\n", kInvalid;
  if (std::string e = check_video_flags(video, out_path, steps, width, height, scale_given, transparent); !e.empty()) return err << "phstudio: render: " << e << "\n", kInvalid;
  if (view_given && !camera_path.empty()) return err << "phstudio: render: --view and --camera: give one (the camera sets the view)\n", kInvalid;
  Json sj;
  std::string why;
  ui::Camera camera;
  if (!camera_path.empty() && !read_camera_file(camera_path, camera, why)) return err << "phstudio: render: --camera " << why << "\n", kInvalid;
  if (!read_json_file(scene_path, sj, why)) return err << "phstudio: render: " << why << "\n", kInvalid;
  Result<Scene> scene = scene_from_json(sj);
  if (!scene) return err << "phstudio: render: " << scene_path << ": " << scene.error().message() << "\n", kInvalid;
  auto app = std::make_unique<ui::StudioApp>();
  app->studio = ui::make_studio(*scene);
  app->studio.scene_path = scene_path;
  app->panels = panels == "on";
  for (int k = 0; k < steps; ++k) ui::planner_step(app->studio);
  std::optional<ui::VideoSchedule> schedule;  // --video: the run computed to its end (or --to), then scrubbed
  if (!video.path.empty()) {
    schedule = video_schedule(app->studio, video, why);
    if (!schedule) return err << "phstudio: render: " << why << "\n", kInvalid;
    ui::scrub_to(app->studio, schedule->step(0));
  }
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ui::WidgetScope widgets;  // the widgets' state, this context's (ui/plot.hpp)
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  auto platform = std::make_unique<EglPlatform>();
  if (!platform->open(width, height, why)) {
    err << "phstudio: render: EGL is unavailable: " << why << "\n";
    platform.reset();
    ImGui::DestroyContext();
    return kFailed;
  }
  if (std::optional<std::string> e = app->renderer.init(false)) {
    err << "phstudio: render: " << *e << "\n";
    platform.reset();
    ImGui::DestroyContext();
    return kFailed;
  }
  if (const int limit = ui::max_offscreen_size(); scale > 1 && (width * scale > limit || height * scale > limit)) {  // this GL's largest framebuffer
    err << "phstudio: render: --scale " << scale << " of --size " << width << "x" << height << " is " << width * scale << " x " << height * scale
        << " pixels, above this GL's largest framebuffer side of " << limit << " (GL_MAX_RENDERBUFFER_SIZE, GL_MAX_VIEWPORT_DIMS)\n";
    app->renderer.shutdown();
    platform.reset();
    ImGui::DestroyContext();
    return kInvalid;
  }
  const ui::PresetView pv = view == "front" ? ui::PresetView::front : view == "side" ? ui::PresetView::side : view == "top" ? ui::PresetView::top : ui::PresetView::iso;
  int fw = 0, fh = 0;
  for (int frame = 0; frame < 2; ++frame) {  // the first frame lays the panels out and sizes the viewport
    platform->begin_frame(fw, fh);
    ui::studio_frame(*app, fw, fh);
    if (frame == 0 && camera_path.empty()) ui::set_view(*app, pv);
    if (frame == 0 && !camera_path.empty()) app->view.camera = camera, app->pending_view.reset();  // --camera: exactly that camera
    platform->end_frame();
  }
  if (schedule) {  // every frame: the step it shows, drawn as the PNG would be, piped to ffmpeg
    const int status = encode_video(*app, *platform, *schedule, video, meta_path, out, err);
    app->renderer.shutdown();
    platform.reset();
    ImGui::DestroyContext();
    return status;
  }
  // 1x opaque: the frame's own pixels; else the screenshot's offscreen redraw at the scale (2x, 4x)
  const std::string e = scale == 1 && !transparent ? ui::write_png(out_path, fw, fh, ui::read_pixels(fw, fh))
                                                   : ui::capture_png(*app, out_path, fw, fh, scale, transparent);
  OrderedJson meta;  // where things land on the image, for semantic checks
  const ui::Vec2 vp(app->view.vw, app->view.vh);
  const auto pixel = [&](const Vec3& p) -> OrderedJson {
    const std::optional<ui::Vec2> q = ui::project(app->view.camera, p, vp);
    if (!q) return nullptr;
    return OrderedJson::array({q->x() + app->view.vx, q->y() + app->view.vy});
  };
  meta["size"] = {fw * scale, fh * scale};  // the PNG's; the positions below are in the 1x frame's pixels
  meta["scale"] = scale;
  meta["camera"] = ui::camera_to_json(app->view.camera);  // what --camera takes back (the same image)
  meta["viewport"] = {app->view.vx, app->view.vy, app->view.vw, app->view.vh};
  meta["target"] = pixel(field_at(app->studio.doc.scene, app->studio.run.planner.step * app->studio.doc.scene.planner.dt).target);
  OrderedJson cps = OrderedJson::array(), curve = OrderedJson::array();
  for (const Vec3& p : app->studio.derived.control_points) cps.push_back(pixel(p));
  for (const Vec3& p : app->studio.derived.points) curve.push_back(pixel(p));
  meta["control_points"] = cps;
  meta["curve"] = curve;
  meta["tube_radius_m"] = 0.04 * app->studio.doc.scene.robot.length;
  app->renderer.shutdown();
  platform.reset();
  ImGui::DestroyContext();
  if (!e.empty()) return err << "phstudio: render: " << e << "\n", kFailed;
  if (!meta_path.empty()) {
    std::ofstream f(meta_path);
    f << dump_pretty(meta) << "\n";
    if (!f) return err << "phstudio: render: cannot write '" << meta_path << "'\n", kFailed;
  }
  out << out_path << "\n";
  return 0;
}

}  // namespace ph::studio
