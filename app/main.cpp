#include <iostream>
#include <string>
#include <vector>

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
  return ph::cli::run(args, std::cin, std::cout, std::cerr);
}
