#include "app/cli.hpp"

#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/ikm_json.hpp"

namespace ph::cli {
namespace {

constexpr int kOk = 0, kInternal = 1, kInvalid = 2;

struct Subcommand {
  const char* name;
  const char* summary;
  const char* usage;
  int (*run)(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err);
};

int invalid(std::ostream& err, const std::string& message) {
  err << "phstudio: " << message << "\n";
  return kInvalid;
}

// Reads the JSON input: the file named by the only positional argument, or standard input.
bool read_input(const std::vector<std::string>& args, std::istream& in, nlohmann::json& j, std::ostream& err,
                int& code) {
  std::string text, source = "standard input";
  if (args.size() > 1) {
    code = invalid(err, "too many arguments (expected at most one input file)");
    return false;
  }
  if (args.size() == 1) {
    source = args[0];
    std::ifstream f(args[0], std::ios::binary);
    if (!f) {
      code = invalid(err, "cannot read input file '" + args[0] + "'");
      return false;
    }
    text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  } else {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse errors, and number overflow (1e999)
    std::string what = e.what();  // "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    for (char& c : what)
      if (c == '\n') c = ' ';
    code = invalid(err, "invalid JSON in " + source + ": " + what);
    return false;
  }
  return true;
}

int emit(const nlohmann::ordered_json& j, std::ostream& out, std::ostream& err) {
  if (!ph::all_finite(j)) {
    err << "phstudio: internal error: the result holds a non-finite number; nothing written\n";
    return kInternal;
  }
  out << ph::dump_pretty(j) << "\n";
  return kOk;
}

int run_ikm(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  nlohmann::json j;
  int code = kOk;
  if (!read_input(args, in, j, err, code)) return code;
  Result<IkmProblem> problem = ikm_problem_from_json(j);
  if (!problem) return invalid(err, problem.error().message());
  Result<IkmSolution> sol = solve_ikm(*problem);
  if (!sol) return invalid(err, sol.error().message());
  return emit(ikm_solution_to_json(*sol, problem->energy), out, err);
}

const Subcommand kSubcommands[] = {
    {"ikm", "length-constrained PH quintic through two poses (inverse kinematics, thesis 3.2)",
     "usage: phstudio ikm [FILE]\n"
     "  Reads {\"base\": {\"point\": [x,y,z], \"direction\": [x,y,z]}, \"tip\": {...}, \"length\": L,\n"
     "         \"energy\": \"bending\"|\"darboux\"} (SI units) from FILE or standard input and writes\n"
     "  the energy-optimal interpolant and every branch as JSON. See docs/cli.md.\n",
     run_ikm},
};

void print_help(std::ostream& out) {
  out << "phstudio: shape control of soft continuum manipulators with PH curves\n\n"
         "usage: phstudio <command> [args]   (phstudio <command> --help for details)\n\ncommands:\n";
  for (const Subcommand& s : kSubcommands) out << "  " << s.name << "\t" << s.summary << "\n";
}

}  // namespace

int run(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  if (args.empty()) {
    print_help(err);
    return kInvalid;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help(out);
    return kOk;
  }
  for (const Subcommand& s : kSubcommands) {
    if (args[0] != s.name) continue;
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    if (!rest.empty() && (rest[0] == "--help" || rest[0] == "-h")) {
      out << s.usage;
      return kOk;
    }
    try {
      return s.run(rest, in, out, err);
    } catch (const std::exception& e) {
      err << "phstudio: internal error: " << e.what() << "\n";
      return kInternal;
    }
  }
  return invalid(err, "unknown command '" + args[0] + "' (phstudio --help lists the commands)");
}

}  // namespace ph::cli
