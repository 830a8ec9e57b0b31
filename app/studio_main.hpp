#pragma once
// `phstudio [SCENE.json] [--script FILE] [--dump-state FILE] [--screenshot FILE] [--size WxH] [--headless]
// [--frames N]`: the interactive studio (GLFW window), or the same frames headless (EGL surfaceless)
// when there is no display or --headless is given. Headless with none of --script, --dump-state,
// --screenshot, --timing, --until, --frames (make run on a server): the main job, the scene played to its
// verdict, its picture and video written into --out-dir DIR (default phstudio_run; make run: build/run)
// and the verdict with its numbers on stdout.
#include <iosfwd>
#include <string>
#include <vector>

namespace ph::studio {

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// `phstudio render SCENE.json --out FILE.png [--size WxH] [--steps N] [--panels on|off]
// [--view front|side|top|iso] [--meta FILE]`: the studio's frame after N planner steps, rendered with EGL
// surfaceless (no display, no GPU needed); --meta writes where the target, the control points and the
// curve land on the image (pixels), for semantic checks. `--video FILE.mp4 [--fps F] [--from T] [--to T]`
// instead of --out: the run (computed to its verdict, or to --to) as a video, frame k at t = from + k / fps
// showing the last timeline step at or before it (ui/video.hpp), piped to ffmpeg (app/video_encoder.hpp);
// --meta then lists each frame's t and step, and the camera.
int render(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ph::studio
