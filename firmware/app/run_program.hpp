#pragma once
/// Runs a helper program (the plot scripts) from an argument vector: no shell, so a path with quotes, spaces or
/// `$(…)` in it is one argument and nothing else.
#include <string>
#include <vector>

namespace firmware {

/// argv[0] is the program's path (not searched in PATH). Returns its exit status, 128+signal when a signal
/// ended it, or -1 when it could not be started (errno names why).
[[nodiscard]] int run_program(const std::vector<std::string>& argv);

}  // namespace firmware
