#pragma once
// The grasp scene's JSON (docs/gripper.md has the format, field by field) and the `phstudio grasp`
// summary.
#include <functional>
#include <string>

#include "core/grasp.hpp"
#include "core/json_io.hpp"

namespace ph::gripper {

// A finger's "actuator": "PATH" names an actuator preset (assets/actuators); the caller reads it (core
// reads no files) and hands back its JSON. Without a loader only inline "segments" are accepted.
using ActuatorLoader = std::function<Result<Json>(const std::string& path)>;
Result<GraspScene> grasp_scene_from_json(const Json& j, const ActuatorLoader& load = {});

// True for a document that declares "kind": "grasp".
bool is_grasp_scene(const Json& j);

// {"name", "holds", "messages", "approach_clear", "force_setpoint", "settle_from", "fingers": [{"name",
// "length", "pressures", "conformity_error", "contact_force", "reachable", ...}], "cap_shift"}: every
// number finite, SI units (docs/gripper.md lists every field).
OrderedJson grasp_summary_json(const GraspScene& scene, const GraspResult& r);

}  // namespace ph::gripper
