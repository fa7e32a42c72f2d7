// firmware/util/cli.hpp, the facade over CLI11: refusals name the option and the value, --help exits 0, the
// validators refuse, a subcommand's callback runs, and the value types the programs use parse.
#include <gtest/gtest.h>

#include <cstddef>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/util/cli.hpp"

namespace firmware::cli {
namespace {

/// Parse `args` with `app`; on a ParseError what App::exit prints and returns.
struct Outcome {
  bool refused = false;
  int exit_code = -1;
  std::string out, err;
};
Outcome run(App& app, const std::vector<std::string>& args) {
  Outcome o;
  try {
    app.parse(args);
  } catch (const ParseError& e) {
    o.refused = true;
    std::ostringstream out, err;
    o.exit_code = app.exit(e, out, err);
    EXPECT_EQ(o.exit_code, e.exit_code());
    o.out = out.str();
    o.err = err.str();
  }
  return o;
}

TEST(Cli, ABadValueIsRefusedNamingTheOptionAndTheValue) {
  App app{"test"};
  int port = -1;
  app.add_option("--port", port, "a port");
  const Outcome o = run(app, {"--port", "fourteen"});
  ASSERT_TRUE(o.refused);
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.err.find("--port"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("fourteen"), std::string::npos) << o.err;
  EXPECT_EQ(o.out, "");
}

TEST(Cli, HelpExitsZeroAndListsTheOptions) {
  App app{"the test program"};
  double dt_s = 0.001;
  app.add_option("--dt", dt_s, "step (s)")->capture_default_str();
  const Outcome o = run(app, {"--help"});
  ASSERT_TRUE(o.refused);  // --help ends the parse as CLI11's CallForHelp does
  EXPECT_EQ(o.exit_code, 0);
  EXPECT_NE(o.out.find("the test program"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("--dt"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("step (s)"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("0.001"), std::string::npos) << o.out;  // the captured default
  EXPECT_EQ(o.err, "");
}

TEST(Cli, RangeRefusesAValueOutside) {
  App app{"test"};
  int prio = 0;
  double duration_s = -1.0;
  app.add_option("--prio", prio)->check(range(1, 99));
  app.add_option("--duration", duration_s)->check(range(0.01, 86400.0));
  const Outcome bad_int = run(app, {"--prio", "100"});
  ASSERT_TRUE(bad_int.refused);
  EXPECT_NE(bad_int.exit_code, 0);
  EXPECT_NE(bad_int.err.find("--prio"), std::string::npos) << bad_int.err;
  EXPECT_NE(bad_int.err.find("Value 100 not in range 1 to 99"), std::string::npos) << bad_int.err;
  const Outcome bad_double = run(app, {"--duration", "0.001"});
  ASSERT_TRUE(bad_double.refused);
  EXPECT_NE(bad_double.err.find("Value 0.001 not in range"), std::string::npos) << bad_double.err;
  const Outcome good = run(app, {"--prio", "99", "--duration", "0.01"});
  EXPECT_FALSE(good.refused) << good.err;
  EXPECT_EQ(prio, 99);
  EXPECT_DOUBLE_EQ(duration_s, 0.01);
}

TEST(Cli, ExistingFileAndDirectoryRefuseWhatIsNotThere) {
  App app{"test"};
  std::string file, dir;
  app.add_option("--vehicle", file)->check(existing_file());
  app.add_option("--root", dir)->check(existing_directory());
  const Outcome no_file = run(app, {"--vehicle", "/nonexistent/vehicle.toml"});
  ASSERT_TRUE(no_file.refused);
  EXPECT_NE(no_file.exit_code, 0);
  EXPECT_NE(no_file.err.find("--vehicle"), std::string::npos) << no_file.err;
  EXPECT_NE(no_file.err.find("/nonexistent/vehicle.toml"), std::string::npos) << no_file.err;
  const std::string a_file = std::string(ROV_SOURCE_DIR) + "/firmware/config/bluerov2_heavy.toml";
  const Outcome file_as_dir = run(app, {"--root", a_file});
  ASSERT_TRUE(file_as_dir.refused);
  EXPECT_NE(file_as_dir.err.find(a_file), std::string::npos) << file_as_dir.err;
  const Outcome good = run(app, {"--vehicle", a_file, "--root", ROV_SOURCE_DIR});
  EXPECT_FALSE(good.refused) << good.err;
  EXPECT_EQ(file, a_file);
}

TEST(Cli, ACustomValidatorsMessageComesThrough) {
  App app{"test"};
  std::string write;
  const Validator file_name([](std::string& v) { return v.empty() ? std::string("needs a file name") : ""; },
                            "FILE");
  app.add_option("--write", write, "where to write")->check(file_name);
  const Outcome o = run(app, {"--write", ""});
  ASSERT_TRUE(o.refused);
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.err.find("--write"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("needs a file name"), std::string::npos) << o.err;
  EXPECT_NE(run(app, {"--help"}).out.find("FILE"), std::string::npos);  // the description is in the help
  EXPECT_FALSE(run(app, {"--write", "gains.toml"}).refused);
  EXPECT_EQ(write, "gains.toml");
}

TEST(Cli, ASubcommandsCallbackRunsWithItsOptions) {
  App app{"test"};
  app.require_subcommand(1);
  int n = 0, runs = 0;
  App* go = app.add_subcommand("go", "run it");
  go->add_option("--n", n)->required();
  go->callback([&] { ++runs; });
  App* other = app.add_subcommand("other", "not this one");
  other->callback([&] { ADD_FAILURE() << "other's callback ran"; });
  const Outcome o = run(app, {"go", "--n", "3"});
  EXPECT_FALSE(o.refused) << o.err;
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(go->parsed());
  EXPECT_TRUE(static_cast<bool>(*go));
  EXPECT_FALSE(other->parsed());

  const Outcome none = run(app, {});  // require_subcommand(1)
  ASSERT_TRUE(none.refused);
  EXPECT_NE(none.exit_code, 0);
  const Outcome missing = run(app, {"go"});  // --n is required
  ASSERT_TRUE(missing.refused);
  EXPECT_NE(missing.err.find("--n"), std::string::npos) << missing.err;
  EXPECT_EQ(runs, 1);
}

TEST(Cli, AValidationErrorFromACallbackIsPrintedAsCli11Would) {
  App app{"test"};
  std::vector<double> to;
  App* sub = app.add_subcommand("bound", "");
  sub->add_option("--to", to)->expected(2);
  sub->callback([&] {
    if (to[1] > 1.4) throw ValidationError("--to", "pitch must be within +-1.4 rad");
  });
  const Outcome o = run(app, {"bound", "--to", "0", "1.5"});
  ASSERT_TRUE(o.refused);
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.err.find("--to: pitch must be within +-1.4 rad"), std::string::npos) << o.err;
  try {
    throw ValidationError("--u", "each command must be in [-1, 1]");
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(), "--u: each command must be in [-1, 1]");
    EXPECT_NE(e.exit_code(), 0);
  }
}

TEST(Cli, TheValueTypesInUseParse) {
  App app{"test"};
  std::size_t min_samples = 200;
  std::optional<double> weight_n, buoyancy_n;
  std::vector<double> tf_den;
  std::vector<std::string> rates, dofs;
  std::vector<int> cmds;
  bool json = false;
  app.add_option("--min-samples", min_samples);
  app.add_option("--weight-n", weight_n);
  app.add_option("--buoyancy-n", buoyancy_n);
  app.add_option("--tf-den", tf_den)->delimiter(',');
  app.add_option("--rate", rates);
  app.add_option("--dof", dofs)->delimiter(',');
  app.add_option("CMD", cmds)->allow_extra_args();
  app.add_flag("--json", json);
  const Outcome o =
      run(app, {"--min-samples", "50", "--weight-n", "112.5", "--tf-den", "1,3,3,1", "--rate", "attitude=10",
                "--rate", "heartbeat=1", "--dof", "surge,yaw", "--json", "5", "-7"});
  EXPECT_FALSE(o.refused) << o.err;
  EXPECT_EQ(min_samples, 50u);
  ASSERT_TRUE(weight_n.has_value());
  EXPECT_DOUBLE_EQ(*weight_n, 112.5);
  EXPECT_FALSE(buoyancy_n.has_value());
  EXPECT_EQ(tf_den, (std::vector<double>{1, 3, 3, 1}));
  EXPECT_EQ(rates, (std::vector<std::string>{"attitude=10", "heartbeat=1"}));
  EXPECT_EQ(dofs, (std::vector<std::string>{"surge", "yaw"}));
  EXPECT_EQ(cmds, (std::vector<int>{5, -7}));
  EXPECT_TRUE(json);
  const Outcome fraction = run(app, {"--min-samples", "2.5"});
  ASSERT_TRUE(fraction.refused);
  EXPECT_NE(fraction.err.find("--min-samples = 2.5"), std::string::npos) << fraction.err;
}

}  // namespace
}  // namespace firmware::cli
