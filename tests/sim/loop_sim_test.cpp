// Host-in-the-loop integration: the firmware loop (scheduler, estimator, controllers, allocation) against the
// nonlinear plant, through rov-sim's runner.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "firmware/app/metrics.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "tests/support/sim_events.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::src;

config::Scenario scenario_from(const std::string& text, const std::string& name) {
  const std::string path = (std::filesystem::temp_directory_path() / (name + ".toml")).string();
  std::ofstream(path) << text;
  return config::load_scenario(path);
}

std::string scenario_text(const std::string& controller, const std::string& estimator,
                          const std::string& eta_d, double duration_s, const std::string& extra = "") {
  return "[scenario]\nduration_s = " + std::to_string(duration_s) + "\nvehicle = \"" +
         src("firmware/config/bluerov2_heavy.toml") + "\"\ncontroller = \"" +
         src("firmware/config/" + controller) + "\"\nestimator = \"" + estimator + "\"\nseed = 3\n" + extra +
         // Sensors mode as on the vehicle: with its magnetometer, the inertial navigation filter drives.
         (estimator == "sensors" && extra.find("[sensors]") == std::string::npos
              ? "\n[sensors]\nmagnetometer = true\n"
              : "") +
         "\n[[setpoint]]\nt_s = 0.0\neta_d = " + eta_d + "\n";
}

const std::string kCrashWarn = "[failsafe]\ncrash = \"warn\"\n";

struct Final {
  std::array<DofMetrics, 6> m;
  SimRun run;
};

Final run(const std::string& controller, const std::string& estimator, const std::string& eta_d,
          double duration_s, const std::string& extra = "") {
  const auto sc = scenario_from(
      scenario_text(controller, estimator, eta_d, duration_s, extra),
      "loop_sim_" + estimator + "_" + std::to_string(std::hash<std::string>{}(controller + eta_d + extra)));
  Final f{{}, run_scenario(sc, sc.controller_files[0], SimOptions{})};
  f.m = dof_metrics(f.run.records);
  return f;
}

/// Mean over the last `window_s` of the truth error against the final set-point (noise averages out).
double mean_abs_error(const SimRun& r, int dof, double window_s) {
  const double t_end = r.records.back().t_s;
  double sum = 0;
  int n = 0;
  for (const auto& rec : r.records) {
    if (rec.t_s < t_end - window_s) continue;
    double e = rec.eta_d(dof) - rec.eta_true(dof);
    if (dof >= 3) e = control::wrap_angle(e);
    sum += e;
    ++n;
  }
  return std::abs(sum / n);
}

void expect_reached(const Final& f, double pos_tol_m, double ang_tol_rad, const std::string& what) {
  for (int d = 0; d < 6; ++d) {
    const double tol = d < 3 ? pos_tol_m : ang_tol_rad;
    EXPECT_LT(mean_abs_error(f.run, d, 2.0), tol)
        << what << " dof " << d << " final " << f.m[d].final << " target " << f.m[d].target;
  }
  EXPECT_EQ(f.run.heap_allocations_after_start, 0u) << what;
  EXPECT_EQ(f.run.deadline_misses, 0u) << what;
}

TEST(LoopSim, PidLinearReachesTheReportSetpointTruth) {
  // The report's gains settle slowly (ζ small in sway): 120 s.
  expect_reached(run("pid_linear.toml", "truth", "[3.0, 4.0, 1.0, 1.57, 0.0, 0.0]", 120.0), 0.02, 0.02,
                 "pid_linear truth");
}

TEST(LoopSim, PidModelBasedReachesTheReportSetpointTruth) {
  // The report's law tips the vehicle 48° for > 2 s on this step (see report_pid_model_based.toml): crash →
  // warn.
  expect_reached(run("pid_model_based.toml", "truth", "[1.0, 1.0, 2.0, 0.0, 0.0, 0.0]", 60.0, kCrashWarn),
                 0.02, 0.02, "pid_model_based truth");
}

