// Video export (issue 21), as a user runs it: `phstudio render SCENE --video FILE` headless (EGL
// surfaceless, no X server) through Debian's ffmpeg, checked with ffprobe and by decoding frames; its
// refusals; and `make run` without a display (the main job: the default scene played to its verdict,
// its picture and its video in build/run).
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

using nlohmann::json;

const std::string kSource = PHSTUDIO_SOURCE_DIR, kExe = PHSTUDIO_EXE;

std::string temp_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/phstudio_video_XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  return dir;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct Outcome {
  int code = -1;
  std::string out, err;
};

// A shell command line with stdout and stderr captured.
Outcome sh(const std::string& cmd) {
  const std::string out = temp_dir() + "/sh.out", err = temp_dir() + "/sh.err";
  const int status = std::system((cmd + " > " + out + " 2> " + err).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

// `phstudio render SCENE ARGS` without a display.
Outcome render(const std::string& scene, const std::string& args, const std::string& env = "") {
  return sh("env -u DISPLAY -u WAYLAND_DISPLAY " + env + " " + kExe + " render " + kSource + "/assets/scenes/" + scene + ".json " + args);
}

struct Probe {
  int frames = -1, width = -1, height = -1;
  std::string codec;
};
// ffprobe -count_frames: the frames decoded (not the container's claim), the size and the codec.
Probe probe(const std::string& file) {
  const Outcome r = sh("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width,height,codec_name -of json " + file);
  Probe p;
  if (r.code != 0) return p;
  const json s = json::parse(r.out)["streams"][0];
  p.frames = std::stoi(s["nb_read_frames"].get<std::string>());
  p.width = s["width"], p.height = s["height"];
  p.codec = s["codec_name"];
  return p;
}

// Luma (8-bit grey) of a picture or of frame k of a video, decoded by ffmpeg.
std::vector<unsigned char> luma(const std::string& file, int frame = -1) {
  const std::string raw = temp_dir() + "/luma.raw";
  const std::string select = frame >= 0 ? " -vf 'select=eq(n\\," + std::to_string(frame) + ")' -vframes 1" : "";
  const Outcome r = sh("ffmpeg -v error -y -i " + file + select + " -f rawvideo -pix_fmt gray " + raw);
  if (r.code != 0) return {};
  const std::string s = slurp(raw);
  return {s.begin(), s.end()};
}

double mean_abs(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
  if (a.size() != b.size() || a.empty()) return 1e9;
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::abs(a[i] - b[i]);
  return s / a.size();
}

// On the pixels where two pictures differ by more than 24 grey levels (> 200 of them), the frame is nearer
// `own` than the midpoint of the two (mean distance under 12) and `other` is farther than that.
void expect_nearer(const std::vector<unsigned char>& frame, const std::vector<unsigned char>& own, const std::vector<unsigned char>& other,
                   const std::string& what) {
  ASSERT_EQ(frame.size(), own.size());
  ASSERT_EQ(frame.size(), other.size());
  double d_own = 0, d_other = 0;
  int n = 0;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (std::abs(own[i] - other[i]) <= 24) continue;
    d_own += std::abs(frame[i] - own[i]), d_other += std::abs(frame[i] - other[i]), ++n;
  }
  ASSERT_GT(n, 200) << what << ": the two pictures look alike";
  EXPECT_LT(d_own / n, 12.0) << what << " (" << n << " px)";
  EXPECT_GT(d_other / n, 12.0) << what << " (" << n << " px)";
}

// ------------------------------------------------------------------------------------ encoding -------

// A short clip of a preset: the frame count ffprobe decodes is the schedule's, ceil((to - from) fps) + 1
// (frames at from + k / fps, the last clamped to `to`), at the asked size, H.264.
TEST(Video, AShortClipHasTheAskedFrameCountAndSize) {
  struct Case {
    std::string scene, args;
    int frames, w, h;
  };
  const std::vector<Case> cases = {
      {"three_obstacles", "--fps 10 --from 0 --to 1 --size 160x120", 11, 160, 120},      // 1 s at 10 fps: both ends
      {"three_obstacles", "--fps 24 --from 2 --to 2.5 --size 192x108", 13, 192, 108},   // ceil(12) + 1
      {"three_obstacles", "--fps 10 --from 1 --to 1.01 --size 160x120", 2, 160, 120},   // ceil(0.1) + 1: the last at `to`
      {"one_obstacle", "--fps 7 --from 0.5 --to 0.5 --size 128x96", 1, 128, 96},        // one instant, one frame
      {"finger_one", "--fps 30 --size 160x120", 31, 160, 120},                          // the whole run: 0 to 1.00 s
  };
  for (const Case& c : cases) {
    const std::string file = temp_dir() + "/clip.mp4";
    std::filesystem::remove(file);
    const Outcome r = render(c.scene, "--video " + file + " --panels off " + c.args);
    ASSERT_EQ(r.code, 0) << c.args << ": " << r.err;
    EXPECT_EQ(r.out, file + "\n");
    const Probe p = probe(file);
    EXPECT_EQ(p.frames, c.frames) << c.scene << " " << c.args;
    EXPECT_EQ(p.width, c.w) << c.args;
    EXPECT_EQ(p.height, c.h) << c.args;
    EXPECT_EQ(p.codec, "h264") << c.args;  // Debian's ffmpeg has libx264
    EXPECT_FALSE(std::filesystem::exists(file + ".part")) << c.args;
  }
}

// --meta: each frame's time and step, the schedule's: t_k = from + k / fps (clamped to `to`) and the
// timeline's last step at or before it, floor(t_k / dt).
TEST(Video, TheMetaFileListsEachFramesTimeAndStep) {
  const std::string file = temp_dir() + "/meta.mp4", meta = temp_dir() + "/meta.json";
  const Outcome r = render("three_obstacles", "--video " + file + " --fps 30 --from 0.5 --to 1.5 --size 160x120 --panels off --meta " + meta);
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(slurp(meta));
  ASSERT_EQ(m["frames"], 31);
  ASSERT_EQ(m["schedule"].size(), 31u);
  for (int k = 0; k < 31; ++k) {
    const double t = std::min(0.5 + k / 30.0, 1.5);
    EXPECT_EQ(m["schedule"][k]["t"].get<double>(), t) << k;
    EXPECT_EQ(m["schedule"][k]["step"].get<int>(), static_cast<int>(std::floor(t / 0.05 + 1e-6))) << k;
  }
  EXPECT_EQ(m["schedule"][0]["step"], 10);   // t = 0.5 s: step 10 exactly
  EXPECT_EQ(m["schedule"][1]["step"], 10);   // 0.533 s: still step 10 (step 11 is at 0.55 s)
  EXPECT_EQ(m["schedule"][2]["step"], 11);   // 0.567 s
  EXPECT_EQ(m["schedule"][30]["step"], 30);  // 1.5 s: step 30
  EXPECT_EQ(probe(file).frames, 31);
}

// The video's frame k is the picture `render --steps step+1` draws at that step, with the video's camera
// (--meta's, given back with --camera), within the codec's error; and not its neighbours'. The measure is
// luma (yuv420p keeps it at full resolution; the colour planes are halved, which moves thin coloured
// lines): over the whole frame the codec's error on this scene is 1.5 grey levels (measured), so the
// whole-frame mean must be under 3; on the pixels where the neighbouring step's picture differs from
// this step's by more than 24 grey levels (the base moves 5 mm a step: about 1000 pixels at 640x480),
// the frame must lie nearer this step's picture than the midpoint of the two (mean under 12), and the
// neighbour's farther than that (measured: 3.6 and 4.3 against 68 and 50).
TEST(Video, AFrameIsThePictureRenderDrawsAtItsStep) {
  const std::string file = temp_dir() + "/steps.mp4", meta = temp_dir() + "/steps.json", cam = temp_dir() + "/camera.json";
  ASSERT_EQ(render("three_obstacles", "--video " + file + " --fps 20 --from 0 --to 3 --size 640x480 --panels off --meta " + meta).code, 0);
  const json m = json::parse(slurp(meta));
  std::ofstream(cam) << m["camera"].dump() << "\n";
  for (const int k : {50, 23}) {
    const int step = m["schedule"][k]["step"];
    ASSERT_EQ(step, k);  // 20 fps at dt = 0.05 s: a frame a step
    const std::vector<unsigned char> frame = luma(file, k);
    std::vector<std::vector<unsigned char>> pic;  // steps step - 1, step, step + 1
    for (int s = step - 1; s <= step + 1; ++s) {
      const std::string png = temp_dir() + "/step" + std::to_string(s) + ".png";
      ASSERT_EQ(render("three_obstacles", "--out " + png + " --steps " + std::to_string(s + 1) + " --size 640x480 --panels off --camera " + cam).code, 0);
      pic.push_back(luma(png));
    }
    ASSERT_EQ(frame.size(), 640u * 480u);
    EXPECT_LT(mean_abs(frame, pic[1]), 3.0) << "frame " << k;
    for (const int other : {0, 2}) expect_nearer(frame, pic[1], pic[other], "frame " + std::to_string(k) + ", step " + std::to_string(step + other - 1));
  }
}

// An ffmpeg without libx264 (Debian's, its encoder list filtered by a wrapper on PATH): MPEG-4 part 2,
// the same frames and size.
TEST(Video, WithoutLibx264ItIsMpeg4) {
  const std::string bin = temp_dir() + "/nox264";
  std::filesystem::create_directories(bin);
  {
    std::ofstream f(bin + "/ffmpeg");
    f << "#!/bin/sh\ncase \"$*\" in *-encoders*) /usr/bin/ffmpeg \"$@\" | grep -v libx264; exit 0;; esac\nexec /usr/bin/ffmpeg \"$@\"\n";
  }
  std::filesystem::permissions(bin + "/ffmpeg", std::filesystem::perms::owner_all);
  const std::string file = temp_dir() + "/mpeg4.mp4", meta = temp_dir() + "/mpeg4.json";
  const Outcome r = render("three_obstacles", "--video " + file + " --fps 10 --to 1 --size 160x120 --meta " + meta, "PATH=" + bin + ":/usr/bin:/bin");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(slurp(meta))["codec"], "mpeg4");
  const Probe p = probe(file);
  EXPECT_EQ(p.codec, "mpeg4");
  EXPECT_EQ(p.frames, 11);
  EXPECT_EQ(p.width, 160);
  EXPECT_EQ(p.height, 120);
}

