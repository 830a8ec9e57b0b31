// The studio's messages, numbers and layout (issue 20, parts 3-5): the message log and the messages tied
// to a state, numbers typed into fields stored and saved exactly, the plots' label and legend layout and
// the tooltips' placement. No window: the model, and ImGui driven headless for the field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "core/scene_json.hpp"
#include "ui/plot.hpp"
#include "ui/studio_model.hpp"
#include "ui/studio_ui.hpp"

namespace ph::ui {
namespace {

Scene preset(const std::string& name) {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/" + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  return scene_from_json(parse_json_text(ss.str(), name).value()).value();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// ------------------------------------------------------------------ the log ----------------------------

// The log keeps the last 50, oldest first, each with the time and severity it was posted with.
TEST(MessageLog, KeepsTheLast50InOrderWithTheirTimesAndSeverities) {
  Studio s = make_studio(preset("one_obstacle"));
  s.log.entries.clear();
  const Severity kinds[] = {Severity::info, Severity::warning, Severity::error};
  for (int i = 0; i < 57; ++i) {
    s.now = 1000.0 + i;
    post_message(s, kinds[i % 3], "message " + std::to_string(i));
    ASSERT_EQ(s.log.entries.size(), std::min<std::size_t>(i + 1, kLogCap));
  }
  ASSERT_EQ(s.log.entries.size(), 50u);
  for (int k = 0; k < 50; ++k) {
    const LogEntry& e = s.log.entries[k];
    const int i = k + 7;  // the 7 oldest dropped
    EXPECT_EQ(e.text, "message " + std::to_string(i));
    EXPECT_EQ(e.time, 1000.0 + i);
    EXPECT_EQ(e.severity, kinds[i % 3]);
    EXPECT_FALSE(e.ended);
  }
  EXPECT_EQ(status_message(s)->text, "message 56");  // the status bar: the newest
  EXPECT_STREQ(severity_name(Severity::warning), "warning");
}

// A message tied to the drag's stop ends when the stop ends: an undo, a reset, an added obstacle; undo
// (and redo) back to a state at the stop bring its message back.
TEST(MessageLog, ABoundaryMessageEndsWithItsStateAndUndoBringsItBack) {
  Studio s = make_studio(preset("three_obstacles"));
  const auto shown = [&]() { const LogEntry* e = status_message(s); return e ? e->text : std::string(); };
  // a drag that stops (the UI posts what the drag said, tied to the stop, as post_host_message does)
  begin_edit(s);
  s.at_boundary = true, s.drag_reason = "the tip cannot go there (beyond the arm's reach L)";
  sync_state_messages(s);
  post_message(s, Severity::warning, "the tip cannot go there...", "boundary");
  EXPECT_EQ(shown(), "the tip cannot go there...");
  int live = 0;
  for (const LogEntry& e : s.log.entries) live += e.state == "boundary" && !e.ended;
  EXPECT_EQ(live, 2);  // the stop's reason and the drag's own message
  // 1. undo: back before the drag, no stop; the message goes
  undo(s);
  EXPECT_FALSE(s.at_boundary);
  for (const LogEntry& e : s.log.entries) EXPECT_TRUE(e.state != "boundary" || e.ended) << e.text;
  EXPECT_NE(shown(), "the tip cannot go there...");
  // redo: the stop again, with its message
  redo(s);
  EXPECT_TRUE(s.at_boundary);
  EXPECT_EQ(shown(), "the tip cannot go there...");
  // 2. reset ends it
  planner_reset(s);
  EXPECT_FALSE(s.at_boundary);
  EXPECT_NE(shown(), "the tip cannot go there...");
  // 3. another stop, then an added obstacle (a panel edit: begin_edit, then the scene) ends it; undo
  // brings it back
  begin_edit(s);
  s.at_boundary = true, s.drag_reason = "the tip cannot go there (beyond the arm's reach L)";
  sync_state_messages(s);
  post_message(s, Severity::warning, "the tip cannot go there...", "boundary");
  ASSERT_EQ(shown(), "the tip cannot go there...");
  const std::size_t depth = s.history.undo.size();
  begin_edit(s);
  Obstacle o;
  o.center = Vec3(0.5, 0.5, 0.2), o.radius = 0.05, o.influence = 0.05;
  add_obstacle(s, o);
  EXPECT_FALSE(s.at_boundary);
  EXPECT_NE(shown(), "the tip cannot go there...");
  undo(s);
  EXPECT_TRUE(s.at_boundary);
  EXPECT_EQ(shown(), "the tip cannot go there...");
  EXPECT_EQ(s.history.undo.size(), depth);
  // the ended ones stay in the log, marked
  int ended = 0;
  for (const LogEntry& e : s.log.entries) ended += e.state == "boundary" && e.ended;
  EXPECT_GE(ended, 6);
}

// A real drag that stops: the studio's own drag, to a point beyond the arm's reach.
TEST(MessageLog, ADragThatStopsPostsItsReasonAndUndoEndsIt) {
  Studio s = make_studio(preset("three_obstacles"));
  begin_edit(s);
  const Vec3 far = s.doc.shape.polygon[0] + Vec3(3.0 * s.doc.scene.robot.length, 0, 0);
  drag_point(s, 5, far, DragKind::inextensible);
  ASSERT_TRUE(s.at_boundary) << "a tip 3 L from the base cannot be reached";
  const LogEntry* m = status_message(s);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->state, "boundary");
  EXPECT_EQ(m->severity, Severity::warning);
  EXPECT_NE(m->text.find("the drag stopped"), std::string::npos) << m->text;
  undo(s);
  for (const LogEntry& e : s.log.entries) EXPECT_TRUE(e.state != "boundary" || e.ended) << e.text;
}

// A warning (kappa beyond kappa_max) is a state: one entry while it lasts, its numbers updated in place,
// ended when it goes (here: undoing the edit that made it).
TEST(MessageLog, AWarningIsOneEntryWhileItLastsAndEndsWhenItGoes) {
  Studio s = make_studio(preset("cbha_table"));
  const std::size_t before = s.log.entries.size();
  Scene sc = s.doc.scene;
  sc.robot.kappa_max = 1e-3, sc.robot.kappa_profile.clear();
  begin_edit(s);
  ASSERT_FALSE(set_scene(s, sc));
  const auto curvature = [&](bool ended) {
    int n = 0;
    for (const LogEntry& e : s.log.entries) n += e.text.find("exceeds kappa_max") != std::string::npos && e.ended == ended;
    return n;
  };
  ASSERT_EQ(curvature(false), 1);
  EXPECT_GT(s.log.entries.size(), before);
  const Vec3 by = s.doc.shape.polygon[5] + Vec3(-0.01, 0.01, 0.0);
  drag_point(s, 5, by, DragKind::inextensible);  // the curvature changes, the warning stays: still one entry
  EXPECT_EQ(curvature(false), 1);
  EXPECT_EQ(curvature(true), 0);
  undo(s);
  EXPECT_EQ(curvature(false), 0);
  EXPECT_EQ(curvature(true), 1);
  EXPECT_EQ(warning_state("curvature 12.5 1/m exceeds kappa_max [3.46]"), warning_state("curvature 7 1/m exceeds kappa_max [3.46]"));
}

// The status bar's elision: the text itself when it fits; else the longest prefix that fits with "...".
TEST(MessageLog, ElisionKeepsTheLongestPrefixThatFits) {
  const auto w = [](const std::string& t) { return 7.0 * static_cast<double>(t.size()); };  // a fixed-width font
  const std::string text = "stall: the base waits on a moving obstacle; try a lower k_rep or another route";
  EXPECT_EQ(elide(text, w(text), w), text);  // exactly as wide: whole
  const std::string cut = elide(text, w(text) - 1, w);  // one pixel less: cut
  EXPECT_EQ(cut.substr(cut.size() - 3), "...");
  EXPECT_LE(w(cut), w(text) - 1);
  for (double max : {30.0, 100.0, 250.0, 400.0}) {
    const std::string e = elide(text, max, w);
    ASSERT_GE(e.size(), 3u);
    EXPECT_LE(w(e), max) << max;
    const std::string head = e.substr(0, e.size() - 3);
    EXPECT_EQ(text.rfind(head, 0), 0u) << e;
    EXPECT_GT(w(text.substr(0, head.size() + 2)) + w("..."), max - 1e-9) << "a longer prefix would fit: " << e;
  }
  EXPECT_EQ(elide("µs µs µs µs", 7.0 * 7, w), "µs...");  // cut at a code point, never inside one
}

// ------------------------------------------------------------------ numbers ----------------------------

// What a field shows reads back bit for bit, for doubles of every magnitude and sign, in every unit the
// studio shows (as stored, mm of metres, kPa and bar of pascals); a typed decimal is the double its
// text names (one rounding), the number a scene file with those digits reads as.
TEST(Numbers, TheFieldTextRoundTripsBitForBitAndTypedDigitsAreExact) {
  std::mt19937_64 rng(20);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    double v;
    if (i % 2) {
      const std::uint64_t bits = rng();
      std::memcpy(&v, &bits, sizeof v);
      if (!std::isfinite(v) || (v != 0 && std::abs(v) < std::numeric_limits<double>::min())) continue;  // subnormals are refused (below)
    } else {
      v = std::ldexp(std::uniform_real_distribution<double>(-1, 1)(rng), std::uniform_int_distribution<int>(-40, 40)(rng));
    }
    for (int k : {0, 3, -3, -5}) {
      const std::string t = decimal_text(v, k);
      const std::optional<double> back = parse_decimal(t, k);
      ASSERT_TRUE(back) << t;
      ASSERT_TRUE(same_bits(*back, v) || (v == 0 && *back == 0)) << v << " k " << k << " shown " << t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 70000);
  EXPECT_EQ(decimal_text(0.8), "0.8");
  EXPECT_EQ(decimal_text(0.33), "0.33");
  EXPECT_EQ(decimal_text(0.0495), "0.0495");  // never "0.050": every digit it holds
  EXPECT_EQ(decimal_text(0.0385, 3), "38.5");
  EXPECT_EQ(decimal_text(150000.0, -5), "1.5");
  EXPECT_EQ(decimal_text(150000.0, -3), "150");
  EXPECT_TRUE(same_bits(*parse_decimal("0.8"), 0.8));
  EXPECT_TRUE(same_bits(*parse_decimal("38.5", 3), 0.0385));
  EXPECT_TRUE(same_bits(*parse_decimal("2.5", -5), 250000.0));
  EXPECT_TRUE(same_bits(*parse_decimal("250", pressure_exponent(PressureUnit::kPa)), 250000.0));
  EXPECT_EQ(decimal_text(250000.0, pressure_exponent(PressureUnit::bar)), "2.5");
  EXPECT_EQ(pressure_in(250000.0, PressureUnit::kPa), 250.0);
  EXPECT_EQ(pressure_in(250000.0, PressureUnit::bar), 2.5);
  EXPECT_TRUE(same_bits(*parse_decimal(" -1.25e-2 "), -0.0125));
  for (const char* bad : {"", "abc", "1e", "1.2.3", "--1", "1e999", ".", "0x10", "1 2", "nan", "inf", "-inf", "1e-400", "1e-310"}) EXPECT_FALSE(parse_decimal(bad)) << bad;
  // the edges of a double's normal range: its least normal number and its largest are taken, exactly
  EXPECT_TRUE(same_bits(*parse_decimal("2.2250738585072014e-308"), std::numeric_limits<double>::min()));
  EXPECT_TRUE(same_bits(*parse_decimal("1.7976931348623157e308"), std::numeric_limits<double>::max()));
  EXPECT_TRUE(same_bits(*parse_decimal("0e-400"), 0.0));
}

// The scene writer and reader: typed 0.8, 0.33 and 0.05 are written as those digits, and a seeded set of
// random doubles in every number of a scene comes back bit for bit.
TEST(Numbers, SceneFilesKeepTypedNumbersExactly) {
  Scene sc = preset("three_obstacles");
  sc.obstacles[0].radius = *parse_decimal("0.8"), sc.obstacles[0].influence = *parse_decimal("0.33");
  sc.obstacles[1].influence = *parse_decimal("0.05");
  const std::string text = dump_pretty(scene_to_json(sc));
  for (const char* digits : {"\"radius\": 0.8,", "\"influence\": 0.33", "\"influence\": 0.05"}) EXPECT_NE(text.find(digits), std::string::npos) << digits << "\n" << text;
  EXPECT_EQ(text.find("0.800000011920929"), std::string::npos);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Scene r = preset("three_obstacles");
    for (Obstacle& o : r.obstacles) {
      o.center = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng));
      o.radius = 1e-3 + u(rng) * 0.2, o.influence = 1e-3 + u(rng) * 0.1;
      o.velocity = Vec3(u(rng) * 1e-2, -u(rng) * 1e-3, 0.0);
    }
    r.target.point = Vec3(u(rng), u(rng), u(rng));
    r.planner.k_att = 0.1 + 10 * u(rng), r.planner.k_rep = 10 * u(rng), r.planner.dt = 0.01 + 0.1 * u(rng);
    r.robot.base_speed = 0.01 + u(rng);
    Result<Scene> back = scene_from_json(parse_json_text(dump_pretty(scene_to_json(r)), "trial").value());
    ASSERT_TRUE(back) << back.error().message();
    for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_TRUE(same_bits(back->obstacles[i].center[c], r.obstacles[i].center[c]));
        EXPECT_TRUE(same_bits(back->obstacles[i].velocity[c], r.obstacles[i].velocity[c]));
      }
      EXPECT_TRUE(same_bits(back->obstacles[i].radius, r.obstacles[i].radius));
      EXPECT_TRUE(same_bits(back->obstacles[i].influence, r.obstacles[i].influence));
    }
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(same_bits(back->target.point[c], r.target.point[c]));
    EXPECT_TRUE(same_bits(back->planner.k_att, r.planner.k_att));
    EXPECT_TRUE(same_bits(back->planner.k_rep, r.planner.k_rep));
    EXPECT_TRUE(same_bits(back->planner.dt, r.planner.dt));
    EXPECT_TRUE(same_bits(back->robot.base_speed, r.robot.base_speed));
  }
}