TEST(LoopSim, LqrReachesTheReportSetpointTruth) {
  expect_reached(run("lqr_report.toml", "truth", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]", 60.0), 0.02, 0.02,
                 "lqr truth");
}

TEST(LoopSim, LqiReachesTheReportSetpointTruth) {
  expect_reached(run("lqi_default.toml", "truth", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]", 40.0), 0.02, 0.02,
                 "lqi truth");
}

TEST(LoopSim, EveryControllerReachesTheSetpointInSensorsModeWithNoise) {
  struct Case {
    const char* controller;
    const char* eta_d;
    double duration_s;
  };
  for (const Case& c : {Case{"lqr_report.toml", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]", 60.0},
                        Case{"lqi_default.toml", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]", 40.0},
                        Case{"pid_linear.toml", "[3.0, 4.0, 1.0, 0.0, 0.0, 0.0]", 120.0}}) {
    const Final f = run(c.controller, "sensors", c.eta_d, c.duration_s);
    expect_reached(f, 0.02, 0.02, std::string("sensors ") + c.controller);
    EXPECT_NE(rov_test::first_event(f.run, EventCode::kCalibrated), nullptr) << c.controller;
  }
}

// The report's linear-PID set-point rolls the vehicle 90°: a DVL then has no bottom lock (its beams point
// sideways), so in sensors mode x/y cannot be dead-reckoned. Depth and attitude are still reached; x/y hold
// is disabled and logged (physics wins over the report, which assumes full state feedback).
TEST(LoopSim, ReportRollSetpointInSensorsModeHoldsDepthAndAttitudeButNotXy) {
  // No magnetometer (its heading is refused beyond 69° of tilt): yaw is the gyro's throughout, and the
  // simulated gyro's bias walks (2e-5 rad/s/√s): measured 0.057 rad of heading after the 120 s, the rest
  // within 0.02.
  const Final f =
      run("pid_linear.toml", "sensors", "[3.0, 4.0, 1.0, 1.57, 0.0, 0.0]", 120.0, "[sensors]\ndvl = true\n");
  for (int d = 2; d < 6; ++d) EXPECT_LT(mean_abs_error(f.run, d, 2.0), d < 5 ? 0.02 : 0.1) << "dof " << d;
  EXPECT_NE(rov_test::first_event(f.run, EventCode::kNoXyPositionSource), nullptr);
  EXPECT_EQ(f.run.heap_allocations_after_start, 0u);
}

// The model-based PID with the report's gains answers the report's 2 m step with a 48° pitch transient
// (measured: θ = −0.83 rad at t = 0.78 s, truth mode). A DVL loses bottom lock at that tilt, so in sensors
// mode dead reckoning pauses and x/y end off; depth and attitude are still reached. Recorded as a finding,
// not hidden.
TEST(LoopSim, ModelBasedPidReportStepInSensorsModeLosesDvlLockButHoldsDepthAndAttitude) {
  const Final f = run("pid_model_based.toml", "sensors", "[1.0, 1.0, 2.0, 0.0, 0.0, 0.0]", 60.0, kCrashWarn);
  for (int d = 2; d < 6; ++d) EXPECT_LT(mean_abs_error(f.run, d, 2.0), 0.02) << "dof " << d;
  EXPECT_NE(rov_test::first_event(f.run, EventCode::kNoXyPositionSource), nullptr);
  EXPECT_EQ(f.run.heap_allocations_after_start, 0u);
}