// ------------------------------------------------------------------------------------ refusals -------

// Bad flags: exit 2, one line naming the flag, the value and why, and no file.
TEST(Video, BadFlagsAreRefusedOnOneLine) {
  const std::string file = temp_dir() + "/bad.mp4";
  const std::string v = "--video " + file + " --size 160x120 ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {v + "--fps 0", "--fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 0"},
      {v + "--fps 1e-6", "--fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 1e-06"},
      {v + "--fps -5", "--fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got -5"},
      {v + "--fps 240.5", "--fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 240.5"},
      {v + "--fps fast", "--fps: must be a number, got 'fast'"},
      {v + "--fps nan", "--fps: must be a number, got 'nan'"},
      {v + "--from 2 --to 1", "--from: 2 s is after --to 1 s"},
      {v + "--from -0.1", "--from: must be a time >= 0 s, got -0.1"},
      {v + "--to 100", "--to: 100 s is past the run's end (its last step at 16.5 s)"},
      {v + "--from 17", "--from: 17 s is past the run's end (its last step at 16.5 s)"},
      {"--video " + file + " --size 161x120", "--size: a video's width and height must be even (yuv420p halves both), got 161x120"},
      {"--video " + file + " --size 160x121", "--size: a video's width and height must be even (yuv420p halves both), got 160x121"},
      {"--video " + temp_dir() + "/bad.avi", "--video: the file must end in .mp4, .mov or .mkv, got '" + temp_dir() + "/bad.avi'"},
      {v + "--out " + temp_dir() + "/x.png", "--out and --video: give one (a picture or a video)"},
      {v + "--steps 3", "--steps: not with --video (--from and --to choose the steps it shows)"},
      {"--out " + temp_dir() + "/x.png --fps 30", "--fps: only with --video"},
      {"--out " + temp_dir() + "/x.png --to 3", "--to: only with --video"},
      {"--video", "--video: needs a file (.mp4, .mov or .mkv)"},
      {v + "--scale 2", "--scale: not with --video (--size is the video's size)"},
      {v + "--transparent", "--transparent: not with --video (a video has no alpha)"},
      // the file's folder, checked before ffmpeg starts (else ffmpeg's start fails, exit 1, blaming it)
      {"--video " + temp_dir() + "/nodir/x.mp4 --size 160x120", "--video: the folder '" + temp_dir() + "/nodir' does not exist"},
      {"--video /proc/self/x.mp4 --size 160x120", "--video: the folder '/proc/self' is not writable"},  // even for root
      {"--video " + temp_dir() + "/afile/x.mp4 --size 160x120", "--video: '" + temp_dir() + "/afile' is not a folder"},
  };
  std::ofstream(temp_dir() + "/afile") << "x\n";
  for (const auto& [args, message] : cases) {
    const Outcome r = render("three_obstacles", args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err, "phstudio: render: " + message + "\n") << args;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_FALSE(std::filesystem::exists(file)) << args;
  }
  // --to within the run and exactly its end are taken (the end: 16.5 s, step 330)
  EXPECT_EQ(render("three_obstacles", v + "--fps 1 --from 16 --to 16.5").code, 0);
  EXPECT_EQ(probe(file).frames, 2);
  // the lowest rate, 0.01: ffmpeg (libx264 here) takes it; one frame a 100 s, so 0 .. 1 s is 2 frames
  EXPECT_EQ(render("three_obstacles", v + "--fps 0.01 --to 1").code, 0);
  EXPECT_EQ(probe(file).frames, 2);
}

