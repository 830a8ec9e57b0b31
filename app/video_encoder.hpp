#pragma once
// The video encoder (issue 21): raw RGBA frames piped to an `ffmpeg` child process (Debian's ffmpeg),
// H.264 (libx264, yuv420p) or, where that ffmpeg has no libx264, MPEG-4 part 2. The only place the
// studio starts a process: ui/ only sees ui::VideoEncoder.
#include <memory>
#include <string>

#include "ui/video.hpp"

namespace ph::studio {

// Whether the video file's folder exists and is writable: "" or the reason ("the folder 'D' does not
// exist", "'D' is not a folder", "the folder 'D' is not writable"), checked before ffmpeg is started.
std::string check_video_folder(const std::string& path);

// The `ffmpeg` on PATH ("" when there is none).
std::string find_ffmpeg();

// Starts ffmpeg writing `path` (.mp4, .mov or .mkv) from width x height RGBA frames at fps frames a
// second. It writes PATH.part and renames it to PATH once finish() has seen ffmpeg succeed; abort() or
// a failure kills it and removes PATH.part. nullptr and `why` when it cannot start. `codec` (optional)
// gets the codec chosen ("libx264" or "mpeg4").
std::unique_ptr<ui::VideoEncoder> open_ffmpeg(const std::string& path, int width, int height, double fps, std::string& why,
                                              std::string* codec = nullptr);

}  // namespace ph::studio
