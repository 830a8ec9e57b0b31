// Replays the fuzz targets' seeds and every input a fuzzer ever crashed on (tests/fuzz/regressions/,
// named TARGET-crash-...) through the same checks (tests/fuzz/fuzz_checks.hpp): a crash found once
// stays tested.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/fuzz/fuzz_checks.hpp"

namespace fs = std::filesystem;

TEST(FuzzRegressions, SeedsAndEveryRecordedCrashDecodeWithoutFault) {
  const fs::path root = fs::path(PHSTUDIO_SOURCE_DIR) / "tests/fuzz";
  int replayed = 0;
  for (const char* dir : {"seeds/command", "seeds/telemetry", "seeds/scene", "regressions"})
    for (const auto& e : fs::directory_iterator(root / dir)) {
      const std::string name = e.path().filename().string();
      if (name.front() == '.') continue;
      std::ifstream f(e.path(), std::ios::binary);
      std::stringstream ss;
      ss << f.rdbuf();
      const std::string bytes = ss.str(), where = std::string(dir) + "/" + name;
      SCOPED_TRACE(where);
      if (where.find("command") != std::string::npos) ph::fuzz::check_command(bytes);
      else if (where.find("telemetry") != std::string::npos) ph::fuzz::check_telemetry(bytes);
      else ph::fuzz::check_scene(bytes);
      ++replayed;
    }
  EXPECT_GE(replayed, 6);
  // the seeds are valid: each decodes (the fuzzer starts from real packets)
  std::ifstream f(root / "seeds/command/f64_bigendian", std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_TRUE(ph::bridge::decode_command(ss.str(), ph::bridge::Codec::f64));
}