// No ffmpeg on PATH: exit 2 and what to install, before anything is drawn.
TEST(Video, AMissingFfmpegIsNamed) {
  const std::string file = temp_dir() + "/none.mp4";
  const Outcome r = render("three_obstacles", "--video " + file + " --size 160x120", "PATH=" + temp_dir() + "/empty");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "phstudio: render: --video: ffmpeg is not installed (no ffmpeg on PATH; Debian's package ffmpeg, which make deps installs)\n");
  EXPECT_FALSE(std::filesystem::exists(file));
}

// An ffmpeg that fails (here a stand-in on PATH: one that stops at once, one that reads every frame and
// then fails): exit 1 with its message, and neither the file nor its .part is left.
TEST(Video, AnFfmpegFailureLeavesNoFile) {
  const std::string bin = temp_dir() + "/fakebin";
  std::filesystem::create_directories(bin);
  const std::string file = temp_dir() + "/failed.mp4";
  const std::vector<std::pair<std::string, std::string>> fakes = {
      {"echo 'Disk quota exceeded' >&2; exit 1", "ffmpeg stopped reading frames: Disk quota exceeded"},
      {"cat > /dev/null; echo 'Conversion failed!' >&2; exit 1", "ffmpeg failed (exit 1): Conversion failed!"},
  };
  for (const auto& [body, message] : fakes) {
    {
      std::ofstream f(bin + "/ffmpeg");
      f << "#!/bin/sh\ncase \"$*\" in *-encoders*) exit 0;; esac\n" << body << "\n";
    }
    std::filesystem::permissions(bin + "/ffmpeg", std::filesystem::perms::owner_all);
    const Outcome r = render("three_obstacles", "--video " + file + " --size 320x240 --to 2", "PATH=" + bin + ":/usr/bin:/bin");
    EXPECT_EQ(r.code, 1) << body;
    EXPECT_EQ(r.err, "phstudio: render: --video " + file + ": " + message + "\n") << body;
    EXPECT_TRUE(r.out.empty());
    EXPECT_FALSE(std::filesystem::exists(file)) << body;
    EXPECT_FALSE(std::filesystem::exists(file + ".part")) << body;
    EXPECT_FALSE(std::filesystem::exists(file + ".part.log")) << body;
  }
}

