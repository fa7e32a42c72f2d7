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

}  // namespace
