#pragma once
// The grasp presets of assets/grasps, read as the CLI reads them (paths relative to the scene), for the
// gripper's tests.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "core/grasp_json.hpp"
#include "core/json_io.hpp"

namespace ph::test {

inline std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline const std::string kAssets = std::string(PHSTUDIO_SOURCE_DIR) + "/assets/";

inline Result<Json> load_relative(const std::string& dir, const std::string& p) { return parse_json_text(slurp(dir + p), p); }

inline gripper::GraspScene preset(const std::string& name) {
  const std::string dir = kAssets + "grasps/";
  Result<gripper::GraspScene> s = gripper::grasp_scene_from_json(*parse_json_text(slurp(dir + name + ".json"), name),
                                                                 [&](const std::string& p) { return load_relative(dir, p); });
  EXPECT_TRUE(s) << s.error().message();
  return *s;
}

inline const char* const kPresets[] = {"cap30_sphere", "cap45_sphere", "cap60_sphere", "cap45_flat", "cap50_contour"};

}  // namespace ph::test
