// The fault-kind table is the one list: the parser takes exactly its names, each with its argument rule, and
// the failsafe page names every kind.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"

namespace firmware::config {
namespace {

Scenario parse(const std::string& fault) {
  return parse_scenario(
      TomlDoc::parse("[scenario]\nduration_s = 1.0\n[[fault]]\nt_s = 0.5\n" + fault, "f.toml"));
}

TEST(FaultKinds, EveryKindParsesWithItsArgumentAndUnknownOnesAreRefused) {
  std::set<std::string> names;
  for (const FaultKindInfo& k : kFaultKinds) {
    EXPECT_TRUE(names.insert(k.name).second) << "duplicate " << k.name;
    EXPECT_EQ(&fault_kind_info(k.kind), &k);
    std::string text = std::string("kind = \"") + k.name + "\"\n";
    if (k.arg == FaultArg::kThruster) text += "thruster = 3\n";
    if (k.arg == FaultArg::kPositiveScalar) text += "value = [120.0]\n";
    if (k.arg == FaultArg::kVec3) text += "value = [0.1, 0.0, 0.0]\n";
    const Scenario s = parse(text);
    ASSERT_EQ(s.faults.size(), 1u) << k.name;
    EXPECT_EQ(s.faults[0].kind, k.kind) << k.name;
    if (k.arg != FaultArg::kNone) {  // the argument is required
      try {
        (void)parse(std::string("kind = \"") + k.name + "\"\n");
        ADD_FAILURE() << k.name << " without its argument";
      } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("f.toml"), std::string::npos) << e.what();
      }
    }
  }
  try {
    (void)parse("kind = \"sharks\"\n");
    ADD_FAILURE() << "unknown kind accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("fault[0].kind"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sharks"), std::string::npos) << e.what();
  }
}

TEST(FaultKinds, TheFailsafePageListsEveryKind) {
  std::ifstream in(std::string(ROV_SOURCE_DIR) + "/docs/failsafes.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string page = ss.str();
  for (const FaultKindInfo& k : kFaultKinds)
    EXPECT_NE(page.find(std::string("`") + k.name + "`"), std::string::npos)
        << k.name << " missing from docs/failsafes.md";
}

}  // namespace
}  // namespace firmware::config
