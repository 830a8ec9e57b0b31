#pragma once
// Scene format v1 (docs/scene-format.md) and the plan's JSON Lines output.
#include "core/json_io.hpp"
#include "core/planner.hpp"

namespace ph {

// Every error names its JSON path: "obstacles[2].radius: must be > 0, got -1". Unknown fields are refused.
Result<Scene> scene_from_json(const Json& j);
OrderedJson scene_to_json(const Scene& s);  // every field, in the documented order (round-trips)

OrderedJson plan_step_to_json(const PlanStep& p);
OrderedJson plan_summary_to_json(const PlanSummary& s);

// The plan's per-step CSV (phstudio plan --format csv, the studio's File > Export run log): the fields of
// plan_step_to_json, in its order, flattened (a point: _x, _y, _z; control_points: cp<k>_x ...), each
// header naming its unit (SI: _m, _rad, _per_m, _m_per_s, _rad_per_s; none for ratios and words). A
// number is written exactly as the JSON Lines write it (the same digits, round-tripping); null (no
// obstacle: no clearance; no route) is an empty field.
std::string plan_csv_header();
std::string plan_step_csv_row(const PlanStep& p);  // one line, with its "\n"

}  // namespace ph
