// The camera as JSON (issue 21, ui/camera_json.hpp): written and read back bit for bit, refused with the
// field, the value and the reason on both sides of every bound; File > Copy camera / Paste camera on
// ImGui's clipboard (headless context), a bad paste changing nothing and naming its error.
#include <gtest/gtest.h>
#include <imgui.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "core/scene_json.hpp"
#include "core/validation.hpp"
#include "ui/camera_json.hpp"
#include "ui/script.hpp"
#include "ui/studio_ui.hpp"

namespace ph::ui {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_camera(const Camera& a, const Camera& b) {
  for (int k = 0; k < 3; ++k)
    if (!same_bits(a.target[k], b.target[k])) return false;
  return same_bits(a.distance, b.distance) && same_bits(a.yaw, b.yaw) && same_bits(a.pitch, b.pitch) && same_bits(a.fov_y, b.fov_y) &&
         a.orthographic == b.orthographic;
}

Camera random_camera(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Camera c;
  const auto wide = [&] { return (u(rng) - 0.5) * std::pow(10.0, 6.0 * u(rng) - 3.0); };  // 1e-3 .. 1e3, any sign
  c.target = Vec3(wide(), wide(), wide());
  c.distance = std::pow(10.0, 8.0 * u(rng) - 4.0);
  c.yaw = (u(rng) - 0.5) * 40.0;
  c.pitch = kMinPitch + u(rng) * (kMaxPitch - kMinPitch);
  c.fov_y = kMinFov + u(rng) * (kMaxFov - kMinFov);
  c.orthographic = u(rng) < 0.3;
  return c;
}

// The text's camera with one field replaced by `value` (JSON text), or removed (value empty).
std::string with_field(const std::string& key, const std::string& value) {
  Json j = Json::parse(R"({"target": [0.1, -0.2, 0.3], "distance": 1.5, "yaw": -0.6, "pitch": 0.45, "fov": 0.7})");
  if (value.empty()) j.erase(key);
  else j[key] = Json::parse(value);
  return j.dump();
}

std::string refusal(const std::string& text) {
  Result<Camera> c = camera_from_text(text, "test");
  return c ? "" : c.error().message();
}

std::string num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

// 2000 seeded cameras (targets 1e-3 to 1e3 m, distances 1e-4 to 1e4 m, any yaw, the whole pitch and
// fov ranges, some orthographic) written and read back: the same doubles bit for bit, the same keys in
// the agreed order; --dump-state's camera_json is the same writer.
TEST(CameraJson, RoundTripsBitForBit) {
  std::mt19937_64 rng(21);
  int exact = 0;
  for (int i = 0; i < 2000; ++i) {
    const Camera c = random_camera(rng);
    const std::string text = camera_to_text(c);
    Result<Camera> back = camera_from_text(text, "test");
    ASSERT_TRUE(back) << text << ": " << back.error().message();
    exact += same_camera(*back, c);
    EXPECT_EQ(camera_json(c).dump(), text);
  }
  EXPECT_EQ(exact, 2000);
  std::vector<std::string> keys;
  Camera c;
  const OrderedJson written = camera_to_json(c);
  for (auto it = written.begin(); it != written.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"target", "distance", "yaw", "pitch", "fov"}));  // perspective: the five
  c.orthographic = true;
  EXPECT_EQ(camera_to_json(c)["orthographic"], true);
  // orthographic is optional on input and false by default
  Result<Camera> p = camera_from_text(with_field("orthographic", ""), "test");
  ASSERT_TRUE(p);
  EXPECT_FALSE(p->orthographic);
  EXPECT_TRUE(camera_from_text(with_field("orthographic", "true"), "test")->orthographic);
}