// The field itself, in ImGui driven headless (no GL): typed characters, then Enter, store the typed
// decimal exactly; the field shows every digit of what it holds; a text that is no number is refused.
class FieldTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ImGui::CreateContext();
    widgets_ = std::make_unique<WidgetScope>();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(800, 600);
    io.DeltaTime = 1.0f / 60.0f;
    io.KeyMap[ImGuiKey_Enter] = 13;
    unsigned char* px = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&px, &w, &h);
  }
  void TearDown() override {
    widgets_.reset();
    ImGui::DestroyContext();
  }
  std::unique_ptr<WidgetScope> widgets_;
  // One frame with the field; `focus` puts the keyboard on it first.
  bool frame(double& v, int k, std::string& error, bool focus = false) {
    ImGui::NewFrame();
    ImGui::Begin("w");
    if (focus) ImGui::SetKeyboardFocusHere();
    const bool changed = number_field("radius (m)", v, k, 200, error);
    ImGui::End();
    ImGui::Render();
    return changed;
  }
  bool type(double& v, int k, const std::string& text, std::string& error) {
    ImGuiIO& io = ImGui::GetIO();
    bool changed = frame(v, k, error, true);
    changed |= frame(v, k, error);
    for (char c : text) io.AddInputCharacter(static_cast<unsigned>(c));
    changed |= frame(v, k, error);
    io.KeysDown[13] = true;
    changed |= frame(v, k, error);
    io.KeysDown[13] = false;
    for (int i = 0; i < 3; ++i) changed |= frame(v, k, error);
    return changed;
  }
};

