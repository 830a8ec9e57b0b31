#pragma once
// JSON in and out for the inverse kinematics (the `phstudio ikm` contract, docs/cli.md).
#include "core/ikm.hpp"
#include "core/json_io.hpp"

namespace ph {

// {"base": {"point": [x,y,z], "direction": [x,y,z]}, "tip": {...}, "length": L,
//  "energy": "bending"|"darboux" (optional)}. Errors name the JSON path; unknown fields are errors.
Result<IkmProblem> ikm_problem_from_json(const Json& j);
Result<EnergyKind> energy_kind_from_json(const Json& j, const std::string& path);

// {"control_points": [[x,y,z] x 6], "preimage": [[w,x,y,z] x 3], "psi": [psi0, psi1, psi2], "mu": mu,
//  "length": L, "energy": E, "energy_kind": "...", "straight": bool,
//  "branches": [{"psi": [...], "mu": mu, "energy": E}, ...]}
OrderedJson ikm_solution_to_json(const IkmSolution& s, EnergyKind kind);

}  // namespace ph
