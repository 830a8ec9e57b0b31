#include <iostream>
#include <string>
#include <vector>

#include "app/bridge_main.hpp"
#include "app/cli.hpp"
#include "app/studio_main.hpp"

// `phstudio COMMAND ...` runs a command-line subcommand; `phstudio`, `phstudio SCENE.json` and the
// studio's options (--script, --dump-state, --headless, ...) open the studio.
int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  const std::vector<std::string> args(argv + 1, argv + argc);
  const bool studio = args.empty() || (args[0].size() > 5 && args[0].compare(args[0].size() - 5, 5, ".json") == 0) ||
                      (args[0].rfind("--", 0) == 0 && args[0] != "--help");
  if (studio) return ph::studio::run(args, std::cout, std::cerr);
  if (args[0] == "render") {
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    if (!rest.empty() && (rest[0] == "--help" || rest[0] == "-h")) {
      std::cout << "usage: phstudio render SCENE.json --out FILE.png [--size WxH] [--steps N] [--panels on|off]\n"
                   "                       [--view front|side|top|iso | --camera FILE] [--scale 1|2|4] [--transparent] [--meta FILE]\n"
                   "       phstudio render SCENE.json --video FILE.mp4 [--fps F] [--from T] [--to T] [--size WxH] [--panels on|off]\n"
                   "                       [--view ... | --camera FILE] [--meta FILE]\n"
                   "  Renders the studio's frame after N planner steps headless (EGL surfaceless, no display or GPU needed),\n"
                   "  or a video of the run: frame k shows t = from + k / fps (the last at --to; default the whole run to\n"
                   "  its verdict), the last step at or before it, encoded by ffmpeg (H.264; W and H even).\n";
      return 0;
    }
    return ph::studio::render(rest, std::cout, std::cerr);
  }
  if (args[0] == "rig-sim") return ph::studio::rig_sim({args.begin() + 1, args.end()}, std::cout, std::cerr);
  if (args[0] == "bridge") return ph::studio::bridge({args.begin() + 1, args.end()}, std::cout, std::cerr);
  return ph::cli::run(args, std::cin, std::cout, std::cerr);
}
