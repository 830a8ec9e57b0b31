#include "ui/video.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ph::ui {
namespace {

constexpr double kStepSlack = 1e-6;  // of a step: t / dt's round-off (0.15 / 0.05 = 2.9999999999999996)

std::string number(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

int video_step_at(double t, double dt, int steps) {
  if (steps <= 0) return -1;
  if (!(dt > 0) || !std::isfinite(t)) return steps - 1;
  const double i = std::floor(t / dt + kStepSlack);
  return static_cast<int>(std::clamp(i, 0.0, static_cast<double>(steps - 1)));
}

int VideoSchedule::frames() const {
  if (!(fps > 0) || !(to >= from)) return 0;
  return static_cast<int>(std::ceil((to - from) * fps - 1e-9)) + 1;
}

double VideoSchedule::time(int k) const { return std::min(from + k / fps, to); }

int VideoSchedule::step(int k) const { return video_step_at(time(k), dt, steps); }

std::string check_video_range(double fps, double from, double to, double run_end, bool flags) {
  const std::string f = flags ? "--fps" : "fps", a = flags ? "--from" : "from", b = flags ? "--to" : "to";
  if (!std::isfinite(fps) || !(fps >= kMinVideoFps) || fps > kMaxVideoFps)
    return f + ": must be a number >= " + number(kMinVideoFps) + " and <= " + number(kMaxVideoFps) + " (frames per simulated second), got " + number(fps);
  const double slack = 1e-9 * std::max(1.0, std::abs(run_end));
  if (!std::isfinite(from) || from < 0) return a + ": must be a time >= 0 s, got " + number(from);
  if (!std::isfinite(to) || to < 0) return b + ": must be a time >= 0 s, got " + number(to);
  if (from > to) return a + ": " + number(from) + " s is after " + b + " " + number(to) + " s";
  if (from > run_end + slack) return a + ": " + number(from) + " s is past the run's end (its last step at " + number(run_end) + " s)";
  if (to > run_end + slack) return b + ": " + number(to) + " s is past the run's end (its last step at " + number(run_end) + " s)";
  return "";
}

std::string check_video_size(int w, int h, bool flags) {
  const std::string s = flags ? "--size" : "size";
  if (w < 64 || h < 64 || w > 8192 || h > 8192)
    return s + ": must be WxH with 64 <= W, H <= 8192, got " + std::to_string(w) + "x" + std::to_string(h);
  if (w % 2 || h % 2)
    return s + ": a video's width and height must be even (yuv420p halves both), got " + std::to_string(w) + "x" + std::to_string(h);
  return "";
}

void VideoExport::frame_done() {
  if (state_ != State::running) return;
  if (++done_ >= total()) state_ = State::finished;
}

void VideoExport::cancel() {
  if (state_ == State::running) state_ = State::cancelled;
}

void VideoExport::fail(const std::string& why) {
  if (state_ == State::running || state_ == State::finished) state_ = State::failed, error_ = why;
}

std::string VideoExport::progress_text() const {
  char b[160];
  switch (state_) {
    case State::running:
      std::snprintf(b, sizeof b, "frame %d of %d (t = %.2f s)", done_ + 1, total(), next_time());
      return b;
    case State::finished:
      return "wrote " + path_ + " (" + std::to_string(total()) + " frames)";
    case State::cancelled:
      return "video export cancelled after " + std::to_string(done_) + " of " + std::to_string(total()) + " frames: " + path_ + " not written";
    case State::failed:
      return "cannot export " + path_ + ": " + error_;
  }
  return "";
}

}  // namespace ph::ui