// SIGTERM (kill; Ctrl+C's SIGINT takes the same handler) while ffmpeg encodes: ffmpeg is killed, and
// neither FILE, FILE.part nor FILE.part.log is left; the exit is the signal's. The signal is sent once
// FILE.part exists (ffmpeg has started writing), polled, not timed; the run, 1280x800 over 16.5 s at
// 240 fps (3961 frames), is far from done by then (its outcome checked: it did not finish).
TEST(Video, ASignalLeavesNoPartFiles) {
  const std::string file = temp_dir() + "/signalled.mp4", pid_file = temp_dir() + "/signalled.pid";
  const Outcome r = sh("{ env -u DISPLAY -u WAYLAND_DISPLAY " + kExe + " render " + kSource + "/assets/scenes/three_obstacles.json --video " + file +
                       " --size 1280x800 --fps 240 & echo $! > " + pid_file + "; i=0; while [ ! -e " + file + ".part ] && [ $i -lt 6000 ]; do sleep 0.01; i=$((i+1)); done; " +
                       "ls " + file + ".part.log; kill -TERM $(cat " + pid_file + "); wait $(cat " + pid_file + "); echo status $?; }");
  EXPECT_NE(r.out.find(file + ".part.log\n"), std::string::npos) << r.out << r.err;  // it was there when the signal came
  EXPECT_NE(r.out.find("status 143"), std::string::npos) << r.out << r.err;         // 128 + SIGTERM: killed, not finished
  EXPECT_FALSE(std::filesystem::exists(file));
  EXPECT_FALSE(std::filesystem::exists(file + ".part"));
  EXPECT_FALSE(std::filesystem::exists(file + ".part.log"));
}

