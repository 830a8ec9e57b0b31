#pragma once
// `phstudio [SCENE.json] [--script FILE] [--dump-state FILE] [--screenshot FILE] [--size WxH] [--headless]
// [--frames N]`: the interactive studio (GLFW window), or the same frames headless (EGL surfaceless)
// when there is no display or --headless is given.
#include <iosfwd>
#include <string>
#include <vector>

namespace ph::studio {

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// `phstudio render SCENE.json --out FILE.png [--size WxH] [--steps N] [--panels on|off]
// [--view front|side|top|iso] [--meta FILE]`: the studio's frame after N planner steps, rendered with EGL
// surfaceless (no display, no GPU needed); --meta writes where the target, the control points and the
// curve land on the image (pixels), for semantic checks.
int render(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ph::studio