// Each refusal names the field, the value and the reason.
TEST(CameraJson, RefusesBadFieldsNamingFieldValueAndReason) {
  for (const char* key : {"target", "distance", "yaw", "pitch", "fov"})
    EXPECT_EQ(refusal(with_field(key, "")), std::string("camera.") + key + ": is required") << key;
  EXPECT_EQ(refusal(with_field("zoom", "2")), "camera.zoom: unknown field (expected target, distance, yaw, pitch, fov, orthographic)");
  EXPECT_NE(refusal("[1, 2]").find("must be a JSON object"), std::string::npos);
  EXPECT_NE(refusal("{\"target\": [0, 0").find("invalid JSON in test"), std::string::npos);
  EXPECT_NE(refusal("").find("invalid JSON"), std::string::npos);
  EXPECT_EQ(refusal(with_field("target", "[1, 2]")), "camera.target: must be an array of 3 numbers, got [1,2]");
  EXPECT_EQ(refusal(with_field("target", "[1, \"a\", 2]")), "camera.target[1]: must be a number, not a string, got \"a\"");
  EXPECT_EQ(refusal(with_field("yaw", "\"0.3\"")), "camera.yaw: must be a number, not a string, got \"0.3\"");
  EXPECT_EQ(refusal(with_field("orthographic", "1")), "camera.orthographic: must be true or false, got 1");
  // non-finite: JSON text has no NaN and the strict parser refuses 1e999 (no infinity from text); a Json
  // value built in code can hold them and is refused field by field
  for (const char* key : {"distance", "yaw", "pitch", "fov"}) {
    std::string text = with_field(key, "0");
    const std::string at = std::string("\"") + key + "\":0";
    text.replace(text.find(at), at.size(), std::string("\"") + key + "\":1e999");
    EXPECT_EQ(refusal(text), "invalid JSON in test: number overflow parsing '1e999'") << text;
    for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
      Json j = Json::parse(with_field(key, "0"));
      j[key] = bad;
      Result<Camera> c = camera_from_json(j);
      ASSERT_FALSE(c) << key;
      EXPECT_EQ(c.error().message(), std::string("camera.") + key + ": must be a finite number, got " + format_number(bad));
    }
  }
  Json j = Json::parse(with_field("target", "[0, 0, 0]"));
  j["target"][1] = -HUGE_VAL;
  EXPECT_EQ(camera_from_json(j).error().message(), "camera.target[1]: must be a finite number, got -inf");
}

// The bounds, both sides: distance > 0; pitch in [kMinPitch, kMaxPitch] (the orbit's clamp, the top view at
// kMaxPitch); fov in [kMinFov, kMaxFov]. The next double outside each bound is refused, the bound taken.
TEST(CameraJson, TakesEachBoundAndRefusesTheNextDoubleBeyondIt) {
  const auto ok = [](const std::string& key, double v) { return refusal(with_field(key, num(v))).empty(); };
  EXPECT_TRUE(ok("distance", 5e-324));  // the least positive double
  EXPECT_TRUE(ok("distance", 1e6));
  EXPECT_EQ(refusal(with_field("distance", "0")), "camera.distance: must be > 0 m (the eye's distance from the target), got 0");
  EXPECT_EQ(refusal(with_field("distance", "-0.5")), "camera.distance: must be > 0 m (the eye's distance from the target), got -0.5");
  EXPECT_TRUE(ok("pitch", kMaxPitch));
  EXPECT_TRUE(ok("pitch", kMinPitch));
  EXPECT_FALSE(ok("pitch", std::nextafter(kMaxPitch, 2.0)));
  EXPECT_FALSE(ok("pitch", std::nextafter(kMinPitch, -2.0)));
  EXPECT_EQ(refusal(with_field("pitch", "1.6")), "camera.pitch: must be within the camera's [-1.5697963267948967, 1.5707953267948966] rad (short of +-pi/2), got 1.6");
  EXPECT_TRUE(ok("fov", kMinFov));
  EXPECT_TRUE(ok("fov", kMaxFov));
  EXPECT_FALSE(ok("fov", std::nextafter(kMinFov, 0.0)));
  EXPECT_FALSE(ok("fov", std::nextafter(kMaxFov, 4.0)));
  EXPECT_EQ(refusal(with_field("fov", "0")), "camera.fov: must be within [0.01, 3] rad (the vertical field of view), got 0");
  EXPECT_TRUE(ok("yaw", -1e6));  // any finite yaw
  // the camera's own orbit stays within what the parser takes: a drag past the poles
  Camera c;
  orbit(c, 0.0, 1e6);
  EXPECT_EQ(c.pitch, kMaxPitch);
  EXPECT_TRUE(camera_from_text(camera_to_text(c), "test"));
  orbit(c, 0.0, -1e7);
  EXPECT_EQ(c.pitch, kMinPitch);
  EXPECT_TRUE(camera_from_text(camera_to_text(c), "test"));
  EXPECT_EQ(preset_camera(PresetView::top, Vec3::Zero(), 1.0).pitch, kMaxPitch);
}

