// rov-fw's application layer on a machine without the vehicle's hardware: exit statuses, devices reported by
// name, --check-rt output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/vehicle/fw_app.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware::vehicle {
namespace {

using rov_test::src;

std::string write_hw(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

// Devices that cannot exist: the test must not depend on the machine it runs on. No [hardware.rt]: the test
// process must not switch itself to SCHED_FIFO.
const char* kAbsentHw =
    "[hardware]\nrequired = [\"thrusters\", \"imu\", \"depth\"]\n[hardware.i2c]\ndevice = "
    "\"/nonexistent/i2c-4\"\n"
    "[hardware.spi]\ndevice = \"/nonexistent/spidev1.2\"\n[hardware.gpio]\nchip = "
    "\"/nonexistent/gpiochip0\"\n";

FwOptions options(const std::string& hw) {
  FwOptions o;
  o.hardware_file = hw;
  o.vehicle_file = src("firmware/config/bluerov2_heavy.toml");
  o.controller_file = src("firmware/config/lqi_default.toml");
  o.duration_s = 0.1;
  return o;
}

TEST(RovFw, MissingDevicesAreReportedByNameAndThereIsNoRunWithoutThrusters) {
  std::ostringstream out, err;
  FwOptions o = options(write_hw("rov_fw_absent.toml", kAbsentHw));
  o.arm = true;
  EXPECT_EQ(run_fw(o, out, err), 1);
  const std::string e = err.str();
  EXPECT_NE(e.find("device thrusters: MISSING (required): pwm: i2c /nonexistent/i2c-4"), std::string::npos)
      << e;
  EXPECT_NE(e.find("device imu: MISSING (required): spi /nonexistent/spidev1.2"), std::string::npos) << e;
  EXPECT_NE(e.find("device depth: MISSING (required)"), std::string::npos) << e;
  EXPECT_NE(e.find("warning: device leak: missing (optional): /nonexistent/gpiochip0 line 27"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("warning: device dvl: missing (optional): not configured"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot run without thrusters"), std::string::npos) << e;
  EXPECT_NE(out.str().find("real-time settings:"), std::string::npos) << out.str();
}

TEST(RovFw, BadInputIsStatus2) {
  std::ostringstream out, err;
  EXPECT_EQ(run_fw(options(write_hw("rov_fw_bad.toml", "[hardware.esc]\nmax_us = 1400\n")), out, err), 2);
  EXPECT_NE(err.str().find("hardware.esc.max_us = 1400"), std::string::npos) << err.str();
  FwOptions o = options(write_hw("rov_fw_absent.toml", kAbsentHw));
  o.vehicle_file.clear();
  std::ostringstream err2;
  EXPECT_EQ(run_fw(o, out, err2), 2);
  EXPECT_NE(err2.str().find("--vehicle"), std::string::npos);
  o = options(write_hw("rov_fw_absent.toml", kAbsentHw));
  o.controller_file = "/nonexistent/c.toml";
  EXPECT_EQ(run_fw(o, out, err2), 2);
  o = options(write_hw("rov_fw_absent.toml", kAbsentHw));
  o.rate_hz = 0.0;
  EXPECT_EQ(run_fw(o, out, err2), 2);
}

TEST(RovFw, CheckRtPrintsTheReportAndAJitterHistogram) {
  const std::string hw = write_hw("rov_fw_rt.toml", "[hardware]\n[hardware.rt]\nprefault_stack_kb = 64\n");
  const std::string text = check_rt(hw, 100.0, 0.3, false);
  EXPECT_NE(text.find("stack prefault 64 KiB"), std::string::npos) << text;
  EXPECT_NE(text.find("scheduler alone at 100 Hz for 0.3 s: 30 steps"), std::string::npos) << text;
  EXPECT_NE(text.find("release jitter us:"), std::string::npos) << text;
  const std::string js = check_rt(hw, 100.0, 0.3, true);
  for (const char* key :
       {"\"rt\":", "\"jitter_us\":", "\"histogram\":", "\"deadline_misses\":", "\"steps\":30"})
    EXPECT_NE(js.find(key), std::string::npos) << key << " in " << js;
  std::ostringstream out, err;
  FwOptions o;
  o.hardware_file = hw;
  o.check_rt = true;
  o.check_rt_s = 0.1;
  EXPECT_EQ(run_fw(o, out, err), 0) << err.str();  // no --vehicle/--controller needed
}

}  // namespace
}  // namespace firmware::vehicle
