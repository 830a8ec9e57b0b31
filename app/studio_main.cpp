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
#include <sstream>

#include "app/bridge_console.hpp"
#include "core/json_io.hpp"
#include "core/scene_json.hpp"
#include "ui/screenshot.hpp"
#include "ui/script.hpp"
#include "ui/studio_ui.hpp"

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

struct Options {
  std::string scene, script, dump_state, screenshot;
  int width = 1280, height = 800, frames = 3;
  bool headless = false;
  bool timing = false;  // print the frame times' median and 99th percentile
  bool play = false;    // the planner plays from the first frame
  std::string until;    // after the script: run until this file exists (FILE.ready says when waiting)
  double ui_scale = 0;  // 0: the monitor's content scale
  int screenshot_scale = 1;           // --screenshot-scale 1|2: the PNGs' pixels per frame pixel
  bool screenshot_transparent = false;  // --transparent: the 3D view's background alpha 0 (default opaque)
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
      if (!value(v) || (v != "1" && v != "2")) return "--screenshot-scale: must be 1 or 2, got '" + v + "'";
      o.screenshot_scale = v == "2" ? 2 : 1;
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
  bridge_session.disconnect();  // vents the rig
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

int render(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string scene_path, out_path, meta_path, panels = "on", view = "iso";
  int width = 640, height = 400, steps = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&](std::string& v) {
      if (i + 1 == args.size()) return false;
      v = args[++i];
      return true;
    };
    std::string v;
    if (a == "--out") {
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
    } else if (!a.empty() && a[0] == '-') {
      return err << "phstudio: render: unknown option '" << a << "' (phstudio render --help)\n", kInvalid;
    } else if (scene_path.empty()) {
      scene_path = a;
    } else {
      return err << "phstudio: render: too many arguments (one scene file)\n", kInvalid;
    }
  }
  if (scene_path.empty()) return err << "phstudio: render: needs a scene file (phstudio render SCENE.json --out FILE.png)\n", kInvalid;
  if (out_path.empty()) return err << "phstudio: render: --out FILE.png is required\n", kInvalid;
  Json sj;
  std::string why;
  if (!read_json_file(scene_path, sj, why)) return err << "phstudio: render: " << why << "\n", kInvalid;
  Result<Scene> scene = scene_from_json(sj);
  if (!scene) return err << "phstudio: render: " << scene_path << ": " << scene.error().message() << "\n", kInvalid;
  auto app = std::make_unique<ui::StudioApp>();
  app->studio = ui::make_studio(*scene);
  app->studio.scene_path = scene_path;
  app->panels = panels == "on";
  for (int k = 0; k < steps; ++k) ui::planner_step(app->studio);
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
  const ui::PresetView pv = view == "front" ? ui::PresetView::front : view == "side" ? ui::PresetView::side : view == "top" ? ui::PresetView::top : ui::PresetView::iso;
  int fw = 0, fh = 0;
  for (int frame = 0; frame < 2; ++frame) {  // the first frame lays the panels out and sizes the viewport
    platform->begin_frame(fw, fh);
    ui::studio_frame(*app, fw, fh);
    if (frame == 0) ui::set_view(*app, pv);
    platform->end_frame();
  }
  const std::string e = ui::write_png(out_path, fw, fh, ui::read_pixels(fw, fh));
  OrderedJson meta;  // where things land on the image, for semantic checks
  const ui::Vec2 vp(app->view.vw, app->view.vh);
  const auto pixel = [&](const Vec3& p) -> OrderedJson {
    const std::optional<ui::Vec2> q = ui::project(app->view.camera, p, vp);
    if (!q) return nullptr;
    return OrderedJson::array({q->x() + app->view.vx, q->y() + app->view.vy});
  };
  meta["size"] = {fw, fh};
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