// File > Copy camera and Paste camera, through ImGui's clipboard (a headless context: ImGui's own), and
// the script actions that run the same code.
class CameraClipboard : public ::testing::Test {
 protected:
  void SetUp() override {
    ImGui::CreateContext();
    widgets_ = std::make_unique<WidgetScope>();
    std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json");
    std::stringstream ss;
    ss << f.rdbuf();
    app_.studio = make_studio(scene_from_json(parse_json_text(ss.str(), "scene").value()).value());
    app_.view.camera.target = Vec3(0.123456789, -0.2, 0.05), app_.view.camera.distance = 1.7320508075688772, app_.view.camera.yaw = 2.5;
  }
  void TearDown() override {
    widgets_.reset();
    ImGui::DestroyContext();
  }
  std::unique_ptr<WidgetScope> widgets_;
  StudioApp app_;
};

TEST_F(CameraClipboard, CopyThenPasteGivesTheCameraBackAndABadPasteChangesNothing) {
  const Camera original = app_.view.camera;
  const std::string text = copy_camera(app_);
  EXPECT_EQ(std::string(ImGui::GetClipboardText()), text);
  EXPECT_EQ(text, camera_to_text(original));
  EXPECT_NE(app_.host.message.find("copied the camera"), std::string::npos);
  app_.view.camera = preset_camera(PresetView::front, Vec3(1, 2, 3), 0.5);
  const Camera moved = app_.view.camera;
  // bad pastes: the error in the status bar (host.message) and the log, the camera unchanged bit for bit
  for (const std::string& bad : {std::string("not json"), with_field("pitch", "2"), with_field("distance", "-1"), std::string("")}) {
    const std::string why = paste_camera(app_, bad);
    EXPECT_EQ(why.rfind("Paste camera: ", 0), 0u) << why;
    EXPECT_EQ(app_.host.message, why);
    EXPECT_EQ(app_.studio.log.entries.back().severity, Severity::error);
    EXPECT_TRUE(same_camera(app_.view.camera, moved)) << bad;
  }
  EXPECT_NE(paste_camera(app_, with_field("pitch", "2")).find("camera.pitch"), std::string::npos);
  // the menu's path: the clipboard's text
  EXPECT_EQ(paste_camera(app_, ImGui::GetClipboardText()), "");
  EXPECT_TRUE(same_camera(app_.view.camera, original));
  // the script actions: copy_camera, paste_camera from the clipboard or with a text
  app_.view.camera = moved;
  std::string message;
  Result<std::vector<ScriptAction>> s =
      parse_script(Json::parse(R"([{"action": "paste_camera"}, {"action": "paste_camera", "text": "{\"pitch\": 1}"}, {"action": "copy_camera"}])"));
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_TRUE(apply_app_action(app_, (*s)[0], message));
  EXPECT_EQ(message, "");
  EXPECT_TRUE(same_camera(app_.view.camera, original));
  EXPECT_TRUE(apply_app_action(app_, (*s)[1], message));
  EXPECT_EQ(message, "Paste camera: camera.target: is required (the camera is unchanged)");
  EXPECT_TRUE(same_camera(app_.view.camera, original));
  app_.view.camera = moved;
  message.clear();
  EXPECT_TRUE(apply_app_action(app_, (*s)[2], message));
  EXPECT_EQ(std::string(ImGui::GetClipboardText()), camera_to_text(moved));
  // the script's own refusals
  EXPECT_EQ(parse_script(Json::parse(R"([{"action": "paste_camera", "text": 3}])")).error().message(),
            "script[0].text: must be a string (the camera's JSON text), got 3");
  EXPECT_EQ(parse_script(Json::parse(R"([{"action": "copy_camera", "file": "x"}])")).error().message().rfind("script[0].file: unknown field", 0), 0u);
}

}  // namespace
}  // namespace ph::ui
