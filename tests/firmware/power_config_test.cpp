// Thruster type, [battery], [hardware.power_sense] and the battery [failsafe] keys: accepted as documented
// (docs/thrusters-and-power.md) and refused with the file, the key and the value when inconsistent.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "firmware/configio/failsafe_config.hpp"
#include "firmware/configio/hardware_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "tests/support/source_tree.hpp"
#include "tests/support/text_regex.hpp"

namespace firmware::config {
namespace {

using rov_test::kRoot;

std::string read_power_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string t200_text() {
  return read_power_text(kRoot + "/firmware/config/bluerov2_heavy_t200.toml");
}

/// The ConfigError's message of parsing `text` as a vehicle file, or "" when it parses.
std::string vehicle_error(const std::string& text) {
  try {
    (void)parse_vehicle(TomlDoc::parse(text, "v.toml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PowerConfig, TheT200VehicleFileLoads) {
  const control::VehicleParams v = load_vehicle(kRoot + "/firmware/config/bluerov2_heavy_t200.toml");
  EXPECT_EQ(v.thruster_type, thrusters::ThrusterType::kT200);
  for (const auto& t : v.thrusters) EXPECT_DOUBLE_EQ(t.max_thrust_n, thrusters::t200_reference_thrust_n());
  ASSERT_TRUE(v.has_battery);
  EXPECT_EQ(v.battery.cells_series, 4);
  EXPECT_EQ(v.battery.capacity_mah, 18000.0);
  const control::VehicleParams lin = load_vehicle(kRoot + "/firmware/config/bluerov2_heavy.toml");
  EXPECT_EQ(lin.thruster_type, thrusters::ThrusterType::kLinear);
  EXPECT_FALSE(lin.has_battery);
}

TEST(PowerConfig, InconsistentVehicleFilesAreRefusedNamingTheKey) {
  // A second thrust figure on a T200 vehicle.
  std::string e = vehicle_error(
      rov_test::regex_replace(t200_text(), "(\ndirection = [^\n]*\n)", "$1max_thrust_n = 40.0\n", true));
  EXPECT_NE(e.find("v.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("thruster[0].max_thrust_n"), std::string::npos) << e;
  EXPECT_NE(e.find("40"), std::string::npos) << e;
  // An unknown thruster type.
  e = vehicle_error(
      rov_test::regex_replace(t200_text(), "thruster_type = \"t200\"", "thruster_type = \"t300\""));
  EXPECT_NE(e.find("vehicle.thruster_type"), std::string::npos) << e;
  EXPECT_NE(e.find("t300"), std::string::npos) << e;
  // A 5S pack is above the T200's 20 V when full.
  e = vehicle_error(rov_test::regex_replace(t200_text(), "cells = 4", "cells = 5"));
  EXPECT_NE(e.find("battery.cells"), std::string::npos) << e;
  EXPECT_NE(e.find("20 V"), std::string::npos) << e;
  // Capacity must be positive; unknown keys are refused.
  e = vehicle_error(rov_test::regex_replace(t200_text(), "capacity_mah = 18000.0", "capacity_mah = -1"));
  EXPECT_NE(e.find("battery.capacity_mah"), std::string::npos) << e;
  e = vehicle_error(rov_test::regex_replace(t200_text(), "cells = 4", "cells = 4\ncapacty_mah = 1"));
  EXPECT_NE(e.find("capacty_mah"), std::string::npos) << e;
}

HardwareConfig hardware(const std::string& extra) {
  return parse_hardware_config(TomlDoc::parse("[hardware]\nname = \"t\"\n" + extra, "hw.toml"));
}

TEST(PowerConfig, PowerSenseKeysAndTheVehicleTheyNeed) {
  const HardwareConfig hw =
      hardware("[hardware.power_sense]\naddress = 0x49\nvoltage_channel = 0\ncurrent_channel = 1\n");
  EXPECT_TRUE(hw.power_sense);
  EXPECT_EQ(hw.power.address, 0x49);
  EXPECT_EQ(hw.power.volts_per_volt, 11.0);
  EXPECT_EQ(hw.power.amps_per_volt, 37.8788);
  try {
    (void)hardware("[hardware.power_sense]\nvoltage_channel = 1\ncurrent_channel = 1\n");
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hardware.power_sense.current_channel"), std::string::npos)
        << e.what();
  }
  // A power sense with no [battery] in the vehicle file.
  HardwareConfig h = hw;
  const control::VehicleParams lin = load_vehicle(kRoot + "/firmware/config/bluerov2_heavy.toml");
  try {
    apply_vehicle(h, lin, "lin.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("hw.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("hardware.power_sense"), std::string::npos) << m;
    EXPECT_NE(m.find("lin.toml"), std::string::npos) << m;
  }
}

TEST(PowerConfig, AT200VehicleSetsTheOutputStageCurveAndNeedsReversibleFullRangeEscs) {
  const control::VehicleParams v = load_vehicle(kRoot + "/firmware/config/bluerov2_heavy_t200.toml");
  HardwareConfig hw = hardware("");
  apply_vehicle(hw, v, "v.toml");
  EXPECT_EQ(hw.esc.thrust_curve, thrusters::ThrusterType::kT200);
  EXPECT_EQ(hw.dronecan.thrust_curve, thrusters::ThrusterType::kT200);
  EXPECT_DOUBLE_EQ(hw.esc.reference_thrust_n, thrusters::t200_reference_thrust_n());
  EXPECT_DOUBLE_EQ(hw.esc.initial_supply_v, 14.8);
  HardwareConfig narrow = hardware("[hardware.esc]\nmax_us = 1800\n");
  EXPECT_THROW(apply_vehicle(narrow, v, "v.toml"), ConfigError);
}

TEST(PowerConfig, BatteryFailsafeKeys) {
  FailsafeConfig f;
  parse_failsafe(
      TomlDoc::parse("[failsafe]\nbattery_low = \"hold\"\nbattery_low_v = 14.4\nbattery_critical_v = 13.6\n"
                     "battery_low_mah = 3600\nbattery_critical_mah = 1800\nbattery_low_timer_s = 5\n",
                     "s.toml"),
      "failsafe", f);
  EXPECT_EQ(f.battery_low, FailsafeAction::kHold);
  EXPECT_EQ(f.battery_critical, FailsafeAction::kSurface);
  EXPECT_EQ(f.battery_low_v, 14.4);
  EXPECT_EQ(f.battery_critical_mah, 1800.0);
  EXPECT_EQ(f.battery_low_timer_s, 5.0);
  FailsafeConfig g;
  try {
    parse_failsafe(TomlDoc::parse("[failsafe]\nbattery_low_v = 13.0\nbattery_critical_v = 13.5\n", "s.toml"),
                   "failsafe", g);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("failsafe.battery_critical_v"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace firmware::config
