#include "ui/camera_json.hpp"

#include <cmath>

#include "core/validation.hpp"

namespace ph::ui {

OrderedJson camera_to_json(const Camera& c) {
  OrderedJson j;
  j["target"] = {c.target.x(), c.target.y(), c.target.z()};
  j["distance"] = c.distance;
  j["yaw"] = c.yaw;
  j["pitch"] = c.pitch;
  j["fov"] = c.fov_y;
  if (c.orthographic) j["orthographic"] = true;
  return j;
}

std::string camera_to_text(const Camera& c) { return camera_to_json(c).dump(); }

namespace {
// "[lo, hi] rad" with enough digits to tell the bound (the pitch's are pi/2 less 1e-3 and 1e-6)
std::string range(double lo, double hi) { return "[" + format_number(lo) + ", " + format_number(hi) + "] rad"; }
}  // namespace

Result<Camera> camera_from_json(const Json& j) {
  if (std::optional<Error> e = check_fields(j, "camera", {"target", "distance", "yaw", "pitch", "fov", "orthographic"},
                                            {"target", "distance", "yaw", "pitch", "fov"}))
    return *e;
  Camera c;
  Result<Vec3> target = read_vec3(j["target"], "camera.target");
  if (!target) return target.error();
  c.target = *target;
  const auto number = [&](const char* key, double& out) -> std::optional<Error> {
    Result<double> v = read_number(j[key], std::string("camera.") + key);
    if (!v) return v.error();
    out = *v;
    return std::nullopt;
  };
  for (auto [key, out] : {std::pair<const char*, double*>{"distance", &c.distance}, {"yaw", &c.yaw}, {"pitch", &c.pitch}, {"fov", &c.fov_y}})
    if (std::optional<Error> e = number(key, *out)) return *e;
  if (!(c.distance > 0.0)) return Error{"camera.distance", format_number(c.distance), "must be > 0 m (the eye's distance from the target)"};
  if (!(c.pitch >= kMinPitch && c.pitch <= kMaxPitch))
    return Error{"camera.pitch", format_number(c.pitch), "must be within the camera's " + range(kMinPitch, kMaxPitch) + " (short of +-pi/2)"};
  if (!(c.fov_y >= kMinFov && c.fov_y <= kMaxFov))
    return Error{"camera.fov", format_number(c.fov_y), "must be within " + range(kMinFov, kMaxFov) + " (the vertical field of view)"};
  if (j.contains("orthographic")) {
    if (!j["orthographic"].is_boolean()) return Error{"camera.orthographic", show(j["orthographic"]), "must be true or false"};
    c.orthographic = j["orthographic"].get<bool>();
  }
  return c;
}

Result<Camera> camera_from_text(const std::string& text, const std::string& source) {
  Result<Json> j = parse_json_text(text, source);
  if (!j) return j.error();
  return camera_from_json(*j);
}

}  // namespace ph::ui
