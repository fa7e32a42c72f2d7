#pragma once
// Runs rov-design subcommands in-process (they are library code, firmware/design/cmd_*.cpp) with stdout
// captured, for the CLI tests of tests/firmware/.
#include <initializer_list>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"

namespace firmware::design {

/// `rov-design <args>` with only `commands` registered. Throws what the command throws (main() turns
/// ConfigError into exit status 2, cli::ParseError into cli::App::exit's message and status 2).
inline std::string run_design(std::initializer_list<void (*)(cli::App&)> commands,
                              const std::vector<std::string>& args) {
  cli::App app{"rov-design"};
  app.require_subcommand(1);
  for (auto add : commands) add(app);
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
