// [hardware] loader: the example files load with the documented values; every bad case is refused with a
// ConfigError that names the key (and the file).
#include <gtest/gtest.h>

#include <string>

#include "firmware/configio/hardware_config.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware::config {
namespace {

using rov_test::src;

TEST(HardwareConfig, NavigatorExampleLoads) {
  const HardwareConfig c = load_hardware_config(src("firmware/config/hardware_navigator.toml"));
  EXPECT_EQ(c.i2c_device, "/dev/i2c-4");
  EXPECT_EQ(c.spi_device, "/dev/spidev1.2");
  EXPECT_EQ(c.spi_speed_hz, 1'000'000u);
  EXPECT_EQ(c.gpio_chip, "/dev/gpiochip0");
  EXPECT_EQ(c.leak_line, 27u);
  EXPECT_TRUE(c.leak.active_high);
  EXPECT_EQ(c.backend, ThrusterBackend::kPwm);
  EXPECT_EQ(c.pca9685.address, 0x40);
  EXPECT_TRUE(c.pca9685.external_clock);
  EXPECT_DOUBLE_EQ(c.pca9685.oscillator_hz, 24.576e6);
  EXPECT_DOUBLE_EQ(c.pca9685.pwm_hz, 400.0);
  EXPECT_EQ(drivers::pca9685_prescale(c.pca9685.oscillator_hz, c.pca9685.pwm_hz), 14);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(c.esc.channels[static_cast<std::size_t>(i)].pwm_channel, i);
    EXPECT_FALSE(c.esc.channels[static_cast<std::size_t>(i)].reversed);
  }
  EXPECT_EQ(c.ms5837.address, 0x76);
  EXPECT_EQ(c.ms5837.osr, drivers::Ms5837Osr::k4096);
  ASSERT_TRUE(c.dvl_host.has_value());
  EXPECT_EQ(*c.dvl_host, "192.168.2.95");
  EXPECT_EQ(c.dvl_port, 16171);
  EXPECT_TRUE(c.is_required("imu"));
  EXPECT_TRUE(c.is_required("leak"));
  EXPECT_FALSE(c.is_required("dvl"));
  EXPECT_EQ(c.rt.fifo_priority, 80);
  EXPECT_TRUE(c.rt.lock_memory);
  EXPECT_EQ(c.rt.cpu, 3);
  EXPECT_EQ(c.rt.prefault_stack_bytes, 256u * 1024u);
}

TEST(HardwareConfig, DroneCanExampleLoads) {
  const HardwareConfig c = load_hardware_config(src("firmware/config/hardware_dronecan.toml"));
  EXPECT_EQ(c.backend, ThrusterBackend::kDroneCan);
  EXPECT_EQ(c.can_iface, "can0");
  EXPECT_EQ(c.dronecan.node_id, 10);
  EXPECT_EQ(c.dronecan.status_timeout_ns, 500'000'000);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(c.dronecan.esc_index[i], i);
  EXPECT_FALSE(c.dronecan.allocator.enabled) << "the node-ID allocation server is off unless asked for";
  const HardwareConfig a = parse_hardware_config(
      TomlDoc::parse("[hardware]\n[hardware.dronecan]\nnode_id_allocation = [100, 125]\n", "mem.toml"));
  EXPECT_TRUE(a.dronecan.allocator.enabled);
  EXPECT_EQ(a.dronecan.allocator.first_node_id, 100);
  EXPECT_EQ(a.dronecan.allocator.last_node_id, 125);
}

TEST(HardwareConfig, InternalOscillatorAndDefaults) {
  const HardwareConfig c = parse_hardware_config(
      TomlDoc::parse("[hardware]\n[hardware.pca9685]\noscillator = \"internal\"\npwm_hz = 50\n", "mem.toml"));
  EXPECT_FALSE(c.pca9685.external_clock);
  EXPECT_DOUBLE_EQ(c.pca9685.oscillator_hz, 25.0e6);
  EXPECT_FALSE(c.dvl_host.has_value());
  EXPECT_EQ(c.required, (std::vector<std::string>{"thrusters", "imu", "depth"}));
  EXPECT_EQ(c.rt.fifo_priority, 0);
}

