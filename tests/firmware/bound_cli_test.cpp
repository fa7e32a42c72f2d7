// rov-design bound, in-process: JSON keys and values, and refusals of bad input (main() exits 2 on these).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"
#include "tests/firmware/design_cli_support.hpp"

namespace firmware::design {
namespace {

std::string run_bound(std::vector<std::string> args) {
  return run_design({add_bound_command}, std::move(args));
}

double number_after(const std::string& s, const std::string& key) {
  const auto p = s.find("\"" + key + "\":");
  if (p == std::string::npos) return std::nan("");
  return std::stod(s.substr(p + key.size() + 3));
}

const std::string kBoundVehicle = std::string(ROV_SOURCE_DIR) + "/firmware/config/bluerov2_heavy.toml";

TEST(BoundCli, JsonHasTheBoundPerAxisAndForces) {
  const std::string out = run_bound({"bound", "--vehicle", kBoundVehicle, "--from", "0", "0", "0", "0", "0",
                                     "0", "--to", "1", "2", "1", "0", "0", "0", "--json"});
  for (const char* k : {"bound_s", "per_axis", "max_force", "brake_force", "mass", "limiting_axis"})
    EXPECT_NE(out.find(std::string("\"") + k + "\":"), std::string::npos) << k << " in " << out;
  const double b = number_after(out, "bound_s");
  // The 2 m sway move limits it: about 1.5 s on this vehicle, certainly between 1 and 2 s.
  EXPECT_GT(b, 1.0);
  EXPECT_LT(b, 2.0);
  EXPECT_NE(out.find("\"limiting_axis\":\"y\""), std::string::npos) << out;
}

TEST(BoundCli, TextNamesTheLimitingAxis) {
  const std::string out =
      run_bound({"bound", "--vehicle", kBoundVehicle, "--to", "0", "0", "1", "0", "0", "0"});
  EXPECT_NE(out.find("bound "), std::string::npos);
  EXPECT_NE(out.find("(axis z)"), std::string::npos) << out;
}

TEST(BoundCli, RefusesBadInput) {
  EXPECT_THROW(run_bound({"bound", "--vehicle", kBoundVehicle, "--to", "1", "2"}), cli::ParseError);
  EXPECT_THROW(run_bound({"bound", "--vehicle", kBoundVehicle, "--to", "nan", "0", "0", "0", "0", "0"}),
               cli::ParseError);
  EXPECT_THROW(run_bound({"bound", "--vehicle", kBoundVehicle, "--to", "0", "0", "0", "0", "1.5", "0"}),
               cli::ParseError);
  EXPECT_THROW(run_bound({"bound", "--vehicle", "/nonexistent.toml", "--to", "1", "0", "0", "0", "0", "0"}),
               cli::ParseError);
  EXPECT_THROW(run_bound({"bound", "--vehicle", kBoundVehicle}), cli::ParseError);  // --to is required
}

}  // namespace
}  // namespace firmware::design
