// rov-log: read the flight logs rov-fw and rov-sim write (--log DIR; docs/flight-log.md).
#include <iostream>
#include <string>
#include <vector>

#include "firmware/flightlog/rov_log_program.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return firmware::flightlog::rov_log(args, std::cout, std::cerr);
}