TEST_F(FieldTest, TypedDigitsAreStoredExactly) {
  std::string error;
  double v = 0.25;
  EXPECT_TRUE(type(v, 0, "0.8", error));
  EXPECT_TRUE(same_bits(v, 0.8)) << v;
  EXPECT_TRUE(error.empty()) << error;
  EXPECT_TRUE(type(v, 0, "0.33", error));
  EXPECT_TRUE(same_bits(v, 0.33));
  EXPECT_TRUE(type(v, 3, "38.5", error));  // shown in mm
  EXPECT_TRUE(same_bits(v, 0.0385));
  EXPECT_TRUE(type(v, -5, "2.5", error));  // shown in bar
  EXPECT_TRUE(same_bits(v, 250000.0));
  std::mt19937_64 rng(3);
  for (int i = 0; i < 40; ++i) {  // random digits typed: the double their text names
    const double x = std::ldexp(std::uniform_real_distribution<double>(0.1, 1)(rng), std::uniform_int_distribution<int>(-12, 12)(rng));
    const std::string t = decimal_text(x);
    ASSERT_TRUE(type(v, 0, t, error)) << t;
    ASSERT_TRUE(same_bits(v, std::strtod(t.c_str(), nullptr))) << t;
  }
  const double keep = v;
  EXPECT_FALSE(type(v, 0, "1e", error));
  EXPECT_TRUE(same_bits(v, keep));
  EXPECT_NE(error.find("radius (m): '1e' is not a number"), std::string::npos) << error;
}

