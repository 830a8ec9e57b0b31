// The studio in a browser: the web platform behind the same seam as the GLFW window and the EGL target
// (app/studio_main.cpp). Emscripten's GLFW emulation gives the WebGL2 context, mouse, touch (as the left
// button) and keys; this file sizes the canvas to its CSS box times the device pixel ratio, serves the
// browser's files (downloads, a file picker, the presets packed into phstudio.data), and exports the
// functions behind window.phstudio (web/shell.js). Everything above it is ui/ and core/.
#include <emscripten.h>
#include <emscripten/html5.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <deque>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "core/json_io.hpp"
#include "ui/gl.hpp"
#include "ui/screenshot.hpp"
#include "ui/script.hpp"
#include "ui/studio_ui.hpp"

namespace {

constexpr const char* kPresetDir = "/assets/scenes";  // packed by --preload-file (web/CMakeLists.txt)
constexpr const char* kDefaultPreset = "three_obstacles";

struct KeyEvent {
  int key, scancode, action, mods;
};

// The page's one studio. Emscripten's main loop and the exported functions reach it through this
// pointer: the browser has no other way in.
struct WebStudio {
  GLFWwindow* window = nullptr;
  ph::ui::StudioApp app;
  int fb_w = 0, fb_h = 0;
  float dpr = 1.0f, font_dpr = 0.0f;
  double last_us = 0.0;
  long frames = 0;
  std::string reply;  // the last string handed to JavaScript (valid until the next call)
  std::deque<KeyEvent> keys;  // on_key, fed to ImGui by feed_keys
  double wheel = 0.0;         // wheel notches from the page (phstudio_wheel), fed to ImGui each frame
  std::string clipboard;      // ImGui's clipboard (Copy / Paste camera): what the studio copied, or the page's last paste
};
WebStudio* g_web = nullptr;

double now_us() { return emscripten_get_now() * 1000.0; }

// clang-format off
EM_JS(void, js_download, (const char* name, const char* text), {
  window.phstudioPage.download(UTF8ToString(name), UTF8ToString(text));
});
EM_JS(void, js_pick_file, (), { window.phstudioPage.pickFile(); });
EM_JS(void, js_message, (const char* text), { window.phstudioPage.message(UTF8ToString(text)); });
EM_JS(void, js_clipboard_write, (const char* text), { window.phstudioPage.clipboardWrite(UTF8ToString(text)); });
EM_JS(void, js_download_png, (const unsigned char* px, int w, int h, const char* name), {
  window.phstudioPage.downloadPng(HEAPU8.subarray(px, px + w * h * 4), w, h, UTF8ToString(name));  // copied there
});
EM_JS(void, js_record_webm, (int start), { window.phstudioPage.recordWebm(start !== 0); });
EM_JS(int, js_recording_webm, (), { return window.phstudioPage.recording() ? 1 : 0; });
// clang-format on

std::vector<std::string> presets(const char* dir = kPresetDir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The default font rasterised at the device's pixel size and drawn at 1/dpr: sharp text at any ratio.
void fit_font(WebStudio& w) {
  if (w.font_dpr == w.dpr) return;
  ImGuiIO& io = ImGui::GetIO();
  io.Fonts->Clear();
  ImFontConfig cfg;
  cfg.SizePixels = std::round(13.0f * w.dpr);
  io.Fonts->AddFontDefault(&cfg);
  io.FontGlobalScale = 1.0f / w.dpr;
  if (w.font_dpr > 0.0f) {  // the backend made the first atlas itself; later ones are ours to upload
    ImGui_ImplOpenGL3_DestroyFontsTexture();
    ImGui_ImplOpenGL3_CreateFontsTexture();
  }
  w.font_dpr = w.dpr;
}

// The canvas's drawing buffer follows its CSS box (the whole window) times the device pixel ratio.
void fit_canvas(WebStudio& w) {
  double css_w = 0, css_h = 0;
  emscripten_get_element_css_size("#canvas", &css_w, &css_h);
  w.dpr = static_cast<float>(std::clamp(emscripten_get_device_pixel_ratio(), 0.5, 4.0));
  const int fw = std::clamp(static_cast<int>(std::lround(css_w * w.dpr)), 64, 8192);
  const int fh = std::clamp(static_cast<int>(std::lround(css_h * w.dpr)), 64, 8192);
  // Not glfwSetWindowSize: the emulation takes a size equal to the screen's for a fullscreen request.
  if (fw != w.fb_w || fh != w.fb_h) emscripten_set_canvas_element_size("#canvas", fw, fh);
  w.fb_w = fw, w.fb_h = fh;
}

// Keys. ImGui 1.86 reads key state once a frame, so a key pressed and released between two frames (a
// quick tap; a test's key press) would be missed, and two taps would count as one. Key events are
// queued and handed to ImGui in order, at most one change per key per frame: a tap is down for one
// frame and up the next.
void on_key(GLFWwindow*, int key, int scancode, int action, int mods) { g_web->keys.push_back({key, scancode, action, mods}); }

void feed_keys(GLFWwindow* window) {
  std::vector<int> changed;
  while (!g_web->keys.empty()) {
    const KeyEvent e = g_web->keys.front();
    if (e.action != GLFW_REPEAT && std::find(changed.begin(), changed.end(), e.key) != changed.end()) break;  // next frame
    ImGui_ImplGlfw_KeyCallback(window, e.key, e.scancode, e.action, e.mods);
    changed.push_back(e.key);
    g_web->keys.pop_front();
  }
}

void frame(void* arg) {
  WebStudio& w = *static_cast<WebStudio*>(arg);
  fit_canvas(w);
  glfwPollEvents();
  feed_keys(w.window);
  fit_font(w);  // before the backend's first NewFrame, which uploads the atlas
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  // The emulation reports the cursor in canvas pixels (its window size is not the canvas's); ImGui works
  // in CSS pixels.
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(w.fb_w) / w.dpr, static_cast<float>(w.fb_h) / w.dpr);
  io.DisplayFramebufferScale = ImVec2(w.dpr, w.dpr);
  if (io.MousePos.x > -FLT_MAX) io.MousePos = ImVec2(io.MousePos.x / w.dpr, io.MousePos.y / w.dpr);
  // the wheel: the page's normalised notches (web/shell.js), at most kMaxNotchesPerEvent a frame
  io.MouseWheel = static_cast<float>(std::clamp(w.wheel, -ph::ui::kMaxNotchesPerEvent, ph::ui::kMaxNotchesPerEvent));
  w.wheel = 0.0;
  const std::string before = w.app.host.message;
  ph::ui::studio_frame(w.app, w.fb_w, w.fb_h);  // the first one frames the opening view for the laid-out viewport
  ++w.frames;
  if (!w.app.host.screenshot_path.empty()) {  // F12, File > Download screenshot: the frame again at the scale, as a PNG download
    std::vector<unsigned char> px;
    const int k = w.app.screenshot_scale;
    const std::string why = ph::ui::capture_pixels(w.app, w.fb_w, w.fb_h, k, w.app.screenshot_transparent, px);
    if (why.empty()) {
      js_download_png(px.data(), w.fb_w * k, w.fb_h * k, w.app.host.screenshot_path.c_str());
      ph::ui::notify(w.app, "downloaded " + w.app.host.screenshot_path + " (" + std::to_string(w.fb_w * k) + " x " + std::to_string(w.fb_h * k) + ", " +
                                std::to_string(k) + "x)");
    } else {
      ph::ui::notify(w.app, why);
    }
    w.app.host.screenshot_path.clear();
  }
  if (w.app.host.message != before && !w.app.host.message.empty()) js_message(w.app.host.message.c_str());
  const double t = now_us();
  w.app.host.frame_ms = (t - w.last_us) / 1000.0;
  w.last_us = t;
}

// At most n bytes of s, cut at a character boundary (UTF-8), "..." when cut.
std::string shortened(const std::string& s, std::size_t n) {
  if (s.size() <= n) return s;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n) + "...";
}

