#pragma once
// `phstudio [SCENE.json] [--script FILE] [--dump-state FILE] [--screenshot FILE] [--size WxH] [--headless]
// [--frames N]`: the interactive studio (GLFW window), or the same frames headless (EGL surfaceless)
// when there is no display or --headless is given.
#include <iosfwd>
#include <string>
#include <vector>

namespace ph::studio {

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ph::studio
