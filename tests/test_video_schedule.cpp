// Video export's model (ui/video.hpp, issue 21): which timeline step each frame shows, the checks of the
// asked range, rate and size, and the export's driver (progress, cancel, failure). No GL, no ffmpeg.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/scene_json.hpp"
#include "ui/script.hpp"
#include "ui/studio_model.hpp"
#include "ui/video.hpp"

namespace {

using namespace ph;
using ph::ui::VideoExport;
using ph::ui::VideoSchedule;

VideoSchedule schedule(double from, double to, double fps, double dt = 0.05, int steps = 331) {
  VideoSchedule s;
  s.from = from, s.to = to, s.fps = fps, s.dt = dt, s.steps = steps;
  return s;
}

// frames() = ceil((to - from) fps) + 1: both ends when the span is a whole number of frames, else the
// last frame at `to` itself.
TEST(VideoSchedule, FrameCountCoversBothEnds) {
  EXPECT_EQ(schedule(0, 1, 10).frames(), 11);
  EXPECT_EQ(schedule(2, 2.5, 24).frames(), 13);
  EXPECT_EQ(schedule(0, 16.5, 30).frames(), 496);
  EXPECT_EQ(schedule(0.5, 0.5, 30).frames(), 1);
  EXPECT_EQ(schedule(1, 1.01, 10).frames(), 2);
  EXPECT_EQ(schedule(0, 1.0 / 3.0, 3).frames(), 2);  // (1/3) 3 = 1 up to round-off: not 3 frames
  const VideoSchedule s = schedule(1, 1.01, 10);
  EXPECT_EQ(s.time(0), 1.0);
  EXPECT_EQ(s.time(1), 1.01);  // clamped to `to`, not 1.1
  EXPECT_EQ(schedule(2, 1, 10).frames(), 0);
  EXPECT_EQ(schedule(0, 1, 0).frames(), 0);
}

// The step at t: the last step at or before t (step i at t = i dt), on both sides of each step's time,
// with a millionth of a step of round-off forgiven and no more.
TEST(VideoSchedule, TheStepAtATimeIsTheLastOneAtOrBeforeIt) {
  const double dt = 0.05;
  for (int i = 1; i < 330; ++i) {
    const double t = i * dt;
    EXPECT_EQ(ui::video_step_at(t, dt, 331), i) << i;
    EXPECT_EQ(ui::video_step_at(t - 0.5e-6 * dt, dt, 331), i) << i;      // round-off: forgiven
    EXPECT_EQ(ui::video_step_at(t - 2e-6 * dt, dt, 331), i - 1) << i;    // just before: the step before
    EXPECT_EQ(ui::video_step_at(t + 0.999 * dt, dt, 331), i) << i;       // until the next one's time
  }
  EXPECT_EQ(ui::video_step_at(0.15, dt, 331), 3);  // 0.15 / 0.05 = 2.9999999999999996
  EXPECT_EQ(ui::video_step_at(0, dt, 331), 0);
  EXPECT_EQ(ui::video_step_at(-1, dt, 331), 0);      // clamped
  EXPECT_EQ(ui::video_step_at(100, dt, 331), 330);   // clamped to the last step
  EXPECT_EQ(ui::video_step_at(1, dt, 0), -1);        // no steps
}

// Frame k shows step floor((from + k / fps) / dt): at 30 fps and dt = 0.05 s steps 0, 0, 1, 2, 2, 3, ...
// (a step lasts 1.5 frames); at 20 fps one step a frame; at 10 fps every other step.
TEST(VideoSchedule, EachFramesStep) {
  const VideoSchedule a = schedule(0, 1, 30);
  const int expect[] = {0, 0, 1, 2, 2, 3, 4, 4, 5, 6, 6};
  for (int k = 0; k < 11; ++k) EXPECT_EQ(a.step(k), expect[k]) << k;
  const VideoSchedule b = schedule(0.5, 3, 20);
  for (int k = 0; k < b.frames(); ++k) EXPECT_EQ(b.step(k), 10 + k) << k;
  const VideoSchedule c = schedule(1, 2, 10);
  for (int k = 0; k < c.frames(); ++k) EXPECT_EQ(c.step(k), 20 + 2 * k) << k;
  const VideoSchedule d = schedule(0.52, 0.6, 1000);  // from between steps 10 and 11: step 10 until 0.55
  EXPECT_EQ(d.step(0), 10);
  EXPECT_EQ(d.step(29), 10);  // 0.549 s
  EXPECT_EQ(d.step(30), 11);  // 0.55 s
  EXPECT_EQ(d.step(d.frames() - 1), 12);  // 0.6 s
}

// The step a frame shows is the state `render --steps step+1` draws: scrubbing a run computed to the end
// back to that step gives the arm a fresh run stepped step + 1 times has, bit for bit.
TEST(VideoSchedule, AScrubbedFrameIsTheStateOfAFreshRunAtItsStep) {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/one_obstacle.json");
  std::stringstream ss;
  ss << f.rdbuf();
  const Result<Scene> scene = scene_from_json(*parse_json_text(ss.str(), "one_obstacle"));
  ASSERT_TRUE(scene);
  ui::Studio run = ui::make_studio(*scene);
  for (int k = 0; k < 60; ++k) ui::planner_step(run);
  const VideoSchedule sc = schedule(0, 2.9, 30, scene->planner.dt, ui::timeline_size(run));
  for (const int k : {0, 1, 2, 44, 87}) {
    ui::scrub_to(run, sc.step(k));
    ui::Studio fresh = ui::make_studio(*scene);
    for (int i = 0; i <= sc.step(k); ++i) ui::planner_step(fresh);
    EXPECT_EQ(run.derived.control_points, fresh.derived.control_points) << "frame " << k;
    EXPECT_EQ(run.run.planner.base, fresh.run.planner.base) << "frame " << k;
    EXPECT_EQ(run.derived.tip, fresh.derived.tip) << "frame " << k;
    EXPECT_EQ(run.derived.energy, fresh.derived.energy) << "frame " << k;
    EXPECT_EQ(run.run.last->t, fresh.run.last->t) << "frame " << k;
    EXPECT_EQ(ui::state_json(run)["planner"]["step"], ui::state_json(fresh)["planner"]["step"]) << "frame " << k;
  }
}

// The rate and the range, each bound on both sides.
TEST(VideoSchedule, RangeChecksNameTheFlagTheValueAndWhy) {
  const double end = 16.5;
  EXPECT_EQ(ui::check_video_range(30, 0, end, end), "");
  EXPECT_EQ(ui::check_video_range(240, 0, 1, end), "");
  EXPECT_EQ(ui::check_video_range(0.01, 0, 1, end), "");  // the lowest rate (ffmpeg's mpeg4 refuses 1e-4)
  EXPECT_EQ(ui::check_video_range(0.0099, 0, 1, end), "--fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 0.0099");
  EXPECT_EQ(ui::check_video_range(1e-6, 0, 1, end), "--fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 1e-06");
  EXPECT_EQ(ui::check_video_range(240.001, 0, 1, end), "--fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 240.001");
  EXPECT_EQ(ui::check_video_range(0, 0, 1, end), "--fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 0");
  EXPECT_NE(ui::check_video_range(NAN, 0, 1, end), "");
  EXPECT_NE(ui::check_video_range(INFINITY, 0, 1, end), "");
  EXPECT_EQ(ui::check_video_range(30, -0.01, 1, end), "--from: must be a time >= 0 s, got -0.01");
  EXPECT_EQ(ui::check_video_range(30, 0, -1, end), "--to: must be a time >= 0 s, got -1");
  EXPECT_EQ(ui::check_video_range(30, 2, 1, end), "--from: 2 s is after --to 1 s");
  EXPECT_EQ(ui::check_video_range(30, 1, 1, end), "");  // one instant
  EXPECT_EQ(ui::check_video_range(30, 0, end + 0.5e-9 * end, end), "");  // round-off
  EXPECT_EQ(ui::check_video_range(30, 0, end + 1e-6, end), "--to: 16.500001 s is past the run's end (its last step at 16.5 s)");
  EXPECT_EQ(ui::check_video_range(30, 17, 18, end), "--from: 17 s is past the run's end (its last step at 16.5 s)");
  EXPECT_EQ(ui::check_video_range(0, 0, 1, end, false), "fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 0");
  EXPECT_EQ(ui::check_video_range(30, 3, 2, end, false), "from: 3 s is after to 2 s");
  EXPECT_EQ(ui::check_video_size(640, 480), "");
  EXPECT_EQ(ui::check_video_size(64, 64), "");
  EXPECT_EQ(ui::check_video_size(641, 480), "--size: a video's width and height must be even (yuv420p halves both), got 641x480");
  EXPECT_EQ(ui::check_video_size(640, 481, false), "size: a video's width and height must be even (yuv420p halves both), got 640x481");
  EXPECT_EQ(ui::check_video_size(62, 480), "--size: must be WxH with 64 <= W, H <= 8192, got 62x480");
  EXPECT_EQ(ui::check_video_size(8194, 480), "--size: must be WxH with 64 <= W, H <= 8192, got 8194x480");
  // the upper bound on both sides: 8192 taken, the largest even below it too, 8194 refused (above)
  EXPECT_EQ(ui::check_video_size(8192, 8192), "");
  EXPECT_EQ(ui::check_video_size(8190, 8190), "");
  EXPECT_EQ(ui::check_video_size(480, 8194), "--size: must be WxH with 64 <= W, H <= 8192, got 480x8194");
}

// The script's export_video: its size read as a number first (get<int>() of 1e12 wrapped to a small
// size), 0 to 1000000 each (the export's own check then names the size), and frames_per_frame 1..100000.
TEST(VideoSchedule, TheScriptsExportVideoFieldsAreRangeChecked) {
  const auto parse = [](const std::string& fields) { return ui::parse_script(Json::parse(R"([{"action": "export_video", "file": "x.mp4")" + fields + "}]")); };
  const auto refused = [&](const std::string& fields) { const auto r = parse(fields); return r ? std::string("taken") : r.error().message(); };
  EXPECT_EQ(refused(R"(, "size": [1000000000000, 720])"), "script[0].size: must be [width, height] in pixels, each 0 to 1000000, got [1000000000000,720]");
  EXPECT_EQ(refused(R"(, "size": [18446744073709551615, 720])").rfind("script[0].size: must be [width, height] in pixels, each 0 to 1000000", 0), 0u);
  EXPECT_EQ(refused(R"(, "size": [1280, 1000001])").rfind("script[0].size: must be [width, height] in pixels, each 0 to 1000000", 0), 0u);
  EXPECT_EQ(refused(R"(, "size": [1280, -1])").rfind("script[0].size: must be [width, height] in pixels, each 0 to 1000000", 0), 0u);
  const auto big = parse(R"(, "size": [1000000, 0])");
  ASSERT_TRUE(big) << big.error().message();
  EXPECT_EQ((*big)[0].width, 1000000);
  EXPECT_EQ((*big)[0].height, 0);
  EXPECT_EQ(refused(R"(, "frames_per_frame": 0)").rfind("script[0].frames_per_frame: ", 0), 0u);
  EXPECT_EQ(refused(R"(, "frames_per_frame": 100001)").rfind("script[0].frames_per_frame: ", 0), 0u);
  EXPECT_EQ(refused(R"(, "frames_per_frame": 2.5)").rfind("script[0].frames_per_frame: ", 0), 0u);
  for (const int n : {1, 100000}) {
    const auto r = parse(R"(, "frames_per_frame": )" + std::to_string(n));
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_EQ((*r)[0].frames_per_frame, n);
  }
  EXPECT_EQ((*parse(""))[0].frames_per_frame, 0);  // not given: the 30 ms clock's
}

// The driver: frames done of total, the step to draw next, finished after the last, a cancel or a
// failure ends it where it is (and nothing advances after).
TEST(VideoExport, ProgressCancelAndFailure) {
  VideoExport e("clip.mp4", schedule(0, 1, 10), 320, 240);
  EXPECT_TRUE(e.running());
  EXPECT_EQ(e.total(), 11);
  EXPECT_EQ(e.done(), 0);
  EXPECT_EQ(e.fraction(), 0.0);
  EXPECT_EQ(e.progress_text(), "frame 1 of 11 (t = 0.00 s)");
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(e.next_frame(), k);
    EXPECT_EQ(e.next_step(), 2 * k);
    e.frame_done();
    EXPECT_TRUE(e.running()) << k;
  }
  EXPECT_EQ(e.fraction(), 10.0 / 11.0);
  EXPECT_EQ(e.progress_text(), "frame 11 of 11 (t = 1.00 s)");
  e.frame_done();
  EXPECT_EQ(e.state(), VideoExport::State::finished);
  EXPECT_EQ(e.done(), 11);
  EXPECT_EQ(e.fraction(), 1.0);
  e.frame_done();
  EXPECT_EQ(e.done(), 11);
  e.cancel();  // too late: it finished
  EXPECT_EQ(e.state(), VideoExport::State::finished);
  EXPECT_EQ(e.progress_text(), "wrote clip.mp4 (11 frames)");
  e.fail("ffmpeg failed (exit 1)");  // the encoder's finish() failed after the last frame
  EXPECT_EQ(e.state(), VideoExport::State::failed);
  EXPECT_EQ(e.progress_text(), "cannot export clip.mp4: ffmpeg failed (exit 1)");