// Where the GL points, the target and the base are on the page, in CSS pixels from the canvas's
// top-left corner (null: behind the camera), for tests and lecture pages that point at them.
ph::OrderedJson screen_positions(const WebStudio& w) {
  const ph::ui::ViewState& v = w.app.view;
  const ph::ui::Vec2 vp(v.vw, v.vh);
  const auto css = [&](const ph::Vec3& p) -> ph::OrderedJson {
    const std::optional<ph::ui::Vec2> q = ph::ui::project(v.camera, p, vp);
    if (!q) return nullptr;
    return ph::OrderedJson::array({(q->x() + v.vx) / w.dpr, (q->y() + v.vy) / w.dpr});
  };
  const ph::ui::Studio& s = w.app.studio;
  ph::OrderedJson gl = ph::OrderedJson::array(), curve = ph::OrderedJson::array();
  for (const ph::Vec3& p : s.doc.shape.polygon) gl.push_back(css(p));
  for (const ph::Vec3& p : s.derived.points) curve.push_back(css(p));
  ph::OrderedJson out;
  out["gl_polygon"] = gl;
  out["curve"] = curve;  // the arm's samples, base to tip
  out["target"] = css(ph::field_at(s.doc.scene, s.run.planner.step * s.doc.scene.planner.dt).target);
  out["viewport"] = {v.vx / w.dpr, v.vy / w.dpr, v.vw / w.dpr, v.vh / w.dpr};
  return out;
}