// ------------------------------------------------------------------------- File > Export video -------

// The studio headless (EGL surfaceless: the desktop's code above the platform) with a script, or in a
// real GLFW window on Xvfb (`window`); its state.
Outcome studio(const json& script, const std::string& state, bool window = false) {
  const std::string file = temp_dir() + "/studio_script.json";
  std::ofstream(file) << script.dump() << "\n";
  const std::string prefix = window ? "xvfb-run -a -s \"-screen 0 1280x800x24\" " : "env -u DISPLAY -u WAYLAND_DISPLAY ";
  return sh(prefix + kExe + " " + kSource + "/assets/scenes/three_obstacles.json " + (window ? "" : "--headless ") + "--size 640x400 --script " +
            file + " --dump-state " + state);
}

// The dialog's Start (the script action fills its fields) on a played run: the export runs in the UI
// frames that follow, the file has the schedule's frames at the dialog's size, and the state says so.
TEST(Video, TheStudiosExportWritesTheRunsTimeline) {
  const std::string file = temp_dir() + "/studio.mp4", state = temp_dir() + "/studio_state.json";
  std::filesystem::remove(file);
  const json script = json::array({{{"action", "play"}, {"steps", 40}},
                                   {{"action", "export_video"}, {"file", file}, {"fps", 10}, {"from", 0.5}, {"to", 1.5}, {"size", {160, 120}}},
                                   {{"action", "frames"}, {"count", 20}}});
  const Outcome r = studio(script, state);
  ASSERT_EQ(r.code, 0) << r.err;
  const json st = json::parse(slurp(state));
  EXPECT_EQ(st["video"]["state"], "finished") << st["video"].dump();
  EXPECT_EQ(st["video"]["done"], 11);
  EXPECT_EQ(st["video"]["total"], 11);
  EXPECT_EQ(st["planner"]["playhead"], 39);  // the studio's own run untouched by the export's scrubbing
  const Probe p = probe(file);
  EXPECT_EQ(p.frames, 11);
  EXPECT_EQ(p.width, 160);
  EXPECT_EQ(p.height, 120);
  EXPECT_FALSE(std::filesystem::exists(file + ".part"));
}