  VideoExport c("clip.mp4", schedule(0, 1, 10), 320, 240);
  for (int k = 0; k < 4; ++k) c.frame_done();
  c.cancel();
  EXPECT_EQ(c.state(), VideoExport::State::cancelled);
  c.frame_done();
  EXPECT_EQ(c.done(), 4);
  EXPECT_EQ(c.progress_text(), "video export cancelled after 4 of 11 frames: clip.mp4 not written");
  c.fail("late");
  EXPECT_EQ(c.state(), VideoExport::State::cancelled);  // a cancel stays a cancel
}

}  // namespace

// ------------------------------------------------------------------------ File > Export video -------

#include "ui/studio_ui.hpp"

namespace {

// The platform's encoder, recorded: the frames written (each frame's first byte: the step it showed),
// and whether it was finished or aborted; `fail_at` makes write() fail at that frame.
struct FakeEncoder : ph::ui::VideoEncoder {
  struct Log {
    std::vector<int> steps;
    bool finished = false, aborted = false;
  };
  std::shared_ptr<Log> log;
  int fail_at = -1;
  std::string write(const std::uint8_t* rgba) override {
    if (static_cast<int>(log->steps.size()) == fail_at) return "disk full";
    log->steps.push_back(rgba[0] | (rgba[1] << 8));
    return "";
  }
  std::string finish() override { return log->finished = true, ""; }
  void abort() override { log->aborted = true; }
};

struct ExportRig {
  std::unique_ptr<ph::ui::StudioApp> app = std::make_unique<ph::ui::StudioApp>();
  std::shared_ptr<FakeEncoder::Log> log = std::make_shared<FakeEncoder::Log>();
  int fail_at = -1, opened = 0;
  std::vector<int> drawn_playheads;
  explicit ExportRig(int steps) {
    std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/scenes/three_obstacles.json");
    std::stringstream ss;
    ss << f.rdbuf();
    app->studio = ph::ui::make_studio(*ph::scene_from_json(*ph::parse_json_text(ss.str(), "three_obstacles")));
    for (int k = 0; k < steps; ++k) ph::ui::planner_step(app->studio);
    app->host.open_video = [this](const std::string&, int, int, double, std::string& why) -> std::unique_ptr<ph::ui::VideoEncoder> {
      ++opened;
      if (fail_at == -2) return why = "ffmpeg is not installed", nullptr;
      auto e = std::make_unique<FakeEncoder>();
      e->log = log, e->fail_at = fail_at;
      return e;
    };
    // a "frame": its pixels carry the run's playhead (the step drawn) in the first two bytes
    app->host.draw_video_frame = [this](ph::ui::StudioApp&, const ph::ui::Studio& s, const ph::ui::ViewState&, int w, int h) {
      drawn_playheads.push_back(s.run.playhead);
      std::vector<unsigned char> px(static_cast<std::size_t>(w) * h * 4, 0);
      px[0] = static_cast<unsigned char>(s.run.playhead & 255), px[1] = static_cast<unsigned char>(s.run.playhead >> 8);
      return px;
    };
  }
};

// The dialog's export: each frame the schedule's step of the run's copy, a few frames a UI frame (as the
// budget allows), the progress after each, the file finished after the last; the studio's own run is
// left as it was (its playhead, its timeline) and can go on meanwhile.
TEST(VideoExportDialog, EncodesTheScheduleAFewFramesAUiFrame) {
  ExportRig rig(80);  // steps 0..79: t = 0 .. 3.95 s
  ph::ui::StudioApp& app = *rig.app;
  ph::ui::scrub_to(app.studio, 40);
  auto& d = app.video;
  d.fps = 10, d.from = 0.5, d.to = 2.0, d.width = 64, d.height = 64;
  ASSERT_EQ(ph::ui::start_video_export(app), "");
  ASSERT_TRUE(d.job && d.job->running());
  EXPECT_EQ(d.job->total(), 16);
  EXPECT_EQ(ph::ui::start_video_export(app), "a video export is running (Cancel it first)");
  int calls = 0;
  while (d.job->running()) {
    int budget = 3;  // three frames a UI frame
    const int before = d.job->done();
    ph::ui::video_export_frame(app, [&] { return --budget <= 0; });
    ++calls;
    if (d.job->running()) {
      EXPECT_EQ(d.job->done() - before, 3);
    }
    ph::ui::planner_step(app.studio);  // the studio goes on: its own run
  }
  EXPECT_EQ(calls, 6);  // ceil(16 / 3)
  EXPECT_EQ(d.job->state(), VideoExport::State::finished);
  EXPECT_TRUE(rig.log->finished);
  EXPECT_FALSE(rig.log->aborted);
  ASSERT_EQ(rig.log->steps.size(), 16u);
  for (int k = 0; k < 16; ++k) EXPECT_EQ(rig.log->steps[k], 10 + 2 * k) << k;  // t = 0.5 + k / 10: step 10 + 2k
  EXPECT_EQ(rig.drawn_playheads, rig.log->steps);
  EXPECT_EQ(app.studio.run.playhead, 46);  // 40, then 6 steps forward: its own
  EXPECT_FALSE(d.run);      // the copy dropped
  EXPECT_FALSE(d.encoder);
  EXPECT_EQ(app.studio.log.entries.back().text, "wrote phstudio_run.mp4 (16 frames)");
  // without a clock: one frame a call
  ASSERT_EQ(ph::ui::start_video_export(app), "");
  ph::ui::video_export_frame(app, nullptr);
  EXPECT_EQ(d.job->done(), 1);
}

// Cancel: the encoder aborted (the platform's removes the partial file), no more frames, the outcome in
// the log; a write that fails ends it the same way, with its reason.
TEST(VideoExportDialog, CancelAndFailureAbortTheEncoder) {
  ExportRig rig(60);
  ph::ui::StudioApp& app = *rig.app;
  auto& d = app.video;
  d.fps = 30, d.width = 64, d.height = 64;  // to < 0: the run's end, 2.95 s: 90 frames
  ASSERT_EQ(ph::ui::start_video_export(app), "");
  EXPECT_EQ(d.job->total(), 90);
  int budget = 5;
  ph::ui::video_export_frame(app, [&] { return --budget <= 0; });
  EXPECT_EQ(d.job->done(), 5);
  ph::ui::cancel_video_export(app);
  EXPECT_EQ(d.job->state(), VideoExport::State::cancelled);
  EXPECT_TRUE(rig.log->aborted);
  EXPECT_FALSE(rig.log->finished);
  ph::ui::video_export_frame(app, nullptr);
  EXPECT_EQ(rig.log->steps.size(), 5u);
  EXPECT_EQ(app.studio.log.entries.back().text, "video export cancelled after 5 of 90 frames: phstudio_run.mp4 not written");

  ExportRig bad(60);
  bad.fail_at = 7;
  bad.app->video.width = bad.app->video.height = 64;
  ASSERT_EQ(ph::ui::start_video_export(*bad.app), "");
  ph::ui::video_export_frame(*bad.app, [] { return false; });  // no budget limit: until it ends
  EXPECT_EQ(bad.app->video.job->state(), VideoExport::State::failed);
  EXPECT_EQ(bad.app->video.job->done(), 7);
  EXPECT_TRUE(bad.log->aborted);
  EXPECT_EQ(bad.app->studio.log.entries.back().text, "cannot export phstudio_run.mp4: disk full");
  EXPECT_EQ(bad.app->studio.log.entries.back().severity, ph::ui::Severity::error);
}

// Start refuses, naming the field, the value and why, and opens no encoder.
TEST(VideoExportDialog, StartRefusesBadFields) {
  ExportRig empty(0);
  EXPECT_EQ(ph::ui::start_video_export(*empty.app), "video export: the run has no step yet (Play it first: the video shows the run's timeline)");
  ExportRig rig(21);  // t = 0 .. 1.00 s
  ph::ui::StudioApp& app = *rig.app;
  auto& d = app.video;
  d.width = 64, d.height = 64;
  d.fps = 0;
  EXPECT_EQ(ph::ui::start_video_export(app), "video export: fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 0");
  d.fps = 30, d.from = 0.5, d.to = 0.25;
  EXPECT_EQ(ph::ui::start_video_export(app), "video export: from: 0.5 s is after to 0.25 s");
  d.to = 1.5;
  EXPECT_EQ(ph::ui::start_video_export(app), "video export: to: 1.5 s is past the run's end (its last step at 1 s)");
  d.to = -1, d.width = 65;
  EXPECT_EQ(ph::ui::start_video_export(app), "video export: size: a video's width and height must be even (yuv420p halves both), got 65x64");
  d.width = 64, d.path[0] = 0;
  EXPECT_EQ(ph::ui::start_video_export(app), "video export: file: needs a name (.mp4, .mov or .mkv)");
  std::snprintf(d.path, sizeof d.path, "clip.mp4");
  rig.fail_at = -2;
  EXPECT_EQ(ph::ui::start_video_export(app), "video export: ffmpeg is not installed");
  EXPECT_EQ(rig.opened, 1);  // only the last reached the encoder
  EXPECT_FALSE(d.job);
  rig.fail_at = -1;
  EXPECT_EQ(ph::ui::start_video_export(app), "");
  EXPECT_EQ(d.job->total(), 16);  // 0.5 .. 1.0 s at 30 fps
  ph::ui::StudioApp none;  // no encoder in this build (the browser)
  none.studio = app.studio;
  EXPECT_EQ(ph::ui::start_video_export(none), "video export: not in this build (headless: phstudio render SCENE --video FILE.mp4)");
}

}  // namespace