std::string open_preset(WebStudio& w, const std::string& name, bool* loaded = nullptr) {
  if (loaded) *loaded = false;
  const bool plain = !name.empty() && name.size() < 64 &&
                     std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; });
  const std::string path = std::string(kPresetDir) + "/" + name + ".json";
  if (!plain || !std::filesystem::is_regular_file(path)) {
    std::string names;
    for (const std::string& p : w.app.host.presets) names += (names.empty() ? "" : ", ") + std::filesystem::path(p).stem().string();
    return "no preset named '" + shortened(name, 40) + "' (presets: " + names + ")";
  }
  return ph::ui::open_scene(w.app, path, loaded);
}

}  // namespace

// ---------------------------------------------------------------- window.phstudio (web/shell.js) -------
extern "C" {

// The state as JSON (ui::state_json: length, prescribed_length, control_points, energy, scene, ...).
EMSCRIPTEN_KEEPALIVE const char* phstudio_state() {
  ph::OrderedJson s = ph::ui::state_json(g_web->app.studio);
  s["platform"] = "web";
  s["canvas"] = {g_web->fb_w, g_web->fb_h};
  s["device_pixel_ratio"] = g_web->dpr;
  s["frame_ms"] = g_web->app.host.frame_ms;
  s["message"] = g_web->app.host.message;
  s["screen"] = screen_positions(*g_web);
  s["camera"] = ph::ui::camera_json(g_web->app.view.camera);
  s["trail"] = nullptr;  // View > Trail: the base's and the tip's points drawn, to the step shown
  if (g_web->app.view.overlays.trail) {
    const ph::ui::Trail tr = ph::ui::build_trail(g_web->app.studio, 0.0);
    ph::OrderedJson base = ph::OrderedJson::array(), tip = ph::OrderedJson::array();
    for (std::size_t i = 0; i < tr.steps.size(); ++i)
      base.push_back({tr.base[i].x(), tr.base[i].y(), tr.base[i].z()}), tip.push_back({tr.tip[i].x(), tr.tip[i].y(), tr.tip[i].z()});
    s["trail"] = {{"steps", tr.steps}, {"base", base}, {"tip", tip}};
  }
  s["gripper"] = ph::ui::grasp_state_json(g_web->app.grasp.model);
  s["gripper"]["open"] = g_web->app.grasp.open;
  s["gripper"]["presets"] = g_web->app.host.grasp_presets;
  g_web->reply = s.dump(-1, ' ', false, ph::OrderedJson::error_handler_t::replace);  // a message cut mid-character
  return g_web->reply.c_str();
}

// Wheel notches (> 0: towards the scene), normalised by the page from the browser's wheel and pinch
// events (web/shell.js); each call counts as at most one notch.
EMSCRIPTEN_KEEPALIVE void phstudio_wheel(double notches) {
  if (std::isfinite(notches)) g_web->wheel += std::clamp(notches, -1.0, 1.0);
}

// The studio's clipboard (ImGui's: Copy camera writes it, Paste camera reads it). Emscripten's GLFW has
// no clipboard, and a page may read the system's only in a paste event: the page hands each paste
// (Ctrl+V, Ctrl+Shift+V) to phstudio_set_clipboard (web/shell.js), and a copy goes to the system's too.
EMSCRIPTEN_KEEPALIVE const char* phstudio_clipboard() { return g_web->clipboard.c_str(); }
EMSCRIPTEN_KEEPALIVE void phstudio_set_clipboard(const char* text) { g_web->clipboard = text ? text : ""; }

// A screenshot at `scale` (1, 2, 4) times the canvas's pixels, transparent or not, downloaded as
// phstudio.png after the next frame (F12 at View > Screenshot's settings): "" or why not.
EMSCRIPTEN_KEEPALIVE const char* phstudio_screenshot(int scale, int transparent) {
  if (scale != 1 && scale != 2 && scale != 4) return (g_web->reply = "screenshot: the scale must be 1, 2 or 4, got " + std::to_string(scale)).c_str();
  g_web->app.screenshot_scale = scale, g_web->app.screenshot_transparent = transparent != 0;
  g_web->app.host.screenshot_path = "phstudio.png";
  return (g_web->reply = "").c_str();
}

// A notice of the page's own (the WebM recording's start, end, or why it cannot): the status bar and the log.
EMSCRIPTEN_KEEPALIVE void phstudio_notify(const char* text) {
  if (text && *text) ph::ui::notify(g_web->app, text);
}

// Loads a scene from its JSON text: "" when loaded, else the reason (the current scene is kept).
EMSCRIPTEN_KEEPALIVE const char* phstudio_load_scene(const char* text, const char* name) {
  bool loaded = false;
  const std::string message = ph::ui::load_scene_text(g_web->app, text, name && *name ? name : "scene.json", &loaded);
  g_web->app.host.message = message;
  g_web->reply = loaded ? "" : message;
  return g_web->reply.c_str();
}

// Opens a shipped preset by its file name without .json ("finger_two"): "" or the reason.
EMSCRIPTEN_KEEPALIVE const char* phstudio_open_preset(const char* name) {
  bool loaded = false;
  const std::string message = open_preset(*g_web, name, &loaded);
  g_web->app.host.message = message;
  g_web->reply = loaded ? "" : message;
  return g_web->reply.c_str();
}

// The presets' names, as a JSON array.
EMSCRIPTEN_KEEPALIVE const char* phstudio_presets() {
  ph::Json names = ph::Json::array();
  for (const std::string& p : g_web->app.host.presets) names.push_back(std::filesystem::path(p).stem().string());
  g_web->reply = names.dump(-1, ' ', false, ph::Json::error_handler_t::replace);
  return g_web->reply.c_str();
}

// Runs a script (the actions of phstudio --script, ui/script.hpp) at once: "" or the first failure.
EMSCRIPTEN_KEEPALIVE const char* phstudio_script(const char* text) {
  g_web->reply.clear();
  ph::Result<ph::Json> j = ph::parse_json_text(text, "script");
  if (!j) return (g_web->app.host.message = g_web->reply = j.error().message()).c_str();
  ph::Result<std::vector<ph::ui::ScriptAction>> actions = ph::ui::parse_script(*j);
  if (!actions) return (g_web->app.host.message = g_web->reply = actions.error().message()).c_str();
  // all or nothing: a failing action puts the studio back as it was before the script
  const ph::ui::Studio studio = g_web->app.studio;
  const ph::ui::ViewState view = g_web->app.view;
  const ph::ui::GraspUi grasp = g_web->app.grasp;
  for (std::size_t i = 0; i < actions->size(); ++i) {
    const ph::ui::ScriptAction& a = (*actions)[i];
    std::string message;
    if (!ph::ui::apply_app_action(g_web->app, a, message)) message = "not available in a browser";
    if (!message.empty()) {
      g_web->app.studio = studio, g_web->app.view = view, g_web->app.grasp = grasp;
      g_web->reply = "script[" + std::to_string(i) + "] (" + a.action + "): " + message + " (nothing of the script was applied)";
      g_web->app.host.message = g_web->reply;
      return g_web->reply.c_str();
    }
  }
  return g_web->reply.c_str();
}

}  // extern "C"