TEST(LoopSim, LqiHoldsAgainstCurrentWherePlainLqrShowsItsOffset) {
  const std::string current = "[environment]\ncurrent_ned_mps = [0.25, 0.25, 0.0]\n";
  const Final lqi = run("lqi_default.toml", "truth", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]", 60.0, current);
  const Final lqr = run("lqr_report.toml", "truth", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]", 60.0, current);
  for (int d = 0; d < 3; ++d) EXPECT_LT(mean_abs_error(lqi.run, d, 2.0), 0.005) << "LQI dof " << d;
  // Plain LQR: a proportional hold, so the current drag leaves a position offset of decimetres.
  const double lqr_off = std::hypot(mean_abs_error(lqr.run, 0, 2.0), mean_abs_error(lqr.run, 1, 2.0));
  EXPECT_GT(lqr_off, 0.1);
}

TEST(LoopSim, TruthBuoyancyErrorIsRemovedByLqiOnly) {
  const std::string heavy = "[truth]\nbuoyancy_n = 110.0\n";  // 2.8 N heavier than the controller believes
  const Final lqi = run("lqi_default.toml", "truth", "[0.0, 0.0, 2.0, 0.0, 0.0, 0.0]", 40.0, heavy);
  EXPECT_LT(mean_abs_error(lqi.run, 2, 2.0), 0.005);
}

TEST(LoopSim, RealtimeRunIsPacedToTheWallClockAndReportsJitter) {
  const auto sc = scenario_from(
      scenario_text("lqr_report.toml", "truth", "[1.0, 2.0, 1.0, 0.0, 0.0, 0.0]", 3.0), "loop_sim_realtime");
  SimOptions opt;
  opt.realtime = true;
  const SimRun r = run_scenario(sc, sc.controller_files[0], opt);
  std::printf(
      "[ figure ] --realtime 3 s: wall %.3f s, release jitter median %.1f us, p99 %.1f us, max %.1f us, "
      "deadline misses %llu\n",
      r.wall_time_s, r.jitter.quantile_us(0.5), r.jitter.quantile_us(0.99), r.jitter.max_us(),
      static_cast<unsigned long long>(r.deadline_misses));
  EXPECT_GT(r.wall_time_s, 2.95);  // paced: cannot finish early
  EXPECT_LT(r.wall_time_s, 4.0);
  EXPECT_EQ(r.jitter.count(), 300u);
  EXPECT_GE(r.jitter.min_us(), 0.0);  // never released before its deadline
  const std::string js = summary_json(r);
  EXPECT_NE(js.find("\"jitter_us\""), std::string::npos);
  EXPECT_NE(js.find("\"realtime\":true"), std::string::npos);
}

TEST(LoopSim, NoXyControlWithoutAPositionSourceAndItIsLogged) {
  const Final f = run("lqi_default.toml", "sensors", "[2.0, 2.0, 1.0, 0.0, 0.0, 0.0]", 20.0,
                      "[sensors]\ndvl = false\nmagnetometer = true\n");
  EXPECT_NE(rov_test::first_event(f.run, EventCode::kNoXyPositionSource), nullptr);
  // It did not chase x/y blindly (dead reckoning impossible), but it did hold depth.
  EXPECT_LT(std::abs(f.run.records.back().eta_true(0)), 0.5);
  EXPECT_LT(mean_abs_error(f.run, 2, 2.0), 0.05);
}

TEST(LoopSim, BadScenarioIsRefusedNamingTheKey) {
  const std::string bad = scenario_text("lqr_report.toml", "truth", "[1.0, 2.0]", 10.0);
  try {
    (void)scenario_from(bad, "bad_scenario_len");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("setpoint[0].eta_d"), std::string::npos) << e.what();
  }
  try {
    (void)scenario_from(scenario_text("lqr_report.toml", "kalman", "[1, 2, 1, 0, 0, 0]", 10.0),
                        "bad_scenario_est");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.estimator"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("kalman"), std::string::npos) << e.what();
  }
  try {
    (void)scenario_from("[scenario]\nduration_s = -1\n", "bad_scenario_dur");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.duration_s"), std::string::npos) << e.what();
  }
  try {
    (void)scenario_from("[scenario]\nduraton_s = 5\n", "bad_scenario_typo");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.duraton_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace firmware
