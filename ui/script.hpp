#pragma once
// `phstudio --script FILE`: a JSON list of UI actions replayed on the studio, so the GUI can be tested
// and figures scripted without a person. Every action is what a mouse or key does in the studio.
//
//   [{"action": "drag", "point": 3, "to": [x, y, z], "mode": "inextensible", "steps": 10},
//    {"action": "drag", "point": 5, "by": [dx, dy, dz]}  (relative to the point's position),
//    {"action": "play", "steps": 200} (now), {"action": "play"} / {"action": "pause"} (playback: the
//    planner steps in real time at the speed), {"action": "step"}, {"action": "reset"},
//    {"action": "add_obstacle", "center": [x, y, z], "radius": r, "influence": rho0},
//    {"action": "move_obstacle", "index": i, "to": [x, y, z]}, {"action": "resize_obstacle", "index": i, "radius": r},
//    {"action": "delete_obstacle", "index": i}, {"action": "target", "to": [x, y, z]},
//    {"action": "undo"}, {"action": "redo"}, {"action": "select_branch", "index": i},
//    {"action": "turn_tip", "direction": [dx, dy, dz]}  (the tip direction handle: the tip held, length L),
//    {"action": "view", "preset": "front"|"side"|"top"|"iso"}, {"action": "overlay", "name": "ghosts", "on": true},
//    {"action": "screenshot", "file": "out.png"}, {"action": "frames", "count": n},
//    {"action": "save_scene", "file": "s.json"},
//    {"action": "bridge", "request": "connect", "rig": "127.0.0.1:5005", "codec": "json", "log": "x.log", "watchdog": 0.1},
//    {"action": "bridge", "request": "arm"|"run"|"hold"|"vent"|"estop"|"reset"|"disarm"|"disconnect"},
//    {"action": "bridge", "request": "replay", "file": "x.log"},
//    {"action": "grasp", "request": "open", "file": "assets/grasps/cap45_sphere.json"},
//    {"action": "grasp", "request": "push", "force": [fx, fy, 0]}, {"action": "grasp", "request": "seek", "time": t},
//    {"action": "grasp", "request": "play"|"pause"|"close"},
//    {"action": "grasp", "request": "envelope", "sweep": {"diameters": [35, 55, 5], "depths": [30, 34, 3],
//     "rims": 130, "shapes": ["sphere"], "push": 1, "push_direction": 180}, "wait": true}  (mm, deg; each
//     field missing: the window's sweep; wait: the action returns once every cap is computed),
//    {"action": "grasp", "request": "cancel_envelope"},
//    {"action": "grasp", "request": "open_cell", "cell": [shape, diameter, depth, rim]}  (the map's click),
//    the run's timeline (issue 21): {"action": "scrub", "time": t} or {"action": "scrub", "step": k} (-1: the
//    start), {"action": "step_back"}, {"action": "speed", "value": 0.1|0.25|0.5|1|2|5|"max"} (playback in
//    simulated s per wall s), {"action": "export_logs", "file": "run.csv"|"run.jsonl"} (phstudio plan's
//    contract for the whole timeline), {"action": "overlay", "name": "ghost_arms", "on": true, "every": 0.5},
//    the camera (issue 21): {"action": "copy_camera"} (File > Copy camera: its JSON on the clipboard),
//    {"action": "paste_camera"} (File > Paste camera: from the clipboard) or {"action": "paste_camera",
//    "text": "{\"target\": ...}"} (that text as if pasted; bad JSON fails the action, the camera unchanged),
//    File > Export video (issue 21): {"action": "export_video", "file": "run.mp4", "fps": 30, "from": 0,
//    "to": 2, "size": [W, H], "frames_per_frame": N} (fps, from, to, size optional: the dialog's; Start's
//    refusal fails the action; the export then runs a few frames a UI frame: as many as 30 ms of it allow,
//    or exactly N, 1..100000, where frames_per_frame is given: a script that does not hang on the clock),
//    {"action": "cancel_video"}]
#include <string>
#include <variant>
#include <vector>

#include "core/json_io.hpp"
#include "core/potential.hpp"
#include "ui/camera.hpp"
#include "ui/studio_model.hpp"

namespace ph::ui {

struct ScriptAction {
  std::string action;
  int index = 0;        // point / obstacle / branch
  int count = 1;        // steps / frames
  Vec3 to = Vec3::Zero();  // also: the grasp push's force
  bool relative = false;  // drag "by" instead of "to"
  double radius = 0.0;  // also: the grasp seek's time
  Obstacle obstacle;
  DragKind mode = DragKind::inextensible;
  PresetView view = PresetView::iso;
  std::string name, file;
  std::string rig, codec, log;  // bridge
  double watchdog = 0.0;        // bridge connect: the link's watchdog period (s); 0: the default
  bool on = true;
  bool wait = false;            // the envelope: return once every cap is computed
  Json sweep;                   // the envelope's sweep (null: the window's)
  std::vector<int> cell;        // open_cell: [shape, diameter, depth, rim]
  double time = 0.0;            // scrub: the time (s), when by_time; else the step is `index`
  bool by_time = false;
  double speed = 1.0;           // speed: simulated s per wall s (kSpeedMax: max)
  double every = 0.0;           // overlay ghost_arms: the interval (s); 0: unchanged
  std::string text;             // paste_camera: the pasted text, when has_text (else the clipboard's)
  bool has_text = false;
  double fps = 30.0, from = 0.0, until = -1.0;  // export_video: frames per simulated s, the range (until < 0: the end)
  int width = 1280, height = 720;               // export_video: the size
  int frames_per_frame = 0;                      // export_video: the frames each UI frame encodes (0: 30 ms' worth)
};

// Parses and validates the whole script first: nothing runs if any action is malformed. Errors name
// the action's index and field ("script[2].to: ...").
Result<std::vector<ScriptAction>> parse_script(const Json& j);

// Runs one action on the model. `frames`, `view`, `overlay`, `screenshot` need the window and are left
// to the caller (returns false for them); the others return true. An action that cannot be applied
// (a point at the boundary, an index out of range) sets `message`.
bool apply_model_action(Studio& s, const ScriptAction& a, std::string& message);

}  // namespace ph::ui
