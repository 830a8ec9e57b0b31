#pragma once
// The `phstudio` command line: subcommands with JSON in (stdin or a file) and JSON out (stdout).
// Exit codes: 0 success, 1 internal failure, 2 invalid input or usage (one line on stderr).
#include <iosfwd>
#include <string>
#include <vector>

namespace ph::cli {

int run(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace ph::cli
