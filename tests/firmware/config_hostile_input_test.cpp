// Regression tests for hostile-input findings in the loaders (tests/fuzz, docs/fuzzing.md): each input here
// once escaped a loader as something other than a ConfigError naming the file and key.
#include <gtest/gtest.h>

#include <string>

#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"

namespace {

using firmware::config::ConfigError;
using firmware::config::parse_scenario;
using firmware::config::resolve_path;
using firmware::config::TomlDoc;

// A path component longer than NAME_MAX makes stat() fail with ENAMETOOLONG; the throwing
// std::filesystem::exists turned that into a std::filesystem_error instead of "file not found" for the key.
TEST(ConfigHostileInput, OverlongScenarioPathIsAConfigErrorNamingTheKey) {
  const std::string name(300, 'a');
  for (const char* key : {"vehicle", "controller"}) {
    const std::string toml = std::string("[scenario]\n") + key + " = \"" + name + ".toml\"\n";
    try {
      (void)parse_scenario(TomlDoc::parse(toml, "long.toml"));
      FAIL() << key << ": accepted";
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("long.toml: scenario."), std::string::npos) << msg;
      EXPECT_NE(msg.find(key), std::string::npos) << msg;
      EXPECT_NE(msg.find("file not found"), std::string::npos) << msg;
    }
  }
  EXPECT_EQ(resolve_path(name, "host_sim/scenarios/x.toml"), name);  // unresolved, no throw
}

// toml++'s formatter estimated an array's width with static_cast<size_t>(log10(|x|)): undefined for |x| <
// 0.1, so an error message quoting an array of small numbers (e.g. a damping vector) was UB. Arrays and
// tables are written by TomlDoc itself now, on one line.
TEST(ConfigHostileInput, ErrorQuotingAnArrayOfSmallNumbersIsWellDefined) {
  const TomlDoc doc = TomlDoc::parse(
      "a = [0.01, -0.002, 1e-300, 0.5]\nt = { x = [0.0625], y = \"s\" }\ne = []\n", "small.toml");
  EXPECT_EQ(doc.value_text("a"), "[ 0.01, -0.002, 1e-300, 0.5 ]");
  EXPECT_EQ(doc.value_text("t"), "{ x = [ 0.0625 ], y = 's' }");
  EXPECT_EQ(doc.value_text("e"), "[]");
  try {
    doc.fail("a", "must be positive");
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "small.toml: a = [ 0.01, -0.002, 1e-300, 0.5 ]: must be positive");
  }
}

}  // namespace
