#pragma once
// The camera as a small JSON (issue 21: File > Copy camera / Paste camera, `phstudio render --camera
// FILE`, `phstudio --camera FILE`, --dump-state's `camera`), so that a figure can be reproduced exactly:
//
//   {"target": [x, y, z], "distance": d, "yaw": a, "pitch": b, "fov": f}
//
// target in m (the orbit centre, world frame, z up), distance in m (eye to target), yaw, pitch and fov
// in radians (yaw about +z, pitch above the ground plane, fov the vertical field of view), as
// --dump-state prints them. "orthographic": true is written for the plane views (front, side, top) and
// may be given (default false). The numbers are written with round-trip digits: a camera written and
// read back is the same camera bit for bit. No GL, no ImGui.
#include <string>

#include "core/json_io.hpp"
#include "ui/camera.hpp"

namespace ph::ui {

OrderedJson camera_to_json(const Camera& c);
// One line of JSON text: what Copy camera puts on the clipboard.
std::string camera_to_text(const Camera& c);

// Reads a camera, refusing with the field, the value and the reason: a missing or unknown field, a
// number that is not finite, a target that is not 3 numbers, distance <= 0, a pitch outside
// [kMinPitch, kMaxPitch], a fov outside [kMinFov, kMaxFov] (ui/camera.hpp). Fields are named
// "camera.pitch", etc.
Result<Camera> camera_from_json(const Json& j);
// The same from JSON text (a file's, the clipboard's); `source` names it in a syntax error.
Result<Camera> camera_from_text(const std::string& text, const std::string& source);

}  // namespace ph::ui
