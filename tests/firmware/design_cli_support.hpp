#pragma once
// Runs rov-design subcommands in-process (they are library code, firmware/design/cmd_*.cpp) with stdout captured,
// for the CLI tests of tests/firmware/.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <initializer_list>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/design/commands.hpp"

namespace firmware::design {

/// `rov-design <args>` with only `commands` registered. Throws what the command throws (main() turns ConfigError
/// into exit status 2).
inline std::string run_design(std::initializer_list<void (*)(CLI::App&)> commands, std::vector<std::string> args) {
  CLI::App app{"rov-design"};
  app.require_subcommand(1);
  for (auto add : commands) add(app);
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  std::ostringstream out;
  std::streambuf* old = std::cout.rdbuf(out.rdbuf());
  try {
    app.parse(args);
  } catch (...) {
    std::cout.rdbuf(old);
    throw;
  }
  std::cout.rdbuf(old);
  return out.str();
}

}  // namespace firmware::design
