#pragma once
// JSON load/save helpers shared by every command: strict parsing, reading fields with errors that
// name their JSON path, and writing with round-trip numbers.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/quaternion.hpp"
#include "core/result.hpp"

namespace ph {

using Json = nlohmann::json;           // input (keys looked up by name)
using OrderedJson = nlohmann::ordered_json;  // output (fields in the documented order)

// Parses text strictly: no NUL bytes, no duplicate keys in an object (the last would silently win),
// nesting at most 256 deep. Errors read "invalid JSON in <source>: ...".
Result<Json> parse_json_text(const std::string& text, const std::string& source);

// A short, single-line rendering of a value for error messages (at most ~60 characters).
std::string show(const Json& j);

// Refuses anything but an object holding only `allowed` keys and every `required` one.
std::optional<Error> check_fields(const Json& j, const std::string& path, const std::vector<std::string>& allowed,
                                  const std::vector<std::string>& required);
Result<Vec3> read_vec3(const Json& j, const std::string& path);    // [x, y, z], finite
Result<Quat> read_quat(const Json& j, const std::string& path);    // [w, x, y, z], finite
Result<double> read_number(const Json& j, const std::string& path);  // finite
Result<std::vector<Vec3>> read_points(const Json& j, const std::string& path);  // [[x,y,z], ...]

OrderedJson vec_json(const Vec3& v);
OrderedJson quat_json(const Quat& q);

// True when every number in j is finite (the output contract: no NaN or infinity ever leaves).
bool all_finite(const OrderedJson& j);

// Two-space indented JSON with arrays of numbers kept on one line ([x, y, z]); numbers round-trip.
std::string dump_pretty(const OrderedJson& j);

}  // namespace ph
