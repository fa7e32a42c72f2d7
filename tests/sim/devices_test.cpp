// rov-sim --devices: the real drivers on the register-level fakes (chips) and the DroneCAN ESC driver over an
// in-memory CAN segment (can) reach the same report set-point as the ideal sim devices, within noise.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "firmware/app/device_backends.hpp"
#include "firmware/app/metrics.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "host_sim/sim_devices.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::src;

config::Scenario scenario(const std::string& controller, const std::string& eta_d,
                          const std::string& extra = "") {
  const std::string text =
      "[scenario]\nduration_s = 60.0\nvehicle = \"" + src("firmware/config/bluerov2_heavy.toml") +
      "\"\ncontroller = \"" + src("firmware/config/" + controller) +
      "\"\nestimator = \"sensors\"\nseed = 3\n" +
      (extra.find("[sensors]") == std::string::npos ? extra + "\n[sensors]\nmagnetometer = true\n"
                                                    : extra + "magnetometer = true\n") +
      "[[setpoint]]\nt_s = 0.0\neta_d = " + eta_d + "\n";
  const std::string path = (std::filesystem::temp_directory_path() / ("devices_test_" + controller)).string();
  std::ofstream(path) << text;
  return config::load_scenario(path);
}

config::Scenario lqr_report_scenario() {
  return scenario("lqr_report.toml", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]");
}

/// Mean of the truth pose over the last `window_s`.
control::Vec6 final_mean(const SimRun& r, double window_s) {
  const double t_end = r.records.back().t_s;
  control::Vec6 sum = control::Vec6::Zero();
  int n = 0;
  for (const auto& rec : r.records) {
    if (rec.t_s < t_end - window_s) continue;
    sum += rec.eta_true;
    ++n;
  }
  return sum / n;
}

SimRun run_with(const config::Scenario& sc, SimDevices d) {
  SimOptions opt;
  opt.devices = d;
  return run_scenario(sc, sc.controller_files[0], opt);
}

/// "Within noise", per DoF: 0.02 m in position, 0.03 rad in roll/pitch, 0.05 rad in yaw. Yaw has no absolute
/// reference in sensors mode (no magnetometer): the heading random-walks from the residual gyro bias left by
/// the 2 s calibration. Measured with LQI at this set-point over seeds 1–6: final ψ spread ±0.013 rad (ideal)
/// and ±0.021 rad (chips: the 16.4 LSB/°/s quantisation adds to the bias estimate's error).
double tolerance(int dof) {
  return dof < 3 ? 0.02 : (dof < 5 ? 0.03 : 0.05);
}

/// Runs ideal, chips and can; the truth pose over the last 2 s must be within tolerance() of the set-point
/// for the DoFs in [first_dof, 6), and chips/can within tolerance() of ideal.
void expect_same_setpoint(const config::Scenario& sc, const control::Vec6& target, int first_dof,
                          const char* what) {
  const SimRun ideal = run_with(sc, SimDevices::kIdeal);
  const SimRun chips = run_with(sc, SimDevices::kChips);
  const SimRun can = run_with(sc, SimDevices::kCan);
  const control::Vec6 mi = final_mean(ideal, 2.0), mc = final_mean(chips, 2.0), mn = final_mean(can, 2.0);
  for (int d = first_dof; d < 6; ++d) {
    const double tol = tolerance(d);
    std::printf("[ figure ] %s dof %d target %+.4f  ideal %+.5f  chips %+.5f  can %+.5f\n", what, d,
                target(d), mi(d), mc(d), mn(d));
    EXPECT_LT(std::abs(mi(d) - target(d)), tol) << what << " ideal dof " << d;
    EXPECT_LT(std::abs(mc(d) - target(d)), tol) << what << " chips dof " << d;
    EXPECT_LT(std::abs(mn(d) - target(d)), tol) << what << " can dof " << d;
    EXPECT_LT(std::abs(mc(d) - mi(d)), tol) << what << " chips vs ideal dof " << d;
    EXPECT_LT(std::abs(mn(d) - mi(d)), tol) << what << " can vs ideal dof " << d;
  }
  for (const SimRun* r : {&ideal, &chips, &can}) {
    EXPECT_EQ(r->heap_allocations_after_start, 0u) << what;
    EXPECT_EQ(r->deadline_misses, 0u) << what;
    bool armed = false, failsafe = false;
    for (const auto& rec : r->records) {
      armed = armed || rec.mode == static_cast<uint8_t>(Mode::kArmed);
      failsafe = failsafe || rec.mode == static_cast<uint8_t>(Mode::kFailsafe);
    }
    EXPECT_TRUE(armed) << what;
    EXPECT_FALSE(failsafe) << what;
  }
  // The backends really are different paths (noise draws, quantisation, bus timing): not bit-identical.
  EXPECT_NE(ideal.records[3000].eta_true, chips.records[3000].eta_true) << what;
  EXPECT_NE(ideal.records[3000].eta_true, can.records[3000].eta_true) << what;
  std::printf("[ figure ] %s 60 s wall time: ideal %.3f s, chips %.3f s, can %.3f s\n", what,
              ideal.wall_time_s, chips.wall_time_s, can.wall_time_s);
}

// LQI (integral action) at the report's LQR set-point, sensors mode with DVL dead reckoning: every DoF.
TEST(SimDevices, LqiReachesTheReportSetpointWithIdealChipsAndCanDevices) {
  expect_same_setpoint(scenario("lqi_default.toml", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]"),
                       control::Vec6(1.0, 2.0, 1.0, 0.0, 0.0, 0.0), 0, "lqi sensors");
}