// The widgets' state is its ImGui context's (WidgetScope), not the program's: a field drawn in one context
// is in that context's field_rects and not in another's; each context keeps its own.
TEST_F(FieldTest, EachContextKeepsItsOwnWidgetState) {
  std::string error;
  double v = 0.25;
  frame(v, 0, error);
  ASSERT_EQ(field_rects().size(), 1u);
  ImGuiContext* first = ImGui::GetCurrentContext();
  ImGuiContext* second = ImGui::CreateContext(ImGui::GetIO().Fonts);
  ImGui::SetCurrentContext(second);
  {
    WidgetScope scope;
    EXPECT_TRUE(field_rects().empty()) << "the second context sees the first's fields";
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::GetIO().DisplaySize = ImVec2(800, 600);
    ImGui::GetIO().DeltaTime = 1.0f / 60.0f;
    frame(v, 0, error);
    EXPECT_EQ(field_rects().size(), 1u);
  }
  ImGui::DestroyContext(second);
  ImGui::SetCurrentContext(first);
  EXPECT_EQ(field_rects().size(), 1u);
}

// ------------------------------------------------------------------ layout -----------------------------

// The plots' texts on generated ranges, sizes and legends: every text inside the plot, none over the
// curves' area, no two over each other (the "0.05ending energy"), the area most of the plot.
TEST(PlotLayout, LabelsAndLegendsNeverOverlapTheCurvesOrEachOther) {
  const float line = 13.0f;
  const auto w = [](const std::string& t) { return 7.0f * static_cast<float>(t.size()); };  // ImGui's default font: 7 px a glyph
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int cases = 0, ok = 0;
  const char* titles[][2] = {{"t (s)", "bending energy (1/m)"}, {"s (m)", "kappa (1/m)"}, {"t (s)", "pressure (kPa)"}, {"s (m)", "|sigma| (J/m)"},
                             {"t (s)", "control point p_4 (m)"}, {"t (s)", "bend (1/m)"}};
  for (int trial = 0; trial < 3000; ++trial) {
    const float W = 200 + 400 * float(u(rng) * 0.5 + 0.5), H = 110 + 90 * float(u(rng) * 0.5 + 0.5);
    const Box frame{10, 20, 10 + W, 20 + H};
    const double scale = std::pow(10.0, std::uniform_int_distribution<int>(-7, 7)(rng));
    PlotText t{fmt(scale * u(rng)), fmt(scale * u(rng)), fmt(scale * u(rng)), fmt(scale * u(rng)), titles[trial % 6][0], titles[trial % 6][1], {}};
    const int n = std::uniform_int_distribution<int>(1, 6)(rng);
    for (int i = 0; i < n; ++i) t.legend.push_back(std::string(std::uniform_int_distribution<int>(1, 11)(rng), 'x'));
    const PlotLayout L = plot_layout(frame, t, line, w);
    std::vector<Box> texts = {L.y_max, L.y_min, L.x_min, L.x_max, L.x_label, L.y_label};
    texts.insert(texts.end(), L.legend.begin(), L.legend.end());
    bool good = L.legend.size() == t.legend.size() && L.area.inside(frame) && L.area.w() > 0.5f * W && L.area.h() >= 2 * line;
    for (std::size_t i = 0; i < texts.size() && good; ++i) {
      good = good && texts[i].inside(frame) && !texts[i].overlaps(L.area);
      for (std::size_t j = i + 1; j < texts.size(); ++j) good = good && !texts[i].overlaps(texts[j]);
    }
    ++cases, ok += good;
    EXPECT_TRUE(good) << "trial " << trial << ": " << W << " x " << H << " '" << t.y_max << "' '" << t.y_min << "' legend " << n;
  }
  std::printf("[ plot layout ] %d of %d generated plots laid out with no overlap\n", ok, cases);
  // the case: a 0.05 at the bottom left and the title beside it
  const PlotLayout L = plot_layout({0, 0, 260, 120}, {"9.42", "0.05", "0", "12.5", "t (s)", "bending energy (1/m)", {"E"}}, line, w);
  EXPECT_FALSE(L.y_min.overlaps(L.x_label));
  EXPECT_FALSE(L.y_min.overlaps(L.y_label));
}