// The same in the desktop's real GLFW window (Xvfb): the frames drawn offscreen between the window's
// frames (the window's framebuffer bound again after each), the file the schedule's, and the video's
// frame the 3D view (not the window's panels): the decoded frame 10 is the frame `render --panels off`
// draws at its step with the studio's camera at a 640x360 size, within the codec's error (luma, < 3), and
// nearer it than steps 9 and 11 (on the pixels that tell them apart, as above).
TEST(Video, TheStudiosExportInARealWindow) {
  const std::string file = temp_dir() + "/window.mp4", state = temp_dir() + "/window_state.json", cam = temp_dir() + "/window_cam.json";
  std::filesystem::remove(file);
  const json script = json::array({{{"action", "play"}, {"steps", 40}},
                                   {{"action", "export_video"}, {"file", file}, {"fps", 20}, {"from", 0}, {"to", 1}, {"size", {640, 360}}},
                                   {{"action", "frames"}, {"count", 30}}});
  const Outcome r = studio(script, state, true);
  ASSERT_EQ(r.code, 0) << r.err;
  const json st = json::parse(slurp(state));
  ASSERT_EQ(st["platform"], "glfw");
  EXPECT_EQ(st["video"]["state"], "finished") << st["video"].dump();
  const Probe p = probe(file);
  EXPECT_EQ(p.frames, 21);
  EXPECT_EQ(p.width, 640);
  EXPECT_EQ(p.height, 360);
  std::ofstream(cam) << st["camera"].dump() << "\n";  // the studio's camera, unchanged since Start (nothing moved it)
  const std::string png = temp_dir() + "/window_step10.png";
  ASSERT_EQ(render("three_obstacles", "--out " + png + " --steps 11 --size 640x360 --panels off --camera " + cam).code, 0);
  const std::vector<unsigned char> frame = luma(file, 10), pic = luma(png);
  ASSERT_EQ(frame.size(), 640u * 360u);
  EXPECT_LT(mean_abs(frame, pic), 3.0);
  for (const int other : {10, 12}) {  // steps 9 and 11: the frame is step 10's, not its neighbours'
    const std::string o = temp_dir() + "/window_other.png";
    ASSERT_EQ(render("three_obstacles", "--out " + o + " --steps " + std::to_string(other) + " --size 640x360 --panels off --camera " + cam).code, 0);
    expect_nearer(frame, pic, luma(o), "the window's frame 10 against step " + std::to_string(other - 1));
  }
}

// Cancel, the frame after Start (a 1280x720 export of the whole run, 150 frames, 3 a UI frame: the
// script's frames_per_frame, not the 30 ms clock): cancelled after the 3 frames of the one UI frame
// between, no file, no .part, no .part.log; Start's refusal fails the script (exit 2) with the dialog's words.
TEST(Video, TheStudiosCancelLeavesNoFile) {
  const std::string file = temp_dir() + "/cancelled.mp4", state = temp_dir() + "/cancel_state.json";
  const json script = json::array({{{"action", "play"}, {"steps", 100}},
                                   {{"action", "export_video"}, {"file", file}, {"fps", 30}, {"size", {1280, 720}}, {"frames_per_frame", 3}},
                                   {{"action", "cancel_video"}}});
  const Outcome r = studio(script, state);
  ASSERT_EQ(r.code, 0) << r.err;
  const json st = json::parse(slurp(state));
  EXPECT_EQ(st["video"]["state"], "cancelled") << st["video"].dump();
  EXPECT_EQ(st["video"]["total"], 150);  // 0 .. 4.95 s at 30 fps: ceil(148.5) + 1
  EXPECT_EQ(st["video"]["done"], 3);
  EXPECT_FALSE(std::filesystem::exists(file));
  EXPECT_FALSE(std::filesystem::exists(file + ".part"));
  EXPECT_FALSE(std::filesystem::exists(file + ".part.log"));
  const json bad = json::array({{{"action", "play"}, {"steps", 10}}, {{"action", "export_video"}, {"file", file}, {"fps", 500}}});
  const Outcome b = studio(bad, state);
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("video export: fps: must be a number >= 0.01 and <= 240 (frames per simulated second), got 500"), std::string::npos) << b.err;
  EXPECT_FALSE(std::filesystem::exists(file));
  // the file's folder, checked before ffmpeg starts (the dialog's words, as render's)
  const std::string nodir = temp_dir() + "/nodir_dialog/x.mp4";
  const Outcome f = studio(json::array({{{"action", "play"}, {"steps", 10}}, {{"action", "export_video"}, {"file", nodir}}}), state);
  EXPECT_EQ(f.code, 2);
  EXPECT_NE(f.err.find("video export: the folder '" + temp_dir() + "/nodir_dialog' does not exist"), std::string::npos) << f.err;
}