// argv[1]: the preset of the page's #preset=NAME (web/shell.js), else the default one.
int main(int argc, char** argv) {
  static WebStudio web;  // lives as long as the page
  g_web = &web;
  if (!glfwInit()) {
    js_message("cannot start: the browser's GLFW emulation failed");
    return 1;
  }
  glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_ES_API);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
  web.window = glfwCreateWindow(1280, 800, "PH Shape Studio", nullptr, nullptr);
  if (!web.window) {
    js_message("cannot start: this browser gives no WebGL2 context");
    return 1;
  }
  glfwMakeContextCurrent(web.window);

  ph::ui::StudioApp& app = web.app;
  double css_w = 0, css_h = 0;
  emscripten_get_element_css_size("#canvas", &css_w, &css_h);
  app.side_panels = css_w >= 720;  // a phone: the 3D view gets the width; View > Side panels (P) shows them
  app.host.presets = presets();
  app.host.grasp_presets = presets("/assets/grasps");  // the Gripper window's (packed with their gripper and fingers)
  app.host.files = false;
  app.host.can_quit = false;
  app.host.clock_us = now_us;
  app.host.key_f1 = GLFW_KEY_F1, app.host.key_f12 = GLFW_KEY_F12;
  app.host.screenshot_download = true;
  app.host.download = [](const std::string& name, const std::string& text) {
    js_download(name.c_str(), text.c_str());
    g_web->app.host.message = "downloaded " + name;
  };
  app.host.upload = [] { js_pick_file(); };
  app.host.record_webm = [](bool start) { js_record_webm(start ? 1 : 0); };
  app.host.recording_webm = [] { return js_recording_webm() != 0; };

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  static ph::ui::WidgetScope widgets;  // the widgets' state (ui/plot.hpp), as long as the page, like `web`
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in a browser
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(web.window, true);
  glfwSetKeyCallback(web.window, on_key);  // in front of the backend's (on_key calls it)
  ImGui::GetIO().SetClipboardTextFn = [](void*, const char* text) {  // the GLFW emulation's are no-ops
    g_web->clipboard = text ? text : "";
    js_clipboard_write(g_web->clipboard.c_str());
  };
  ImGui::GetIO().GetClipboardTextFn = [](void*) -> const char* { return g_web->clipboard.c_str(); };
  ImGui_ImplOpenGL3_Init("#version 300 es");
  if (std::optional<std::string> e = app.renderer.init(true)) {
    js_message(("cannot start: " + *e).c_str());
    return 1;
  }
  bool loaded = false;
  std::string message = open_preset(web, argc > 1 ? argv[1] : kDefaultPreset, &loaded);
  if (!loaded) {
    open_preset(web, kDefaultPreset);
    web.app.host.message = message;  // the status bar says why the asked preset is not shown
    js_message(message.c_str());
  }
  app.studio.history = {};  // the first scene is where undo stops
  web.last_us = now_us();
  emscripten_set_main_loop_arg(frame, &web, 0, true);
  return 0;
}
