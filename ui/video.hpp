#pragma once
// Video export (issue 21): which timeline step each frame of a video shows, the checks of the asked
// range and rate, the encoder's interface (the platform's: app/video_encoder.cpp pipes to ffmpeg) and
// the export's driver (progress, cancel) the studio's File > Export video dialog runs one frame at a
// time. No GL, no process, no clock: value types, testable on their own.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace ph::ui {

// The highest frame rate asked for (frames per simulated second).
constexpr double kMaxVideoFps = 240.0;
// The lowest (a frame per 100 simulated seconds): ffmpeg's MPEG-4 part 2 refuses a time base finer than
// 1/65535 ("time_incr too large" at 1e-4), libx264 and mpeg4 both encode 0.01 (checked with Debian's ffmpeg).
constexpr double kMinVideoFps = 0.01;

// A video of the run over simulated time [from, to] at `fps` frames per simulated second. Frame k
// (k = 0 .. frames() - 1) shows t_k = from + k / fps, the last one clamped to `to` (so the video ends on
// `to`, its verdict by default): frames() = ceil((to - from) fps) + 1 (1 s at 10 fps: 11 frames). The
// step it shows is the timeline's last step at or before t_k: step i holds t = i dt (phstudio plan's
// line i), so it is floor(t_k / dt) (a millionth of a step of round-off forgiven: t = 0.15 s at
// dt = 0.05 s is step 3, not 2), clamped to 0 .. steps - 1. `render --steps i + 1` draws that step.
struct VideoSchedule {
  double from = 0.0, to = 0.0, fps = 30.0;
  double dt = 0.05;  // the planner's step (s)
  int steps = 0;     // the timeline's size (steps 0 .. steps - 1)
  int frames() const;
  double time(int k) const;
  int step(int k) const;
};
// The step shown at simulated time t: floor(t / dt + 1e-6) clamped to 0 .. steps - 1 (-1: no steps).
int video_step_at(double t, double dt, int steps);

// The checks of a video's rate and range against a run whose last step is at run_end = (steps - 1) dt:
// kMinVideoFps <= fps <= kMaxVideoFps, 0 <= from <= to <= run_end (1e-9 run_end of round-off forgiven), all
// finite (checked in that order: the rate, the signs, from after to, past the end). "" or one line naming the flag, the value and why ("--fps: must be a number >= 0.01 and <= 240
// ..., got 0"): the command line's words (`flags` false: the dialog's field names, "fps", "from", "to").
std::string check_video_range(double fps, double from, double to, double run_end, bool flags = true);
// Width and height the encoder takes: even (yuv420p halves both for the colour planes), 64..8192.
std::string check_video_size(int width, int height, bool flags = true);

// The platform's encoder of one video file: RGBA frames, top row first, width x height x 4 bytes each.
// write() and finish() return "" or why not; abort() stops it and removes what it wrote (a cancel, a
// failure): a file is only there, under its name, once finish() returned "".
class VideoEncoder {
 public:
  virtual ~VideoEncoder() = default;
  virtual std::string write(const std::uint8_t* rgba) = 0;
  virtual std::string finish() = 0;
  virtual void abort() = 0;
};

// The export's driver: the schedule, how far it is, and whether it was cancelled or failed. The studio
// draws frame next_step() (scrub_to on a copy of the run), hands it to the encoder, then frame_done();
// a cancel or a failure ends it (the platform aborts the encoder: no partial file is left).
class VideoExport {
 public:
  enum class State { running, finished, cancelled, failed };
  VideoExport() = default;
  VideoExport(std::string path, VideoSchedule schedule, int width, int height)
      : path_(std::move(path)), schedule_(schedule), width_(width), height_(height) {}
  const std::string& path() const { return path_; }
  const VideoSchedule& schedule() const { return schedule_; }
  int width() const { return width_; }
  int height() const { return height_; }
  State state() const { return state_; }
  bool running() const { return state_ == State::running; }
  int done() const { return done_; }                     // frames encoded
  int total() const { return schedule_.frames(); }       // frames in all
  double fraction() const { return total() > 0 ? static_cast<double>(done_) / total() : 1.0; }
  int next_frame() const { return done_; }               // the frame to draw next (while running)
  int next_step() const { return schedule_.step(done_); }
  double next_time() const { return schedule_.time(done_); }
  // The frame next_frame() was encoded: the next one, or finished after the last (the platform then
  // calls the encoder's finish(), and fail() if that fails).
  void frame_done();
  void cancel();                          // the user's Cancel: ends a running export
  void fail(const std::string& why);      // the encoder's error: ends it
  const std::string& error() const { return error_; }
  std::string progress_text() const;      // "frame 12 of 301 (t = 0.37 s)", "cancelled", ...

 private:
  std::string path_;
  VideoSchedule schedule_;
  int width_ = 0, height_ = 0;
  int done_ = 0;
  State state_ = State::running;
  std::string error_;
};

}  // namespace ph::ui
