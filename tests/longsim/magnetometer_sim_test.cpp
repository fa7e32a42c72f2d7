// Sensors mode with the magnetometer (acceptance): a 0.5 °/s gyro z-bias appearing after the boot
// calibration keeps the heading error under 2° for ten minutes with the magnetometer and lets it grow
// without; a disturbed-field interval is rejected without a heading jump; the real drivers on the fake chips
// do the same.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "tests/support/sim_events.hpp"

namespace firmware {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

config::Scenario load(const std::string& name) {
  return config::load_scenario(std::string(ROV_SOURCE_DIR) + "/host_sim/scenarios/" + name + ".toml");
}

SimRun run(const config::Scenario& sc, SimDevices d = SimDevices::kIdeal, double duration_s = -1.0) {
  SimOptions opt;
  opt.devices = d;
  opt.duration_s = duration_s;
  return run_scenario(sc, sc.controller_files.at(0), opt);
}

/// |ψ̂ − ψ| over records with t in [from, to).
double max_heading_error(const SimRun& r, double from_s, double to_s = 1e9) {
  double worst = 0.0;
  for (const auto& rec : r.records)
    if (rec.t_s >= from_s && rec.t_s < to_s)
      worst = std::max(worst, std::abs(control::wrap_angle(rec.eta(5) - rec.eta_true(5))));
  return worst;
}

/// Largest change of the estimated heading between consecutive steps beyond what the truth did.
double max_heading_step(const SimRun& r, double from_s, double to_s) {
  double worst = 0.0;
  for (std::size_t k = 1; k < r.records.size(); ++k) {
    const auto& a = r.records[k - 1];
    const auto& b = r.records[k];
    if (b.t_s < from_s || b.t_s >= to_s) continue;
    const double d_est = control::wrap_angle(b.eta(5) - a.eta(5));
    const double d_true = control::wrap_angle(b.eta_true(5) - a.eta_true(5));
    worst = std::max(worst, std::abs(d_est - d_true));
  }
  return worst;
}

TEST(MagnetometerSim, HeadingHeldForTenMinutesWithAGyroZBias) {
  const config::Scenario sc = load("magnetometer_heading");
  const SimRun with = run(sc);
  ASSERT_NEAR(with.records.back().t_s, 600.0, 0.1);
  const double err_with = max_heading_error(with, 0.0);
  config::Scenario without_sc = sc;
  without_sc.magnetometer = false;
  const SimRun without = run(without_sc);
  const double err_without_1min = max_heading_error(without, 50.0, 60.0);
  const double err_without_end =
      std::abs(control::wrap_angle(without.records.back().eta(5) - without.records.back().eta_true(5)));
  std::printf(
      "heading error: with magnetometer max %.3f deg over 600 s (%llu samples fused, %llu rejected, gyro "
      "z bias estimate %.4f deg/s); without: %.2f deg at 60 s, %.2f deg (wrapped) at 600 s\n",
      err_with / kDeg, static_cast<unsigned long long>(with.mag_accepted),
      static_cast<unsigned long long>(with.mag_rejections), with.gyro_bias_final.z() / kDeg,
      err_without_1min / kDeg, err_without_end / kDeg);
  EXPECT_LT(err_with, 2.0 * kDeg);
  EXPECT_GT(with.mag_accepted, 20000u);
  // The estimate is the whole z bias: the sim IMU's constant one (taken by the boot calibration) plus the
  // step.
  EXPECT_NEAR(with.gyro_bias_final.z(), sc.imu_noise.gyro_bias_radps[2] + 0.5 * kDeg, 0.05 * kDeg);
  EXPECT_EQ(rov_test::first_event(with, EventCode::kHeadingLost), nullptr);
  // Without it the bias integrates: ~0.5°/s·(t − 3 s).
  EXPECT_GT(err_without_1min, 20.0 * kDeg);
  EXPECT_GT(max_heading_error(without, 0.0), 90.0 * kDeg);
  EXPECT_EQ(without.mag_accepted, 0u);
}

TEST(MagnetometerSim, DisturbedFieldIsRejectedWithoutAHeadingJump) {
  const config::Scenario sc = load("magnetometer_disturbed");
  const SimRun r = run(sc);
  const double err_during = max_heading_error(r, 60.0, 90.0);
  const double err_after = max_heading_error(r, 90.0);
  const double step = max_heading_step(r, 55.0, 120.0);
  std::printf(
      "disturbed field: %llu samples rejected; heading error during %.3f deg, after %.3f deg; largest "
      "estimate step beyond the truth %.4f deg\n",
      static_cast<unsigned long long>(r.mag_rejections), err_during / kDeg, err_after / kDeg, step / kDeg);
  EXPECT_GT(r.mag_rejections, 1400u);  // 30 s at 50 Hz, nearly all of it
  EXPECT_LT(err_during, 2.0 * kDeg);
  EXPECT_LT(err_after, 2.0 * kDeg);
  EXPECT_LT(step, 0.05 * kDeg);
  // Flagged after timeout_s (5 s) of rejections, back once the steel is gone.
  double lost_t = -1.0, back_t = -1.0;
  for (const auto& e : r.events) {
    if (e.code == EventCode::kHeadingLost && lost_t < 0) lost_t = e.t_s;
    if (e.code == EventCode::kHeadingBack && lost_t >= 0 && back_t < 0) back_t = e.t_s;
  }
  EXPECT_NEAR(lost_t, 65.0, 0.5);
  EXPECT_NEAR(back_t, 90.0, 0.5);

  // The same interval with the rejection switched off (tolerances wide open) swings the heading: the test
  // above is not passing because the disturbance is harmless.
  const std::string vehicle = (std::filesystem::temp_directory_path() / "mag_sim_wide_open.toml").string();
  {
    std::ifstream in(sc.vehicle_file);
    std::ofstream out(vehicle);
    out << in.rdbuf() << "\n[magnetometer]\nnorm_tolerance = 1.0\ninclination_tolerance_deg = 90\n";
  }
  config::Scenario open_sc = sc;
  open_sc.vehicle_file = vehicle;
  // The shipped gains file belongs to the shipped vehicle file; for this copy the controller designs at
  // start.
  const std::string controller =
      (std::filesystem::temp_directory_path() / "mag_sim_wide_open_lqi.toml").string();
  {
    std::ifstream in(sc.controller_files.at(0));
    std::ofstream out(controller);
    for (std::string line; std::getline(in, line);)
      if (!line.starts_with("gains_file")) out << line << "\n";
  }
  open_sc.controller_files = {controller};
  const SimRun open = run(open_sc);
  std::printf("without rejection: heading error during the disturbance %.2f deg\n",
              max_heading_error(open, 60.0, 90.0) / kDeg);
  EXPECT_GT(max_heading_error(open, 60.0, 90.0), 20.0 * kDeg);
}

TEST(MagnetometerSim, RealDriversOnTheFakeChips) {
  for (const char* chip : {"mmc5983ma", "ak09915"}) {
    config::Scenario sc = load("magnetometer_heading");
    sc.mag_chip = chip;
    const SimRun r = run(sc, SimDevices::kChips, 180.0);
    const double err = max_heading_error(r, 0.0);
    std::printf("--devices chips (%s): heading error max %.3f deg over 180 s, %llu fused\n", chip, err / kDeg,
                static_cast<unsigned long long>(r.mag_accepted));
    EXPECT_LT(err, 2.0 * kDeg) << chip;
    EXPECT_GT(r.mag_accepted, 5000u) << chip;
    EXPECT_EQ(r.heap_allocations_after_start, 0u) << chip;
  }
}

TEST(MagnetometerSim, RecordsRawSamplesForMagcal) {
  config::Scenario sc = load("magnetometer_disturbed");
  const std::string csv = (std::filesystem::temp_directory_path() / "mag_sim_record.csv").string();
  std::filesystem::remove(csv);
  SimOptions opt;
  opt.duration_s = 5.0;
  opt.record_mag = csv;
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), opt);
  EXPECT_EQ(r.heap_allocations_after_start, 0u);
  std::ifstream in(csv);
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header, "t_s,mx_ut,my_ut,mz_ut");
  std::size_t n = 0;
  while (std::getline(in, line)) ++n;
  EXPECT_NEAR(static_cast<double>(n), 5.0 * 50.0, 3.0);  // 50 Hz for 5 s
  const std::string summary = summary_json(r);
  EXPECT_NE(summary.find("\"magnetometer\":{\"accepted\":" + std::to_string(r.mag_accepted)),
            std::string::npos)
      << summary;

  config::Scenario none = sc;
  none.magnetometer = false;
  EXPECT_THROW((void)run_scenario(none, none.controller_files.at(0), opt), config::ConfigError);
}

}  // namespace
}  // namespace firmware