struct Bad {
  const char* toml;
  const char* key;
};

TEST(HardwareConfig, EveryBadCaseNamesTheKey) {
  const Bad cases[] = {
      {"[other]\n", "other"},
      {"x = 1\n", "x"},
      {"[vehicle]\n", "vehicle"},
      {"[hardware]\nnmae = \"x\"\n", "hardware.nmae"},
      {"[hardware]\nrequired = [\"imu\", \"sonar\"]\n", "hardware.required"},
      {"[hardware]\nrequired = [\"imu\", \"imu\", \"thrusters\"]\n", "hardware.required"},
      {"[hardware]\nrequired = [\"imu\"]\n", "hardware.required"},
      {"[hardware]\nrequired = \"imu\"\n", "hardware.required"},
      {"[hardware.i2c]\ndevice = \"\"\n", "hardware.i2c.device"},
      {"[hardware.i2c]\ndevice = 4\n", "hardware.i2c.device"},
      {"[hardware.i2c]\nretries = 99\n", "hardware.i2c.retries"},
      {"[hardware.i2c]\nbaud = 1\n", "hardware.i2c.baud"},
      {"[hardware.spi]\nmode = 1\n", "hardware.spi.mode"},
      {"[hardware.spi]\nmode = 4\n", "hardware.spi.mode"},
      {"[hardware.spi]\nspeed_hz = 50000000\n", "hardware.spi.speed_hz"},
      {"[hardware.spi]\nspeed_hz = 1.5e6\n", "hardware.spi.speed_hz"},
      {"[hardware.gpio]\nchip = \"\"\n", "hardware.gpio.chip"},
      {"[hardware.leak]\nline = -1\n", "hardware.leak.line"},
      {"[hardware.leak]\nactive_high = 1\n", "hardware.leak.active_high"},
      {"[hardware.leak]\ndebounce_ms = 20000\n", "hardware.leak.debounce_ms"},
      {"[hardware.thrusters]\nbackend = \"can\"\n", "hardware.thrusters.backend"},
      {"[hardware.pca9685]\naddress = 0x80\n", "hardware.pca9685.address"},
      {"[hardware.pca9685]\noscillator = \"crystal\"\n", "hardware.pca9685.oscillator"},
      {"[hardware.pca9685]\noscillator = \"internal\"\noscillator_hz = 24576000\n",
       "hardware.pca9685.oscillator_hz"},
      {"[hardware.pca9685]\noscillator_hz = 0\n", "hardware.pca9685.oscillator_hz"},
      {"[hardware.pca9685]\npwm_hz = 2000\n", "hardware.pca9685.pwm_hz"},
      {"[hardware.pca9685]\noutput_enable_line = \"26\"\n", "hardware.pca9685.output_enable_line"},
      {"[hardware.esc]\nchannels = [0, 1, 2, 3, 4, 5, 6]\n", "hardware.esc.channels"},
      {"[hardware.esc]\nchannels = [0, 1, 2, 3, 4, 5, 6, 6]\n", "hardware.esc.channels"},
      {"[hardware.esc]\nchannels = [0, 1, 2, 3, 4, 5, 6, 16]\n", "hardware.esc.channels"},
      {"[hardware.esc]\nmin_us = 1600\n", "hardware.esc.neutral_us"},
      {"[hardware.esc]\nmax_us = 1400\n", "hardware.esc.max_us"},
      {"[hardware.esc]\nmax_us = 2400\n[hardware.pca9685]\npwm_hz = 500\n", "hardware.esc.max_us"},
      {"[hardware.esc]\ndeadband_us = 400\n", "hardware.esc.deadband_us"},
      {"[hardware.esc]\nslew_us_per_s = -1\n", "hardware.esc.slew_us_per_s"},
      {"[hardware.esc]\nreversed = [true]\n", "hardware.esc.reversed"},
      {"[hardware.dronecan]\niface = \"a_very_long_interface_name\"\n", "hardware.dronecan.iface"},
      {"[hardware.dronecan]\nnode_id = 0\n", "hardware.dronecan.node_id"},
      {"[hardware.dronecan]\nnode_id = 128\n", "hardware.dronecan.node_id"},
      {"[hardware.dronecan]\nesc_index = [0, 1, 2, 3, 4, 5, 6, 0]\n", "hardware.dronecan.esc_index"},
      {"[hardware.dronecan]\nesc_index = [0, 1, 2, 3, 4, 5, 6, 20]\n", "hardware.dronecan.esc_index"},
      {"[hardware.dronecan]\none_way = [false]\n", "hardware.dronecan.one_way"},
      {"[hardware.dronecan]\none_way = [0, 0, 0, 0, 0, 0, 0, 0]\n", "hardware.dronecan.one_way"},
      {"[hardware.dronecan]\nstatus_timeout_ms = 1\n", "hardware.dronecan.status_timeout_ms"},
      {"[hardware.dronecan]\nnode_id_allocation = [120, 110]\n", "hardware.dronecan.node_id_allocation"},
      {"[hardware.dronecan]\nnode_id_allocation = [0, 110]\n", "hardware.dronecan.node_id_allocation"},
      {"[hardware.dronecan]\nnode_id_allocation = [5, 20]\n", "hardware.dronecan.node_id_allocation"},
      {"[hardware.dronecan]\nnode_id_allocation = [100]\n", "hardware.dronecan.node_id_allocation"},
      {"[hardware.ms5837]\nosr = 300\n", "hardware.ms5837.osr"},
      {"[hardware.ms5837]\naddress = 256\n", "hardware.ms5837.address"},
      {"[hardware.imu]\naxis = [0, 0, 2]\n", "hardware.imu.axis"},
      {"[hardware.imu]\nsign = [1, 0, -1]\n", "hardware.imu.sign"},
      {"[hardware.imu]\nsign = [2, 1, -1]\n", "hardware.imu.sign"},
      {"[hardware.dvl]\naddress = \"dvl.local:16171\"\n", "hardware.dvl.address"},
      {"[hardware.dvl]\naddress = \"192.168.2.95:99999\"\n", "hardware.dvl.address"},
      {"[hardware.dvl]\naddress = \"192.168.2.95:\"\n", "hardware.dvl.address"},
      {"[hardware.dvl]\nport = 16171\n", "hardware.dvl.port"},
      {"[hardware.dvl]\n", "hardware.dvl.address"},
      {"[hardware.rt]\nfifo_priority = 100\n", "hardware.rt.fifo_priority"},
      {"[hardware.rt]\ncpu = -2\n", "hardware.rt.cpu"},
      {"[hardware.rt]\nlock_memory = \"yes\"\n", "hardware.rt.lock_memory"},
      {"[hardware.rt]\nprefault_stack_kb = 100000\n", "hardware.rt.prefault_stack_kb"},
  };
  for (const Bad& b : cases) {
    // Tables named after [hardware.x] imply [hardware]; the loader must still find the bad key.
    try {
      (void)parse_hardware_config(TomlDoc::parse(b.toml, "bad_hw.toml"));
      ADD_FAILURE() << "accepted:\n" << b.toml;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad_hw.toml: "), std::string::npos) << msg;
      EXPECT_NE(msg.find(std::string(b.key) + " = "), std::string::npos)
          << "expected key " << b.key << " in: " << msg;
    }
  }
}

TEST(HardwareConfig, MissingFileAndSyntaxErrorAreConfigErrors) {
  EXPECT_THROW((void)load_hardware_config("/nonexistent/hw.toml"), ConfigError);
  EXPECT_THROW((void)parse_hardware_config(TomlDoc::parse("[hardware\n", "syntax.toml")), ConfigError);
}

}  // namespace
}  // namespace firmware::config
