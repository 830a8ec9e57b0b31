#include "ui/script.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "core/validation.hpp"
#include "ui/grasp_model.hpp"

namespace ph::ui {
namespace {

std::optional<Error> number_field(const Json& j, const std::string& path, const char* key, double lo, double hi, double& out) {
  if (!j.contains(key)) return Error{path + "." + key, "", "is required"};
  Result<double> r = read_number(j[key], path + "." + key);
  if (!r) return r.error();
  if (*r < lo || *r > hi) return Error{path + "." + key, format_number(*r), "must be from " + format_number(lo) + " to " + format_number(hi)};
  out = *r;
  return std::nullopt;
}

std::optional<Error> int_field(const Json& j, const std::string& path, const char* key, int lo, int hi, int& out, bool required = true) {
  if (!j.contains(key)) return required ? std::optional<Error>(Error{path + "." + key, "", "is required"}) : std::nullopt;
  double v = 0;
  if (auto e = number_field(j, path, key, lo, hi, v)) return e;
  if (v != std::floor(v)) return Error{path + "." + key, format_number(v), "must be an integer"};
  out = static_cast<int>(v);
  return std::nullopt;
}

std::optional<Error> point_field(const Json& j, const std::string& path, const char* key, Vec3& out) {
  if (!j.contains(key)) return Error{path + "." + key, "", "is required"};
  Result<Vec3> v = read_vec3(j[key], path + "." + key);
  if (!v) return v.error();
  if (v->cwiseAbs().maxCoeff() > 1e4) return Error{path + "." + key, format_vec(*v), "must lie within ±10000 m"};
  out = *v;
  return std::nullopt;
}

std::optional<Error> string_field(const Json& j, const std::string& path, const char* key, std::string& out) {
  if (!j.contains(key)) return Error{path + "." + key, "", "is required"};
  if (!j[key].is_string() || j[key].get<std::string>().empty()) return Error{path + "." + key, show(j[key]), "must be a non-empty string"};
  out = j[key].get<std::string>();
  return std::nullopt;
}

#define TRY(expr) \
  if (auto e_ = (expr)) return *e_

Result<ScriptAction> parse_action(const Json& j, const std::string& path) {
  if (!j.is_object() || !j.contains("action") || !j["action"].is_string())
    return Error{path, show(j), "must be an object with an \"action\" string"};
  ScriptAction a;
  a.action = j["action"].get<std::string>();
  const auto fields = [&](std::vector<std::string> allowed, std::vector<std::string> required) {
    allowed.push_back("action");
    return check_fields(j, path, allowed, required);
  };
  if (a.action == "drag") {
    TRY(fields({"point", "to", "by", "mode", "steps"}, {"point"}));
    TRY(int_field(j, path, "point", 1, 5, a.index));
    if (j.contains("to") == j.contains("by")) return Error{path, "", "needs exactly one of \"to\" (a point) or \"by\" (a displacement)"};
    a.relative = j.contains("by");
    TRY(point_field(j, path, a.relative ? "by" : "to", a.to));
    a.count = 10;
    TRY(int_field(j, path, "steps", 1, 10000, a.count, false));
    if (j.contains("mode")) {
      if (j["mode"] == "inextensible") a.mode = DragKind::inextensible;
      else if (j["mode"] == "free") a.mode = DragKind::free;
      else return Error{path + ".mode", show(j["mode"]), "must be \"inextensible\" or \"free\""};
    }
  } else if (a.action == "play") {  // with steps: run them now; without: start the playback (one step per frame)
    TRY(fields({"steps"}, {}));
    a.count = 0;
    TRY(int_field(j, path, "steps", 1, 1000000, a.count, false));
  } else if (a.action == "pause") {
    TRY(fields({}, {}));
  } else if (a.action == "scrub") {  // the timeline: a time (s) or a step index (-1: the start)
    TRY(fields({"time", "step"}, {}));
    if (j.contains("time") == j.contains("step")) return Error{path, show(j), "needs exactly one of \"time\" (s) and \"step\" (an index)"};
    if (j.contains("time")) {
      TRY(number_field(j, path, "time", 0.0, 1e7, a.time));
      a.by_time = true;
    } else {
      TRY(int_field(j, path, "step", -1, 10000000, a.index));
    }
  } else if (a.action == "speed") {  // playback speed: simulated seconds per wall second, or "max"
    TRY(fields({"value"}, {"value"}));
    if (j["value"] == "max") {
      a.speed = kSpeedMax;
    } else {
      Result<double> v = read_number(j["value"], path + ".value");
      if (!v) return v.error();
      if (std::find(std::begin(kPlaybackSpeeds), std::end(kPlaybackSpeeds), *v) == std::end(kPlaybackSpeeds) || *v == kSpeedMax)
        return Error{path + ".value", show(j["value"]), "must be 0.1, 0.25, 0.5, 1, 2, 5 or \"max\""};
      a.speed = *v;
    }
  } else if (a.action == "export_logs") {  // the run's per-step log: .csv or .jsonl by the file's name
    TRY(fields({"file"}, {"file"}));
    TRY(string_field(j, path, "file", a.file));
    const auto ends = [&](const std::string& e) { return a.file.size() > e.size() && a.file.compare(a.file.size() - e.size(), e.size(), e) == 0; };
    if (!ends(".csv") && !ends(".jsonl")) return Error{path + ".file", show(j["file"]), "must end in .csv or .jsonl (the log's format)"};
  } else if (a.action == "export_video") {  // File > Export video's Start (its checks are Start's own)
    TRY(fields({"file", "fps", "from", "to", "size", "frames_per_frame"}, {"file"}));
    if (j.contains("frames_per_frame")) TRY(int_field(j, path, "frames_per_frame", 1, 100000, a.frames_per_frame));
    TRY(string_field(j, path, "file", a.file));
    if (j.contains("fps")) TRY(number_field(j, path, "fps", -1e9, 1e9, a.fps));
    if (j.contains("from")) TRY(number_field(j, path, "from", -1e9, 1e9, a.from));
    if (j.contains("to")) TRY(number_field(j, path, "to", -1e9, 1e9, a.until));
    if (j.contains("size")) {
      const Json& s = j["size"];
      if (!s.is_array() || s.size() != 2 || !s[0].is_number_integer() || !s[1].is_number_integer())
        return Error{path + ".size", show(s), "must be [width, height] in pixels"};
      for (const Json& x : s)  // read as a double first: get<int>() of 1e12 or 2^64 - 1 wraps
        if (x.get<double>() < 0 || x.get<double>() > 1e6) return Error{path + ".size", show(s), "must be [width, height] in pixels, each 0 to 1000000"};
      a.width = s[0].get<int>(), a.height = s[1].get<int>();
    }
  } else if (a.action == "cancel_video") {
    TRY(fields({}, {}));
  } else if (a.action == "copy_camera") {
    TRY(fields({}, {}));
  } else if (a.action == "paste_camera") {  // the text is checked when pasted, as the menu's is
    TRY(fields({"text"}, {}));
    if (j.contains("text")) {
      if (!j["text"].is_string()) return Error{path + ".text", show(j["text"]), "must be a string (the camera's JSON text)"};
      a.text = j["text"].get<std::string>(), a.has_text = true;
    }
  } else if (a.action == "step" || a.action == "step_back" || a.action == "reset" || a.action == "undo" || a.action == "redo") {
    TRY(fields({}, {}));
  } else if (a.action == "add_obstacle") {
    TRY(fields({"center", "radius", "influence"}, {"center", "radius", "influence"}));
    TRY(point_field(j, path, "center", a.obstacle.center));
    TRY(number_field(j, path, "radius", 1e-4, 100.0, a.obstacle.radius));
    TRY(number_field(j, path, "influence", 1e-4, 100.0, a.obstacle.influence));
  } else if (a.action == "move_obstacle") {
    TRY(fields({"index", "to"}, {"index", "to"}));
    TRY(int_field(j, path, "index", 0, 999, a.index));
    TRY(point_field(j, path, "to", a.to));
  } else if (a.action == "resize_obstacle") {
    TRY(fields({"index", "radius"}, {"index", "radius"}));
    TRY(int_field(j, path, "index", 0, 999, a.index));
    TRY(number_field(j, path, "radius", 1e-4, 100.0, a.radius));
  } else if (a.action == "delete_obstacle" || a.action == "select_branch") {
    TRY(fields({"index"}, {"index"}));
    TRY(int_field(j, path, "index", 0, 999, a.index));
  } else if (a.action == "turn_tip") {  // the tip direction handle (issue 20)
    TRY(fields({"direction"}, {"direction"}));
    TRY(point_field(j, path, "direction", a.to));
  } else if (a.action == "target") {
    TRY(fields({"to"}, {"to"}));
    TRY(point_field(j, path, "to", a.to));
  } else if (a.action == "view") {
    TRY(fields({"preset"}, {"preset"}));
    const Json& p = j["preset"];
    if (p == "front") a.view = PresetView::front;
    else if (p == "side") a.view = PresetView::side;
    else if (p == "top") a.view = PresetView::top;
    else if (p == "iso") a.view = PresetView::iso;
    else return Error{path + ".preset", show(p), "must be \"front\", \"side\", \"top\" or \"iso\""};
  } else if (a.action == "overlay") {
    TRY(fields({"name", "on", "every"}, {"name", "on"}));
    TRY(string_field(j, path, "name", a.name));
    static const char* const names[] = {"grid", "axes", "influence", "bezier_polygon", "gl_polygon", "gl_nodes", "hodograph",
                                        "curvature_comb", "osculating_circle", "backbone", "route", "ghosts", "trail", "ghost_arms"};
    if (std::find(std::begin(names), std::end(names), a.name) == std::end(names))
      return Error{path + ".name", show(j["name"]),
                   "is not an overlay (grid, axes, influence, bezier_polygon, gl_polygon, gl_nodes, hodograph, curvature_comb, "
                   "osculating_circle, backbone, route, ghosts, trail, ghost_arms)"};
    if (!j["on"].is_boolean()) return Error{path + ".on", show(j["on"]), "must be true or false"};
    a.on = j["on"].get<bool>();
    if (j.contains("every")) {  // the ghost arms' interval (s)
      if (a.name != "ghost_arms") return Error{path + ".every", show(j["every"]), "applies to the ghost_arms overlay only"};
      TRY(number_field(j, path, "every", 0.05, 3600.0, a.every));
    }
  } else if (a.action == "screenshot" || a.action == "save_scene") {
    TRY(fields({"file"}, {"file"}));
    TRY(string_field(j, path, "file", a.file));
  } else if (a.action == "frames") {
    TRY(fields({"count"}, {"count"}));
    TRY(int_field(j, path, "count", 1, 10000, a.count));
  } else if (a.action == "bridge") {  // the Bridge panel: connect, replay, disconnect, or a request
    TRY(fields({"request", "rig", "codec", "log", "file", "watchdog"}, {"request"}));
    TRY(string_field(j, path, "request", a.name));
    static const char* const requests[] = {"connect", "disconnect", "replay", "arm", "run", "hold", "vent", "estop", "reset", "disarm"};
    if (std::find(std::begin(requests), std::end(requests), a.name) == std::end(requests))
      return Error{path + ".request", show(j["request"]), "is not a bridge request (connect, disconnect, replay, arm, run, hold, vent, estop, reset, disarm)"};
    if (a.name == "connect") TRY(string_field(j, path, "rig", a.rig));
    if (j.contains("watchdog")) TRY(number_field(j, path, "watchdog", 0.01, 10.0, a.watchdog));
    if (a.name == "replay") TRY(string_field(j, path, "file", a.file));
    if (j.contains("log")) TRY(string_field(j, path, "log", a.log));
    if (j.contains("codec")) {
      TRY(string_field(j, path, "codec", a.codec));
      if (a.codec != "json" && a.codec != "f64") return Error{path + ".codec", show(j["codec"]), "must be \"json\" or \"f64\""};
    }
  } else if (a.action == "grasp") {  // the Gripper window: open a grasp scene, push the cap, seek, play, pause, close; the envelope
    TRY(fields({"request", "file", "force", "time", "sweep", "wait", "cell"}, {"request"}));
    TRY(string_field(j, path, "request", a.name));
    static const char* const requests[] = {"open", "push", "seek", "play", "pause", "close", "envelope", "cancel_envelope", "open_cell"};
    if (std::find(std::begin(requests), std::end(requests), a.name) == std::end(requests))
      return Error{path + ".request", show(j["request"]), "is not a grasp request (open, push, seek, play, pause, close, envelope, cancel_envelope, open_cell)"};
    if (a.name == "envelope") {
      if (j.contains("sweep")) {
        Result<gripper::EnvelopeSpec> e = envelope_spec_from_json(j["sweep"], gripper::EnvelopeSpec{}, path + ".sweep");
        if (!e) return e.error();
        a.sweep = j["sweep"];
      }
      if (j.contains("wait")) {
        if (!j["wait"].is_boolean()) return Error{path + ".wait", show(j["wait"]), "must be true or false"};
        a.wait = j["wait"].get<bool>();
      }
    }
    if (a.name == "open_cell") {
      if (!j.contains("cell")) return Error{path + ".cell", "missing", "is required: [shape, diameter, depth, rim] indices into the sweep"};
      const Json& c = j["cell"];
      if (!c.is_array() || c.size() != 4 || !std::all_of(c.begin(), c.end(), [](const Json& x) { return x.is_number_integer() && x.get<int>() >= 0 && x.get<int>() < 50; }))
        return Error{path + ".cell", show(c), "must be [shape, diameter, depth, rim]: four indices from 0 to 49"};
      for (const Json& x : c) a.cell.push_back(x.get<int>());
    }
    if (a.name == "open") TRY(string_field(j, path, "file", a.file));
    if (a.name == "push") {
      if (!j.contains("force")) return Error{path + ".force", "missing", "is required: [fx, fy, 0] in N"};
      Result<Vec3> f = read_vec3(j["force"], path + ".force");
      if (!f) return f.error();
      if (f->norm() > 20 || f->z() != 0) return Error{path + ".force", format_vec(*f), "must be horizontal and at most 20 N"};
      a.to = *f;
    }
    if (a.name == "seek") {
      if (!j.contains("time")) return Error{path + ".time", "missing", "is required (s on the gripper's clock)"};
      Result<double> t = read_number(j["time"], path + ".time");
      if (!t) return t.error();
      if (*t < 0 || *t > 1000) return Error{path + ".time", format_number(*t), "must be from 0 to 1000 s"};
      a.radius = *t;
    }
  } else {
    return Error{path + ".action", show(j["action"]),
                 "is not an action (drag, play, pause, step, reset, add_obstacle, move_obstacle, resize_obstacle, delete_obstacle, target, "
                 "undo, redo, select_branch, turn_tip, view, overlay, screenshot, frames, save_scene, bridge, grasp, scrub, step_back, speed, "
                 "export_logs, copy_camera, paste_camera, export_video, cancel_video)"};
  }
  return a;
}

}  // namespace

Result<std::vector<ScriptAction>> parse_script(const Json& j) {
  if (!j.is_array()) return Error{"script", show(j), "must be a JSON array of actions"};
  if (j.size() > 100000) return Error{"script", std::to_string(j.size()) + " actions", "must hold at most 100000 actions"};
  std::vector<ScriptAction> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    Result<ScriptAction> a = parse_action(j[i], "script[" + std::to_string(i) + "]");
    if (!a) return a.error();
    out.push_back(*a);
  }
  return out;
}