// ------------------------------------------------------------------------------------ make run -------

// `phstudio --help` names every flag the studio takes (it lacked --out-dir, --camera, --screenshot-scale,
// --transparent) and says what it does without a display: the main job, not "prints a summary".
TEST(Video, TheStudiosHelpListsItsFlagsAndTheMainJob) {
  const Outcome r = sh(kExe + " --help");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string studio = r.out.substr(r.out.find("the studio (docs/studio.md):"));
  for (const char* flag : {"--script FILE", "--dump-state FILE", "--screenshot FILE", "--screenshot-scale 1|2|4", "--transparent", "--size WxH", "--headless",
                           "--frames N", "--timing", "--play", "--ui-scale S", "--until FILE", "--out-dir DIR", "--camera FILE"})
    EXPECT_NE(studio.find(flag), std::string::npos) << flag;
  EXPECT_NE(studio.find("the main job"), std::string::npos) << studio;
  EXPECT_NE(studio.find("default phstudio_run"), std::string::npos) << studio;
  EXPECT_NE(studio.find("exit 2 without ffmpeg"), std::string::npos) << studio;
}

// What `make run` runs without a display (the Makefile's run target: phstudio --out-dir build/run): the
// default scene played to its verdict, its picture and its video in the folder, and on stdout where they
// are and the verdict with its numbers, which agree with it and with `phstudio plan`. And a scene that
// stalls says so, with a tip error above its tolerance.
TEST(Video, MakeRunWithoutADisplayWritesThePictureTheVideoAndTheVerdict) {
  const std::string makefile = slurp(kSource + "/Makefile");
  ASSERT_NE(makefile.find("\n\t$(BUILD)/phstudio --out-dir $(BUILD)/run\n"), std::string::npos) << "the run target changed: update this test";
  struct Case {
    std::string scene, name, verdict;
  };
  // a tolerance of 1.25 mm (not a round tenth: "%.1f" printed it 1.2, under an error of 1.24 said "<=")
  const std::string tol_scene = temp_dir() + "/tol125.json";
  {
    json sj = json::parse(slurp(kSource + "/assets/scenes/three_obstacles.json"));
    sj["planner"]["tolerance"] = 0.00125;
    std::ofstream(tol_scene) << sj.dump(2) << "\n";
  }
  for (const Case& c : {Case{"", "default", "reached"}, Case{kSource + "/assets/scenes/cbha_table.json", "cbha_table", "stalled"},
                        Case{tol_scene, "tol125", "reached"}}) {
    const std::string dir = temp_dir() + "/run_" + c.name;
    const Outcome r = sh("env -u DISPLAY -u WAYLAND_DISPLAY " + kExe + " " + c.scene + " --out-dir " + dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string png = dir + "/" + c.name + ".png", mp4 = dir + "/" + c.name + ".mp4";
    EXPECT_NE(r.out.find("picture: " + png + " (1280x800"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("video:   " + mp4 + " ("), std::string::npos) << r.out;
    int w = 0, h = 0, n = 0;
    ASSERT_TRUE(stbi_info(png.c_str(), &w, &h, &n)) << png;
    EXPECT_EQ(w, 1280);
    EXPECT_EQ(h, 800);
    const std::string scene = c.scene.empty() ? kSource + "/assets/scenes/three_obstacles.json" : c.scene;
    const json plan = json::parse(sh(kExe + " plan " + scene + " | tail -1").out)["summary"];
    const int steps = plan["steps"];
    const double t_end = (steps - 1) * 0.05;
    const Probe p = probe(mp4);
    EXPECT_EQ(p.frames, static_cast<int>(std::ceil(t_end * 30 - 1e-9)) + 1) << r.out;  // 0 .. t_end at 30 fps
    EXPECT_GT(p.frames, 0);
    EXPECT_EQ(p.width, 640);
    EXPECT_EQ(p.height, 400);
    // the verdict line: its word, and the numbers it rests on
    std::smatch v;
    ASSERT_TRUE(std::regex_search(r.out, v, std::regex("verdict: ([a-z ]+): .*final tip error ([0-9.]+) mm (<=|>) (the tolerance )?([0-9.]+) mm at t = ([0-9.]+) s \\(step ([0-9]+)\\)")))
        << r.out;
    EXPECT_EQ(v[1].str(), c.verdict);
    const double err_mm = std::stod(v[2].str()), tol_mm = std::stod(v[5].str());
    EXPECT_NEAR(err_mm, 1e3 * plan["final_tip_error"].get<double>(), 0.005);
    EXPECT_EQ(v[3].str(), err_mm <= tol_mm ? "<=" : ">");
    // the same digits for both, at least 2 (the comparison printed is the comparison made)
    const auto decimals = [](const std::string& x) { return x.find('.') == std::string::npos ? 0 : static_cast<int>(x.size() - x.find('.') - 1); };
    EXPECT_EQ(decimals(v[2].str()), decimals(v[5].str())) << v[0];
    EXPECT_GE(decimals(v[2].str()), 2) << v[0];
    if (c.name == "tol125") {
      EXPECT_EQ(v[5].str(), "1.25") << v[0];
      EXPECT_NE(r.out.find("within the tolerance " + v[5].str() + " mm of the target"), std::string::npos) << r.out;
    }
    EXPECT_EQ(r.out.rfind("phstudio: no display: ", 0), 0u) << r.out;
    EXPECT_EQ(c.verdict == "reached", err_mm <= tol_mm);
    EXPECT_EQ(plan["reached"].get<bool>(), c.verdict == "reached");
    EXPECT_EQ(plan["stalled"].get<bool>(), c.verdict == "stalled");
    EXPECT_NEAR(std::stod(v[6].str()), t_end, 0.005);
    EXPECT_EQ(std::stoi(v[7].str()), steps);
  }
  // no ffmpeg: the verdict and the picture all the same, the video not written, exit 2 with the reason
  const std::string dir = temp_dir() + "/run_noffmpeg";
  const Outcome r = sh("env -u DISPLAY -u WAYLAND_DISPLAY PATH=" + temp_dir() + "/empty " + kExe + " --out-dir " + dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "phstudio: render: --video: ffmpeg is not installed (no ffmpeg on PATH; Debian's package ffmpeg, which make deps installs)\n");
  EXPECT_NE(r.out.find("verdict: reached: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("picture: " + dir + "/default.png (1280x800"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("video:   not written (the error above)"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/default.png"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/default.mp4"));
  // --headless with a display (DISPLAY set; the main job never opens it): it says headless, not no display
  const Outcome h = sh("env DISPLAY=:4242 PATH=" + temp_dir() + "/empty " + kExe + " --headless --out-dir " + temp_dir() + "/run_headless");
  EXPECT_EQ(h.code, 2) << h.err;  // no ffmpeg: the quick way to the first line
  EXPECT_EQ(h.out.rfind("phstudio: headless: ", 0), 0u) << h.out;
  EXPECT_EQ(r.out.rfind("phstudio: no display: ", 0), 0u) << r.out;
}

}  // namespace
