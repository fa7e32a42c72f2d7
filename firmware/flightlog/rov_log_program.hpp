#pragma once
/// rov-log's entry point alone, for its main (rov_log.hpp declares the rest of rov_log.cpp).
#include <iosfwd>
#include <string>
#include <vector>

namespace firmware::flightlog {

/// The program: args without the program name. Exit status 0; 1 a write or plot failure; 2 bad input (usage,
/// unreadable or corrupt log, unknown record or field).
[[nodiscard]] int rov_log(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace firmware::flightlog
