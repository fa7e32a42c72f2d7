// One test per failsafe: the fault scenarios in host_sim/scenarios/faults/ run through rov-sim's runner; the
// injected fault must produce the documented action within its timeout (docs/failsafes.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "tests/support/sim_events.hpp"

namespace firmware {
namespace {

SimRun run_fault(const std::string& name) {
  const auto sc = config::load_scenario(std::string(ROV_SOURCE_DIR) + "/host_sim/scenarios/faults/" + name + ".toml");
  return run_scenario(sc, sc.controller_files.at(0), SimOptions{});
}

/// First record at or after t.
const LogRecord& at(const SimRun& r, double t) {
  for (const auto& rec : r.records)
    if (rec.t_s >= t - 1e-9) return rec;
  return r.records.back();
}

/// Every thruster command zero from t on.
TEST(Failsafe, LeakSurfacesLevelAndLatches) {
  const SimRun r = run_fault("leak");
  const Event* e = rov_test::first_event(r, EventCode::kLeak);
  ASSERT_NE(e, nullptr);
  EXPECT_NEAR(e->t_s, 20.0, 0.011);
  EXPECT_NE(rov_test::first_event(r, EventCode::kFailsafe), nullptr);
  EXPECT_GT(at(r, 19.9).eta_true(2), 2.8);            // was holding 3 m
  EXPECT_LT(r.records.back().eta_true(2), 0.5);       // surfaced (free surface at z = 0)
  EXPECT_LT(std::abs(r.records.back().eta_true(3)), 0.05);  // attitude level
  EXPECT_LT(std::abs(r.records.back().eta_true(4)), 0.05);
  EXPECT_EQ(r.records.back().mode, static_cast<uint8_t>(Mode::kFailsafe));  // latched
}

TEST(Failsafe, ImuDropoutGoesNeutralWithinTheTimeout) {
  const SimRun r = run_fault("imu_dropout");
  const Event* e = rov_test::first_event(r, EventCode::kImuLost);
  ASSERT_NE(e, nullptr);
  EXPECT_GE(e->t_s, 15.0);
  EXPECT_LE(e->t_s, 15.0 + 0.5 + 0.02);  // sensor_timeout_s = 0.5
  EXPECT_TRUE(rov_test::neutral_from(r, e->t_s));
}

TEST(Failsafe, ImuNanIsTreatedAsLost) {
  const SimRun r = run_fault("imu_nan");
  const Event* e = rov_test::first_event(r, EventCode::kImuLost);
  ASSERT_NE(e, nullptr);
  EXPECT_LE(e->t_s, 15.52);
  EXPECT_TRUE(rov_test::neutral_from(r, e->t_s));
  for (const auto& rec : r.records) {
    EXPECT_TRUE(rec.u.allFinite());
  }
}

TEST(Failsafe, StuckImuIsDetected) {
  const SimRun r = run_fault("imu_stuck");
  const Event* e = rov_test::first_event(r, EventCode::kImuLost);
  ASSERT_NE(e, nullptr);
  EXPECT_LE(e->t_s, 15.0 + 0.5 + 0.5 + 0.02);  // 50 identical samples (0.5 s) + timeout
  EXPECT_TRUE(rov_test::neutral_from(r, e->t_s));
}

TEST(Failsafe, DepthDropoutDropsDepthControlButKeepsTheRest) {
  const SimRun r = run_fault("depth_dropout");
  const Event* e = rov_test::first_event(r, EventCode::kDepthLost);
  ASSERT_NE(e, nullptr);
  EXPECT_LE(e->t_s, 15.52);
  EXPECT_EQ(r.records.back().mode, static_cast<uint8_t>(Mode::kArmed));  // warn: still flying
  EXPECT_LT(std::abs(r.records.back().eta_true(0) - 1.0), 0.05);        // x still held
  EXPECT_LT(std::abs(r.records.back().eta_true(3)), 0.02);               // attitude still held
}

TEST(Failsafe, DvlDropoutDisablesXyHoldOnly) {
  const SimRun r = run_fault("dvl_dropout");
  ASSERT_NE(rov_test::first_event(r, EventCode::kNoXyPositionSource), nullptr);
  EXPECT_LT(std::abs(r.records.back().eta_true(2) - 2.0), 0.02);
  EXPECT_EQ(r.records.back().mode, static_cast<uint8_t>(Mode::kArmed));
}

TEST(Failsafe, DeadThrusterIsMarkedAndTheVehicleStillHolds) {
  const SimRun r = run_fault("thruster_dead");
  const Event* e = rov_test::first_event(r, EventCode::kThrusterFailed);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->detail, 3);
  EXPECT_NEAR(e->t_s, 5.0, 0.011);
  for (const auto& rec : r.records) {
    if (rec.t_s > 5.02) {
      EXPECT_EQ(rec.u(2), 0.0) << "the failed thruster is no longer commanded";
    }
  }
  const LogRecord& end = r.records.back();
  EXPECT_LT(std::abs(end.eta_true(0) - 1.0), 0.02);
  EXPECT_LT(std::abs(end.eta_true(1) - 2.0), 0.02);
  EXPECT_LT(std::abs(end.eta_true(2) - 1.0), 0.02);
}

TEST(Failsafe, AnySingleDeadThrusterStillReachesAndHoldsAReportSetpoint) {
  for (int k = 1; k <= 8; ++k) {
    const std::string text = "[scenario]\nduration_s = 40.0\nvehicle = \"" + std::string(ROV_SOURCE_DIR) +
                             "/firmware/config/bluerov2_heavy.toml\"\ncontroller = \"" + std::string(ROV_SOURCE_DIR) +
                             "/firmware/config/lqi_default.toml\"\n[[setpoint]]\nt_s = 0.0\neta_d = [1.0, 2.0, 1.0, "
                             "0.0, 0.0, 0.0]\n[[fault]]\nt_s = 0.0\nkind = \"thruster_dead\"\nthruster = " +
                             std::to_string(k) + "\n";
    const std::string path = (std::filesystem::temp_directory_path() / ("dead_" + std::to_string(k) + ".toml")).string();
    std::ofstream(path) << text;
    const auto sc = config::load_scenario(path);
    const SimRun r = run_scenario(sc, sc.controller_files[0], SimOptions{});
    const LogRecord& end = r.records.back();
    const double pos_err = (end.eta_true.head<3>() - end.eta_d.head<3>()).norm();
    const double ang_err = end.eta_true.tail<3>().cwiseAbs().maxCoeff();
    EXPECT_LT(pos_err, 0.02) << "thruster " << k << " dead";
    EXPECT_LT(ang_err, 0.02) << "thruster " << k << " dead";
  }
}

TEST(Failsafe, LinkLossHoldsThenSurfaces) {
  const SimRun r = run_fault("link_loss");
  const Event* lost = rov_test::first_event(r, EventCode::kLinkLost);
  const Event* surf = rov_test::first_event(r, EventCode::kLinkSurface);
  ASSERT_NE(lost, nullptr);
  ASSERT_NE(surf, nullptr);
  EXPECT_NEAR(lost->t_s, 13.0, 0.02);  // heartbeat stopped at 10 s, timeout 3 s
  EXPECT_NEAR(surf->t_s, 23.0, 0.02);  // then 10 s of hold
  EXPECT_GT(at(r, 22.9).eta_true(2), 2.9);  // held its depth while waiting for the pilot
  EXPECT_LT(r.records.back().eta_true(2), 0.3);  // surfaced; never "armed with no pilot" at depth
}

TEST(Failsafe, DepthLimitSurfaces) {
  const SimRun r = run_fault("depth_limit");
  const Event* e = rov_test::first_event(r, EventCode::kDepthLimit);
  ASSERT_NE(e, nullptr);
  for (const auto& rec : r.records) {
    EXPECT_LT(rec.eta_true(2), 11.0);
  }
  EXPECT_LT(r.records.back().eta_true(2), 0.5);
}

TEST(Failsafe, CrashDisarms) {
  const SimRun r = run_fault("crash");
  const Event* e = rov_test::first_event(r, EventCode::kCrash);
  ASSERT_NE(e, nullptr);
  EXPECT_TRUE(rov_test::neutral_from(r, e->t_s));
  EXPECT_EQ(r.records.back().mode, static_cast<uint8_t>(Mode::kFailsafe));
}

TEST(Failsafe, BadFailsafeActionIsRefusedNamingTheKey) {
  const std::string path = (std::filesystem::temp_directory_path() / "bad_failsafe.toml").string();
  std::ofstream(path) << "[scenario]\nduration_s = 5\n[failsafe]\nleak = \"panic\"\n";
  try {
    (void)config::load_scenario(path);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("failsafe.leak"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("panic"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace firmware

namespace firmware {
namespace {

// The T200 vehicle on its pack: the monitor's charge used reaches the low level (warn: an event, the vehicle
// keeps holding), then the critical level (surface): the vehicle comes up level and stays in failsafe.
TEST(Failsafe, LowBatteryWarnsThenCriticalBatterySurfaces) {
  const SimRun r = run_fault("battery_low");
  const Event* low = rov_test::first_event(r, EventCode::kBatteryLow);
  const Event* crit = rov_test::first_event(r, EventCode::kBatteryCritical);
  ASSERT_NE(low, nullptr);
  ASSERT_NE(crit, nullptr);
  EXPECT_LT(low->t_s, crit->t_s);
  EXPECT_EQ(low->value, static_cast<double>(static_cast<int>(FailsafeAction::kWarn)));
  EXPECT_EQ(crit->value, static_cast<double>(static_cast<int>(FailsafeAction::kSurface)));
  std::printf("[ figure ] battery low at %.2f s, critical at %.2f s\n", low->t_s, crit->t_s);
  EXPECT_EQ(at(r, low->t_s + 1.0).mode, static_cast<uint8_t>(Mode::kArmed));  // warn only
  EXPECT_GT(at(r, crit->t_s - 0.1).eta_true(2), 2.8);                         // was holding 3 m
  EXPECT_LT(r.records.back().eta_true(2), 0.5);                               // surfaced
  EXPECT_LT(std::abs(r.records.back().eta_true(3)), 0.05);
  EXPECT_LT(std::abs(r.records.back().eta_true(4)), 0.05);
  EXPECT_EQ(r.records.back().mode, static_cast<uint8_t>(Mode::kFailsafe));
}

}  // namespace
}  // namespace firmware
