// rov-design lqr / allocation run in-process: the subcommands are library code (firmware/design/cmd_*.cpp),
// so the tests parse real argument lists and read what they print.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "firmware/configio/toml_doc.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"
#include "tests/firmware/design_cli_support.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware::design {
namespace {

// Run `rov-design <args>` with stdout captured. Throws what the command throws (main() turns ConfigError into
// 2).
std::string run_lqr_cli(std::vector<std::string> args) {
  return run_design({add_allocation_command, add_lqr_command}, std::move(args));
}

bool has_key(const std::string& json, const std::string& key) {
  return json.find("\"" + key + "\":") != std::string::npos;
}

using rov_test::kRoot;

TEST(DesignCli, LqrJsonHasTheDesign) {
  const std::string out = run_lqr_cli(
      {"lqr", "--vehicle", kRoot + "/firmware/config/bluerov2_heavy.toml", "--controller",
       kRoot + "/firmware/config/lqr_report.toml", "--weight-n", "110", "--buoyancy-n", "120",
       "--no-added-mass", "--write", std::string(ROV_BINARY_DIR) + "/design_cli_test_gains.toml", "--json"});
  for (const char* k : {"A", "B", "K", "S", "open_loop_poles", "closed_loop_poles", "designs", "gains_file"})
    EXPECT_TRUE(has_key(out, k)) << k << " missing in " << out.substr(0, 200);
  // The report's K(0,0) = 0.2257 and a pole as an [re, im] pair.
  EXPECT_NE(out.find("\"K\":[[0.2256"), std::string::npos) << out.substr(0, 400);
  EXPECT_NE(out.find("\"closed_loop_poles\":[[-"), std::string::npos);
  // The gains file it wrote loads.
  EXPECT_NO_THROW((void)config::TomlDoc::load(std::string(ROV_BINARY_DIR) + "/design_cli_test_gains.toml"));
}

TEST(DesignCli, AllocationJsonHasTheFailureTable) {
  const std::string out =
      run_lqr_cli({"allocation", "--vehicle", kRoot + "/firmware/config/bluerov2_heavy.toml", "--json"});
  for (const char* k : {"T", "K", "allocation", "failures", "not_controllable", "command_sign"})
    EXPECT_TRUE(has_key(out, k)) << k;
  EXPECT_NE(out.find("\"not_controllable\":[[1,2],[1,3],[1,4],[2,3],[2,4],[3,4],[5,6]"), std::string::npos)
      << out.substr(out.find("not_controllable"));
}

TEST(DesignCli, BadInputIsAConfigErrorNamingTheOption) {
  try {
    (void)run_lqr_cli({"lqr", "--vehicle", kRoot + "/firmware/config/bluerov2_heavy.toml", "--controller",
                       kRoot + "/firmware/config/lqr_report.toml", "--weight-n", "-3"});
    FAIL() << "accepted --weight-n -3";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--weight-n"), std::string::npos) << e.what();
  }
  try {
    (void)run_lqr_cli({"lqr", "--vehicle", kRoot + "/firmware/config/bluerov2_heavy.toml", "--controller",
                       kRoot + "/firmware/config/bluerov2_heavy.toml"});
    FAIL() << "accepted a vehicle file as controller";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(": lqr = <missing>"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)run_lqr_cli({"lqr"}), cli::ParseError);  // --controller is required
}

}  // namespace
}  // namespace firmware::design