bool apply_model_action(Studio& s, const ScriptAction& a, std::string& message) {
  message.clear();
  const int n_obstacles = static_cast<int>(s.doc.scene.obstacles.size());
  const auto bad_index = [&] { message = a.action + ": no obstacle " + std::to_string(a.index) + " (the scene has " + std::to_string(n_obstacles) + ")"; };
  if (a.action == "drag") {  // in `count` increments, as a mouse would, from the point's current position
    begin_edit(s);
    const Vec3 from = s.doc.shape.polygon[a.index], to = a.relative ? Vec3(from + a.to) : a.to;
    for (int k = 1; k <= a.count; ++k) {
      message = drag_point(s, a.index, from + (to - from) * (double(k) / a.count), a.mode);
      if (!message.empty() || s.at_boundary) break;
    }
  } else if (a.action == "play") {
    s.run.playing = true;
    if (a.count == 0) return true;  // playback in the frames that follow
    for (int k = 0; k < a.count && s.run.playing; ++k) planner_step(s);
    s.run.playing = false;
  } else if (a.action == "pause") {
    s.run.playing = false;
  } else if (a.action == "step") {
    planner_step(s);
  } else if (a.action == "step_back") {
    s.run.playing = false;
    planner_step_back(s);
  } else if (a.action == "scrub") {
    s.run.playing = false;
    if (timeline_size(s) == 0) {
      message = "scrub: the run has no steps yet (play first)";
      return true;
    }
    scrub_to(s, a.by_time ? step_at_time(s, a.time) : a.index);
  } else if (a.action == "speed") {
    s.run.speed = a.speed, drop_carry(s.run);
  } else if (a.action == "reset") {
    planner_reset(s);
  } else if (a.action == "add_obstacle") {
    begin_edit(s);
    add_obstacle(s, a.obstacle);
  } else if (a.action == "move_obstacle" || a.action == "resize_obstacle" || a.action == "delete_obstacle") {
    if (a.index >= n_obstacles) {
      bad_index();
      return true;
    }
    begin_edit(s);
    Obstacle o = s.doc.scene.obstacles[a.index];
    if (a.action == "move_obstacle") o.center = a.to, set_obstacle(s, a.index, o);
    else if (a.action == "resize_obstacle") o.radius = a.radius, set_obstacle(s, a.index, o);
    else delete_obstacle(s, a.index);
  } else if (a.action == "target") {
    begin_edit(s);
    set_target(s, a.to);
  } else if (a.action == "undo") {
    undo(s);
  } else if (a.action == "redo") {
    redo(s);
  } else if (a.action == "turn_tip") {
    begin_edit(s);
    message = turn_tip(s, a.to);
  } else if (a.action == "select_branch") {
    if (a.index >= static_cast<int>(s.derived.branches.size())) {
      message = "select_branch: no branch " + std::to_string(a.index) + " (the polygon has " + std::to_string(s.derived.branches.size()) + ")";
      return true;
    }
    post_message(s, Severity::info, select_branch(s, a.index));  // reported in the log, as the UI's switch is
  } else {
    return false;
  }
  return true;
}

}  // namespace ph::ui