// The report's model-based PID set-point, sensors mode without DVL: x/y cannot be dead-reckoned (the loop
// logs it, see loop_sim_test); depth and attitude are held.
TEST(SimDevices, ModelBasedPidHoldsDepthAndAttitudeWithIdealChipsAndCanDevices) {
  expect_same_setpoint(
      scenario("pid_model_based.toml", "[1.0, 1.0, 2.0, 0.0, 0.0, 0.0]", "[sensors]\ndvl = false\n"),
      control::Vec6(1.0, 1.0, 2.0, 0.0, 0.0, 0.0), 2, "pid_model_based sensors, no dvl");
}

struct DevicesRig {
  control::VehicleParams v = config::load_vehicle(src("firmware/config/bluerov2_heavy.toml"));
  config::Scenario sc = lqr_report_scenario();
  host_sim::World world{v, host_sim::EnvironmentParams{}, 0.001};
  host_sim::SimClock clock{world, false};
};

TEST(SimDevices, ChipsBackendCarriesCommandsThroughThePca9685) {
  DevicesRig rig;
  DeviceBackend b(SimDevices::kChips, rig.sc, rig.world, rig.clock, rig.v);
  ASSERT_NE(b.chips(), nullptr);
  EXPECT_EQ(b.can_esc(), nullptr);
  LoopDevices dev;
  b.wire(dev);
  ASSERT_NE(dev.thrusters, nullptr);
  ASSERT_EQ(dev.thrusters->arm(), hal::Status::kOk);
  const std::array<double, 8> u{0.5, -0.5, 0.25, -0.25, 1.0, -1.0, 0.1, 0.0};
  ASSERT_EQ(dev.thrusters->write(u), hal::Status::kOk);
  const control::ThrusterCommands wire = b.chips()->commands();
  for (int i = 0; i < 8; ++i)
    EXPECT_NEAR(wire(i), u[static_cast<std::size_t>(i)], 0.01) << i;  // 12-bit ticks
  dev.thrusters->disarm();
  EXPECT_EQ(b.chips()->commands(), control::ThrusterCommands::Zero());
  // The sensors read through the drivers: at rest, level, the IMU reads about −g on body z.
  hal::ImuSample s;
  hal::Status st = hal::Status::kNotReady;
  for (int k = 0; k < 5 && st != hal::Status::kOk; ++k) st = dev.imu->read(s);
  ASSERT_EQ(st, hal::Status::kOk);
  EXPECT_NEAR(s.accel_mps2[2], -9.81, 0.2);
  // The scenario's leak fault drives the probe's GPIO line.
  rig.world.faults().leak = true;
  bool leak = false;
  for (int k = 0; k < 20; ++k) {
    rig.world.advance_to(rig.world.now_ns() + 10'000'000);
    (void)dev.leak->read(leak);
  }
  EXPECT_TRUE(leak);
}

TEST(SimDevices, CanBackendCarriesCommandsOverDroneCan) {
  DevicesRig rig;
  DeviceBackend b(SimDevices::kCan, rig.sc, rig.world, rig.clock, rig.v);
  ASSERT_NE(b.can_esc(), nullptr);
  LoopDevices dev;
  b.wire(dev);
  ASSERT_EQ(dev.thrusters->arm(), hal::Status::kOk);
  const std::array<double, 8> u{0.5, -0.5, 0.25, -0.25, 1.0, -1.0, 0.1, 0.0};
  for (int k = 0; k < 3; ++k) {
    rig.world.advance_to(rig.world.now_ns() + 10'000'000);
    ASSERT_EQ(dev.thrusters->write(u), hal::Status::kOk);
  }
  for (int i = 0; i < 8; ++i)
    EXPECT_NEAR(b.can_node()->commands()(i), u[static_cast<std::size_t>(i)], 1.0 / 8191) << i;
  EXPECT_GE(b.can_node()->commands_received(), 3u);
  EXPECT_GT(b.can_esc()->counters().rx_status, 0u);  // the node's Status came back to the driver
  EXPECT_EQ(dev.thrusters->failed_mask(), 0);
  dev.thrusters->disarm();
  EXPECT_EQ(b.can_node()->commands(), control::ThrusterCommands::Zero());
}

TEST(SimDevices, BadDevicesValueIsRefused) {
  EXPECT_EQ(parse_sim_devices("chips"), SimDevices::kChips);
  EXPECT_THROW((void)parse_sim_devices("real"), config::ConfigError);
  try {
    (void)parse_sim_devices("chip");
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--devices = \"chip\""), std::string::npos) << e.what();
  }
  // The executable, when built: exit status 2 and the message.
  const std::string exe = std::string(ROV_BINARY_DIR) + "/bin/rov-sim";
  if (!std::filesystem::exists(exe)) GTEST_SKIP() << exe << " not built";
#ifdef ROV_UNDER_EMULATION
  GTEST_SKIP() << "under emulation: std::system cannot start the target's rov-sim (no binfmt for qemu)";
#endif
  const std::string cmd =
      exe + " --scenario " + src("host_sim/scenarios/report_lqr.toml") +
      " --out /tmp/devices_test_out --no-plots -q --devices bogus 2>/tmp/devices_test_err.txt";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::ifstream in("/tmp/devices_test_err.txt");
  const std::string msg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("--devices = \"bogus\""), std::string::npos) << msg;
}

}  // namespace
}  // namespace firmware
