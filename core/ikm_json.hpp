#pragma once
// JSON in and out for the inverse kinematics (the `phstudio ikm` contract, docs/cli.md).
#include <nlohmann/json.hpp>

#include "core/ikm.hpp"
#include "core/result.hpp"

namespace ph {

// {"base": {"point": [x,y,z], "direction": [x,y,z]}, "tip": {...}, "length": L,
//  "energy": "bending"|"darboux" (optional)}. Errors name the JSON path; unknown fields are errors.
Result<IkmProblem> ikm_problem_from_json(const nlohmann::json& j);

// {"control_points": [[x,y,z] x 6], "preimage": [[w,x,y,z] x 3], "psi": [psi0, psi1, psi2], "mu": mu,
//  "length": L, "energy": E, "energy_kind": "...", "straight": bool,
//  "branches": [{"psi": [...], "mu": mu, "energy": E}, ...]}
nlohmann::ordered_json ikm_solution_to_json(const IkmSolution& s, EnergyKind kind);

// True when every number in j is finite (the output contract: no NaN or infinity ever leaves).
bool all_finite(const nlohmann::ordered_json& j);

// Two-space indented JSON with arrays of numbers kept on one line ([x, y, z]); numbers round-trip.
std::string dump_pretty(const nlohmann::ordered_json& j);

}  // namespace ph
