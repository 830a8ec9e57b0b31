#pragma once
// The studio's per-frame function: input in the viewport (picking, dragging, camera), the planner's
// playback, the 3D view and every panel. The platform (GLFW window, EGL headless, browser canvas) calls
// studio_frame() once per frame between its own backend NewFrame and SwapBuffers.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ui/bridge_panel.hpp"
#include "ui/grasp_model.hpp"
#include "ui/plot.hpp"
#include "ui/renderer.hpp"
#include "ui/script.hpp"
#include "ui/studio_model.hpp"
#include "ui/video.hpp"

namespace ph::ui {

struct StudioApp;

// What the platform provides to the UI, and what the UI asks of it.
struct Host {
  std::vector<std::string> presets;  // scene preset files, by path
  std::vector<std::string> grasp_presets;  // the gripper's grasp scenes (assets/grasps), by path
  std::vector<std::string> recent;   // recently opened or saved scenes (most recent first)
  bool files = true;                 // local files can be read and written (not in a browser)
  bool can_quit = true;
  double frame_ms = 0.0;             // the last frame's time, measured by the platform
  std::function<double()> clock_us;  // a monotonic clock (core has none); may be empty
  int key_f1 = -1, key_f12 = -1;     // the platform's key indices (ImGui 1.86 has no function keys);
                                     // letters are their upper-case ASCII codes (GLFW's convention)
  // a browser (files == false): hand a file to the user (a download), ask the user for a scene file
  // (the platform calls load_scene_text with its text later); either may be empty
  std::function<void(const std::string& name, const std::string& text)> download;
  std::function<void()> upload;
  // a browser: File > Export video (WebM), the canvas recorded by the browser's MediaRecorder: start
  // (true) or stop and download it (false), and whether it is recording (web/shell.js); empty elsewhere
  std::function<void(bool start)> record_webm;
  std::function<bool()> recording_webm;
  // requests, served by the platform after the frame
  std::string screenshot_path;       // write the frame to this PNG
  bool screenshot_download = false;  // a browser: F12 and File > Download screenshot, served as a download
  bool quit = false;
  std::string message;               // a one-line notice shown in the status bar
  BridgeHost* bridge = nullptr;      // the link to a rig (the desktop); none: the Bridge panel replays only
  int key_estop = -1;                // F9: the e-stop, whatever has focus
  // the desktop: File > Export video's encoder (app/video_encoder: an ffmpeg child) and its frames (the 3D
  // view drawn offscreen, RGBA rows top first); either empty: no Export video item
  std::function<std::unique_ptr<VideoEncoder>(const std::string& path, int width, int height, double fps, std::string& why)> open_video;
  std::function<std::vector<unsigned char>(StudioApp& app, const Studio& s, const ViewState& v, int width, int height)> draw_video_frame;
  float ui_scale = 1.0f;             // the UI's scale beyond the framebuffer's (HiDPI on X11: GLFW's content
                                     // scale): pick radii and the dead zone are this many pixels per display pixel
};

// The Gripper window (ui/grasp_ui.cpp): the grasp and its envelope, its 3D view's camera and the push's settings.
struct GraspUi {
  GraspModel model;
  bool open = false;
  float yaw = 0.7f, pitch = 0.35f, zoom = 1.0f;
  int finger = 0;                             // whose curvatures the plot shows
  double push_force = 1.0, push_azimuth = 180.0;  // N, degrees (180: away from the thumb)
  bool show_envelope = false;                 // select the Envelope tab on the next frame (scripts)
  int open_cell = -1;                         // the envelope's cell clicked, opened at the next frame's start
};

// Picking overlapping handles (issue 20): the GL points 1..5 within radius_px of the pixel, the nearest
// on screen first, and among those within 2 px of each other on screen the nearest the camera first.
std::vector<int> handles_under(const Camera& c, const std::vector<Vec3>& polygon, const Vec2& pixel, const Vec2& vp, double radius_px);
// The handle a click picks: the first candidate, or on a repeated click (within 3 px of the last one,
// the same candidates) the next one in turn, so coincident handles (GL points 0/1 and 4/5 of a short
// straight arm) can all be grabbed.
struct PickCycle {
  Vec2 last = Vec2::Constant(-1e9);
  std::vector<int> candidates;
  int index = 0;
};
std::optional<int> pick_handle(PickCycle& cycle, const std::vector<int>& candidates, const Vec2& pixel);

// File > Export video (the desktop, issue 21): the dialog's fields and the export running. Start copies
// the run (its timeline is shared, not copied) and the view, so the studio goes on while it encodes: each
// UI frame draws and encodes frames until its budget is spent (video_export_frame), the progress bar shows
// frames done of total, Cancel stops ffmpeg and removes the partial file.
struct VideoDialog {
  bool open = false;
  char path[512] = "phstudio_run.mp4";
  double fps = 30.0, from = 0.0, to = -1.0;  // s of simulated time; to < 0: the run's last step
  int width = 1280, height = 720;
  std::optional<VideoExport> job;            // running, or the last one's outcome (the dialog shows it)
  std::shared_ptr<Studio> run;               // the run as it was at Start, scrubbed frame by frame
  ViewState view;                            // the view at Start (its camera, its overlays)
  std::unique_ptr<VideoEncoder> encoder;
  std::string error;                         // why Start refused ("" when it did not)
  int frames_per_frame = 0;                  // the frames a UI frame encodes: 0, as many as 30 ms allow; N: N (a script's)
};

struct StudioApp {
  Studio studio;
  ViewState view;
  Renderer renderer;
  Host host;
  bool show_help = false;
  bool panels = true;        // off: the 3D view fills the frame (phstudio render --panels off)
  bool side_panels = true;   // the Scene and Shape panels (off: menu and status bars only)
  bool inextensible = true;  // the drag mode (Ctrl held: the other one)
  // drag in progress (view state)
  enum class Dragging { none, point, obstacle, target, orbit, pan, tip_direction } dragging = Dragging::none;
  PickCycle pick_cycle;  // repeated clicks on overlapping handles cycle through them
  // camera input (view state): an orbit or a pan starts at the press and moves the camera only once
  // the pointer has left the dead zone (kDragDeadZonePx); positions in viewport pixels
  Vec2 press_px = Vec2::Zero(), last_px = Vec2::Zero();
  bool press_moved = false;
  std::optional<PresetView> pending_view;  // a preset view asked before the viewport was laid out
  bool follow_arm = false;                 // View > Follow the arm: the orbit centre moves with the base
  std::optional<Vec3> followed_base;
  // messages and numbers (issue 20): the log window (a click on the status bar), the host.message last
  // posted to the log, the pressure unit of every panel, F12's screenshot (1x or 2x, opaque or not)
  bool show_log = false;
  std::string posted_message;
  std::string status_text;  // what the status bar showed in the last frame (its figures | its message, elided)
  PressureUnit pressure_unit = PressureUnit::bar;
  int screenshot_scale = 1;
  bool screenshot_transparent = false;
  std::string open_path, save_path;  // the File menu's path fields
  BridgeUi bridge;                   // the Bridge panel
  GraspUi grasp;                     // the Gripper window
  VideoDialog video;                 // File > Export video
};

// The Gripper window: the palm, fingers and cap in 3D, desired against achieved shapes, the curvature
// and force plots, and the push button (thesis chapter 5; docs/gripper.md).
void gripper_window(StudioApp& app);
// Opens a grasp scene in the Gripper window: "opened ..." or why not.
std::string open_grasp(StudioApp& app, const std::string& path);

// The Bridge panel's per-frame work (ui/bridge_ui.cpp): the link's snapshot, the goal following the
// arm, the measured shape for the view, the replay's clock; and the panel itself.
void bridge_frame(StudioApp& app);
void bridge_panel(StudioApp& app);
// Connects to app.bridge.connect.rig with the arm's shape and the actuator's limits: "" or why not.
std::string bridge_connect(StudioApp& app);
// Loads a recorded session for replay: "" or why not.
std::string bridge_load_replay(StudioApp& app, const std::string& path);
// The Bridge panel's state for --dump-state.
OrderedJson bridge_state_json(const StudioApp& app);

// A preset view framing the scene in the current viewport: 4 (iso) is the opening view
// (opening_camera over framing_points(opening)); 1-3 the plane views fitted to the same points.
void set_view(StudioApp& app, PresetView v);

// The points a framing fits (world frame, at the time shown): `opening` the arm, its base, the target and
// the obstacles near the way from the base to the target (within L + radius of that segment); `scene`
// all of it with every obstacle (obstacles with their influence shells; the arm with its tube and
// handles, the base with its box or plate); `arm` the arm's curve alone; `selection` the selected obstacle (with its
// influence shell), GL point or target (a sphere of L/4 about it), else the arm. Spheres are sampled at
// 14 points of their surface.
enum class Framing { opening, scene, arm, selection };
std::vector<Vec3> framing_points(const StudioApp& app, Framing what);
// F (selection) and Home (scene): fit the view to framing_points, keeping its direction.
void frame_view(StudioApp& app, Framing what);
// The wheel's limits: no nearer the orbit centre than L / 10, no farther than 50 scene sizes, the eye
// never inside an obstacle.
ZoomLimits zoom_limits(const StudioApp& app);
// View > Follow the arm, once a frame: while on, the orbit centre moves by the shown base's motion
// since the last frame (the view's direction and distance are kept); off, it forgets the base.
void follow_arm(StudioApp& app);
// {"target": [x, y, z], "distance": d, "yaw": a, "pitch": b, "fov": f} (m, rad; "orthographic": true
// for a plane view): --dump-state's camera, ui/camera_json.hpp's camera_to_json.
OrderedJson camera_json(const Camera& c);
// File > Copy camera: the view's camera as one line of JSON (camera_to_text) on the clipboard (ImGui's:
// GLFW's on the desktop), noted in the status bar; returns the text.
std::string copy_camera(StudioApp& app);
// File > Paste camera: the camera of JSON text (camera_from_text) becomes the view's; bad text changes
// nothing and its error ("Paste camera: camera.pitch: ...") goes to the status bar. "" or that error.
std::string paste_camera(StudioApp& app, const std::string& text);

// Loads a scene file into the app (studio, camera, recent files). An error message, or "".
// `loaded` (optional) says whether the scene was replaced.
std::string open_scene(StudioApp& app, const std::string& path, bool* loaded = nullptr);
std::string save_scene(StudioApp& app, const std::string& path);
// Loads a scene from its JSON text (path names it in messages and becomes the scene's path).
std::string load_scene_text(StudioApp& app, const std::string& text, const std::string& path, bool* loaded = nullptr);

// One frame at a framebuffer of width x height pixels: ImGui::NewFrame() .. render. The GL context is
// current and the platform's ImGui backend has begun its frame.
void studio_frame(StudioApp& app, int width, int height);

// One script action (ui/script.hpp) on the app: the model's actions, `view`, `overlay` and `save_scene`.
// Returns false for the platform's own (`frames`, `screenshot`); a failure sets `message`.
bool apply_app_action(StudioApp& app, const ScriptAction& a, std::string& message);

// Posts host.message to the studio's log when it is new (its severity from its words: "cannot ...",
// "... is not a number": an error), tied to the drag's boundary when it came during a boundary stop;
// clears host.message when the state it was tied to has ended. studio_frame calls it each frame.
void post_host_message(StudioApp& app);
// A notice for the status bar and the log, now (posted again when the same text comes again: a second
// save says so too); without a severity, it is judged from the words (as post_host_message does).
void notify(StudioApp& app, const std::string& text, Severity severity);
void notify(StudioApp& app, const std::string& text);

// File > Export video. start_video_export checks the dialog's fields (fps, from, to against the run,
// the size even) and opens the encoder: "" or why not. video_export_frame, once a UI frame (after it is
// drawn), encodes the next frames, each the run's copy scrubbed to its step (VideoSchedule) and drawn by
// host.draw_video_frame, until over_budget() (null: one frame a call); the last one finishes the file.
// cancel_video_export stops it: the encoder aborted, no file left. Each end is posted to the log.
std::string start_video_export(StudioApp& app);
void video_export_frame(StudioApp& app, const std::function<bool()>& over_budget);
void cancel_video_export(StudioApp& app);
void video_dialog(StudioApp& app);  // the dialog's window (studio_frame draws it while open)

// The CSV of a plot: a header line and one row per sample (exported by the Plots panel).
std::string plot_csv(const Studio& s, const std::string& plot);
extern const char* const kPlotNames[];  // "arc", "energy", "tip_error", "clearance", "control_points", "pressures"

}  // namespace ph::ui
