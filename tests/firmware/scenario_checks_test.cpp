// Scenarios that cannot run are refused at load, naming the key (docs/config.md, "Scenario"): fewer than 10
// steps, arming or a fault after the end, a fault value beyond the bounds the steady keys have.
#include <gtest/gtest.h>

#include <string>

#include "firmware/configio/scenario_config.hpp"

namespace firmware::config {
namespace {

std::string scenario_refusal(const std::string& body) {
  try {
    (void)parse_scenario(TomlDoc::parse("[scenario]\n" + body, "s.toml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioChecks, ADurationOfFewerThanTenStepsIsRefused) {
  EXPECT_NE(scenario_refusal("duration_s = 0.001\n")
                .find("s.toml: scenario.duration_s = 0.001: must last at least 10"),
            std::string::npos);
  EXPECT_NE(scenario_refusal("duration_s = 0.09\nrate_hz = 100.0\n").find("scenario.duration_s"),
            std::string::npos);
  EXPECT_EQ(scenario_refusal("duration_s = 0.1\nrate_hz = 100.0\n"), "");
}

TEST(ScenarioChecks, ArmingAfterTheEndIsRefused) {
  EXPECT_NE(scenario_refusal("duration_s = 10.0\narm_at_s = 10.0\n").find("scenario.arm_at_s = 10"),
            std::string::npos);
  EXPECT_EQ(scenario_refusal("duration_s = 10.0\narm_at_s = 9.9\n"), "");
}

TEST(ScenarioChecks, AFaultAfterTheEndIsRefused) {
  const std::string m = scenario_refusal("duration_s = 10.0\n[[fault]]\nt_s = 12.0\nkind = \"leak\"\n");
  EXPECT_NE(m.find("fault[0].t_s = 12"), std::string::npos) << m;
}

TEST(ScenarioChecks, FaultValuesHaveTheBoundsOfTheSteadyKeys) {
  struct Case {
    const char* kind;
    const char* value;
    bool accepted;
  };
  for (const Case& c :
       {Case{"current_ned_mps", "[100.0, 0.0, 0.0]", false},
        Case{"current_ned_mps", "[3.0, 4.0, 0.1]", false}, Case{"current_ned_mps", "[3.0, 3.0, 0.0]", true},
        Case{"gyro_bias_radps", "[0.0, 0.0, 41.0]", false}, Case{"gyro_bias_radps", "[0.0, 0.0, 8.0]", true},
        Case{"mag_disturbance_ned_ut", "[600.0, 0.0, 0.0]", false}, Case{"buoyancy_n", "[1e9]", false},
        Case{"buoyancy_n", "[120.0]", true}}) {
    const std::string m = scenario_refusal(std::string("duration_s = 10.0\n[[fault]]\nt_s = 1.0\nkind = \"") +
                                           c.kind + "\"\nvalue = " + c.value + "\n");
    if (c.accepted) {
      EXPECT_EQ(m, "") << c.kind << " " << c.value;
    } else {
      EXPECT_NE(m.find("fault[0].value = "), std::string::npos) << c.kind << " " << c.value << ": " << m;
    }
  }
}

}  // namespace
}  // namespace firmware::config
