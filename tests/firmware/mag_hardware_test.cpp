// rov-fw's magnetometer: [hardware.magnetometer] keys, and the device reported by name on a machine without
// it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/configio/hardware_config.hpp"
#include "firmware/vehicle/fw_app.hpp"

namespace firmware {
namespace {

config::HardwareConfig parse_mag_hardware(const std::string& text) {
  return config::parse_hardware_config(config::TomlDoc::parse(text, "hw.toml"));
}

TEST(MagHardwareConfig, KeysAndDefaults) {
  EXPECT_FALSE(parse_mag_hardware("[hardware]\n").magnetometer);
  const config::HardwareConfig c = parse_mag_hardware(
      "[hardware]\nrequired = [\"thrusters\", \"imu\", \"depth\", "
      "\"magnetometer\"]\n[hardware.magnetometer]\n"
      "spi_device = \"/dev/spidev1.1\"\nspi_speed_hz = 5000000\nak09915_address = 0x0D\naxis = [1, 0, 2]\n"
      "sign = [1, -1, 1]\n");
  EXPECT_TRUE(c.magnetometer);
  EXPECT_TRUE(c.is_required("magnetometer"));
  EXPECT_EQ(c.mag_spi_device, "/dev/spidev1.1");
  EXPECT_EQ(c.mag_spi_speed_hz, 5'000'000u);
  EXPECT_TRUE(c.mag_probe_i2c);
  EXPECT_EQ(c.ak.address, 0x0D);
  EXPECT_EQ(c.mmc.axes.axis[0], 1);
  EXPECT_EQ(c.ak.axes.sign[1], -1);
  for (const char* bad : {"[hardware]\n[hardware.magnetometer]\nprobe_i2c = false\n",
                          "[hardware]\n[hardware.magnetometer]\naxis = [0, 0, 2]\n",
                          "[hardware]\n[hardware.magnetometer]\nsign = [1, 0, 1]\n",
                          "[hardware]\n[hardware.magnetometer]\nak09915_address = 0x30\n",
                          "[hardware]\n[hardware.magnetometer]\nspi_hz = 1\n"}) {
    try {
      (void)parse_mag_hardware(bad);
      ADD_FAILURE() << bad;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("hw.toml: hardware.magnetometer"), std::string::npos) << e.what();
    }
  }
}

TEST(MagHardwareConfig, RovFwReportsTheMagnetometerByName) {
  const std::string hw = (std::filesystem::temp_directory_path() / "rov_fw_mag_absent.toml").string();
  std::ofstream(hw)
      << "[hardware]\n[hardware.i2c]\ndevice = \"/nonexistent/i2c-4\"\n[hardware.spi]\ndevice = "
         "\"/nonexistent/spidev1.2\"\n[hardware.gpio]\nchip = \"/nonexistent/gpiochip0\"\n"
         "[hardware.magnetometer]\nspi_device = \"/nonexistent/spidev1.1\"\n";
  vehicle::FwOptions o;
  o.hardware_file = hw;
  o.vehicle_file = std::string(ROV_SOURCE_DIR) + "/firmware/config/bluerov2_heavy.toml";
  o.controller_file = std::string(ROV_SOURCE_DIR) + "/firmware/config/lqi_default.toml";
  o.duration_s = 0.1;
  o.record_mag = (std::filesystem::temp_directory_path() / "rov_fw_mag.csv").string();
  std::ostringstream out, err;
  EXPECT_EQ(vehicle::run_fw(o, out, err), 1);  // no thrusters on this machine
  const std::string e = err.str();
  EXPECT_NE(e.find("warning: device magnetometer: missing (optional): spi /nonexistent/spidev1.1"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("i2c /nonexistent/i2c-4"), std::string::npos) << e;
}

}  // namespace
}  // namespace firmware
