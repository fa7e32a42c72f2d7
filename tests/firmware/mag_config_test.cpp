// Scenario [sensors] magnetometer keys and fault kinds: accepted values reach the Scenario, bad ones are
// refused with the file, the key and the rule.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "firmware/configio/mag_config.hpp"
#include "firmware/configio/scenario_config.hpp"

namespace firmware::config {
namespace {

std::string scenario_text(const std::string& sensors, const std::string& faults = "") {
  return "[scenario]\nvehicle = \"" + std::string(ROV_SOURCE_DIR) +
         "/firmware/config/bluerov2_heavy.toml\"\nestimator = \"sensors\"\n[sensors]\n" + sensors + "\n" +
         faults;
}

Scenario parse_mag_scenario(const std::string& text) {
  return parse_scenario(TomlDoc::parse(text, "mag.toml"));
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_mag_scenario(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(MagScenarioConfig, KeysReachTheScenario) {
  const Scenario s = parse_mag_scenario(scenario_text(
      "magnetometer = true\nmag_chip = \"ak09915\"\nmag_field_ut = 48\nmag_inclination_deg = -30\n"
      "mag_declination_deg = 12\nmag_hard_iron_ut = [10, -20, 5]\n"
      "mag_soft_iron = [[1.05, 0.02, 0], [0.02, 0.97, 0], [0, 0, 1.0]]\nmag_noise_std_ut = 0.5\nmag_rate_hz "
      "= 20\n",
      "[[fault]]\nt_s = 5\nkind = \"mag_disturbance_ned_ut\"\nvalue = [1, 2, 3]\n"
      "[[fault]]\nt_s = 6\nkind = \"gyro_bias_radps\"\nvalue = [0, 0, 0.01]\n"
      "[[fault]]\nt_s = 7\nkind = \"mag_dropout\"\n"));
  EXPECT_TRUE(s.magnetometer);
  EXPECT_EQ(s.mag_chip, "ak09915");
  EXPECT_DOUBLE_EQ(s.mag_field.strength_ut, 48.0);
  EXPECT_DOUBLE_EQ(s.mag_field.inclination_deg, -30.0);
  EXPECT_DOUBLE_EQ(s.mag_field.declination_deg, 12.0);
  EXPECT_DOUBLE_EQ(s.mag_field.hard_iron_ut(1), -20.0);
  EXPECT_DOUBLE_EQ(s.mag_field.soft_iron(0, 1), 0.02);
  EXPECT_DOUBLE_EQ(s.mag_field.rate_hz, 20.0);
  ASSERT_EQ(s.faults.size(), 3u);
  EXPECT_EQ(s.faults[0].value.size(), 3u);
  EXPECT_FALSE(
      parse_mag_scenario(scenario_text("")).magnetometer);  // off by default: existing scenarios unchanged
}

TEST(MagScenarioConfig, BadValuesNameFileKeyAndRule) {
  const std::string chip = error_of(scenario_text("mag_chip = \"hmc5883\""));
  EXPECT_NE(chip.find("mag.toml: sensors.mag_chip = 'hmc5883': must be"), std::string::npos) << chip;
  const std::string field = error_of(scenario_text("mag_field_ut = 500"));
  EXPECT_NE(field.find("sensors.mag_field_ut = 500"), std::string::npos) << field;
  const std::string soft = error_of(scenario_text("mag_soft_iron = [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]"));
  EXPECT_NE(soft.find("sensors.mag_soft_iron"), std::string::npos) << soft;
  EXPECT_NE(soft.find("symmetric"), std::string::npos) << soft;
  const std::string typo = error_of(scenario_text("mag_feld_ut = 50"));
  EXPECT_NE(typo.find("mag_feld_ut"), std::string::npos) << typo;
  const std::string fault =
      error_of(scenario_text("", "[[fault]]\nt_s = 1\nkind = \"gyro_bias_radps\"\nvalue = [1]\n"));
  EXPECT_NE(fault.find("fault[0].value"), std::string::npos) << fault;
}

TEST(MagVehicleConfig, DefaultsWithoutATableAndRangesWithOne) {
  const VehicleMagnetometer none = parse_vehicle_magnetometer(TomlDoc::parse("[vehicle]\n", "v.toml"));
  EXPECT_FALSE(none.present);
  EXPECT_TRUE(none.fusion.calibration.soft_iron.isIdentity());
  const VehicleMagnetometer m = parse_vehicle_magnetometer(TomlDoc::parse(
      "[magnetometer]\ndeclination_deg = -3\nfield_ut = 49\ninclination_deg = 64\nkp_heading = 0.2\n",
      "v.toml"));
  EXPECT_TRUE(m.present);
  EXPECT_NEAR(m.fusion.expected_norm_ut, 49.0, 1e-12);
  EXPECT_NEAR(m.fusion.kp_heading, 0.2, 1e-12);
  try {
    (void)parse_vehicle_magnetometer(TomlDoc::parse("[magnetometer]\nfield_ut = 3\n", "v.toml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("v.toml: magnetometer.field_ut = 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace firmware::config