// Tooltips beside their item, inside the display; over it only when nothing else fits.
TEST(TooltipPlacement, BesideTheItemAndInsideTheDisplay) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  int beside = 0, n = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const Box d{0, 0, 390 + 1000 * u(rng), 300 + 600 * u(rng)};
    const float iw = 10 + 300 * u(rng), ih = 10 + 200 * u(rng);
    const float ix = (d.x1 - iw) * u(rng), iy = (d.y1 - ih) * u(rng);
    const Box item{ix, iy, ix + iw, iy + ih};
    const float w = std::min(d.w(), 50 + 400 * u(rng)), h = std::min(d.h(), 20 + 200 * u(rng));
    const Box t = place_beside(item, w, h, d);
    EXPECT_TRUE(t.inside(d)) << trial;
    EXPECT_NEAR(t.w(), w, 1e-3);
    EXPECT_NEAR(t.h(), h, 1e-3);
    const bool room = item.y1 + 4 + h <= d.y1 || item.y0 - 4 - h >= d.y0 || item.x1 + 4 + w <= d.x1 || item.x0 - 4 - w >= d.x0;
    if (room) {
      ++n, beside += !t.overlaps(item);
      EXPECT_FALSE(t.overlaps(item)) << trial;
    }
  }
  std::printf("[ tooltips ] %d of %d with room beside the item placed off it\n", beside, n);
  EXPECT_GT(n, 4000);
}

}  // namespace
}  // namespace ph::ui
