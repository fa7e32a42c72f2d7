// rov-design magcal in-process: a recording with known hard/soft iron is fitted and written into a copy of
// the vehicle file (and read back by the loader the firmware uses); poor recordings and bad input are refused
// with messages naming the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "control/model/kinematics.hpp"
#include "firmware/configio/mag_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/commands.hpp"
#include "tests/firmware/design_cli_support.hpp"

namespace firmware::design {
namespace {

namespace fs = std::filesystem;

std::string run_magcal(std::vector<std::string> args) {
  return run_design({add_magcal_command}, std::move(args));
}

const control::Vec3 kHard(-31.0, 14.0, 52.0);
const control::Mat3 kSoft =
    (control::Mat3() << 0.94, -0.06, 0.02, -0.06, 1.07, 0.03, 0.02, 0.03, 1.01).finished();

std::string write_csv(const std::string& name, bool yaw_only, std::size_t n = 2000) {
  const std::string path = (fs::temp_directory_path() / name).string();
  std::ofstream o(path);
  o << "t_s,mx_ut,my_ut,mz_ut\n";
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double pi = std::numbers::pi;
  const control::Vec3 e = 47.0 * control::Vec3(std::cos(1.1), 0.0, std::sin(1.1));
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = yaw_only ? 0.0 : pi * u(rng), theta = yaw_only ? 0.0 : 0.5 * pi * u(rng);
    const control::Vec3 raw = kSoft * (control::rotation_zyx(phi, theta, pi * u(rng)).transpose() * e) +
                              kHard + 0.2 * control::Vec3(n01(rng), n01(rng), n01(rng));
    o << 0.02 * i << "," << raw(0) << "," << raw(1) << "," << raw(2) << "\n";
  }
  return path;
}

std::string vehicle_copy(const std::string& name) {
  const std::string path = (fs::temp_directory_path() / name).string();
  fs::copy_file(std::string(ROV_SOURCE_DIR) + "/firmware/config/bluerov2_heavy.toml", path,
                fs::copy_options::overwrite_existing);
  return path;
}

TEST(MagcalCli, FitsAndWritesTheVehicleFile) {
  const std::string csv = write_csv("magcal_good.csv", false);
  const std::string vehicle = vehicle_copy("magcal_vehicle.toml");
  const std::string out = run_magcal(
      {"magcal", "--samples", csv, "--vehicle", vehicle, "--field-ut", "47", "--declination-deg", "4.5"});
  EXPECT_NE(out.find("written to"), std::string::npos) << out;
  const config::VehicleMagnetometer m = config::load_vehicle_magnetometer(vehicle);
  ASSERT_TRUE(m.present);
  EXPECT_LT((m.fusion.calibration.hard_iron_ut - kHard).norm() / kHard.norm(), 0.01);
  const control::Mat3 s_true = kSoft.inverse();
  EXPECT_LT((m.fusion.calibration.soft_iron - s_true).norm() / s_true.norm(), 0.02);
  EXPECT_NEAR(m.fusion.declination_rad, 4.5 * std::numbers::pi / 180.0, 1e-6);
  EXPECT_NEAR(m.fusion.expected_norm_ut, 47.0, 1e-3);
  // The rest of the vehicle is untouched and still loads; running again replaces the table, not appends.
  EXPECT_NO_THROW((void)config::load_vehicle(vehicle));
  const std::string again = run_magcal({"magcal", "--samples", csv, "--vehicle", vehicle, "--json"});
  EXPECT_NE(again.find("\"written\":true"), std::string::npos) << again;
  std::ifstream in(vehicle);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_EQ(text.find("[magnetometer]"), text.rfind("[magnetometer]"));
  EXPECT_NEAR(config::load_vehicle_magnetometer(vehicle).fusion.declination_rad,
              4.5 * std::numbers::pi / 180.0,
              1e-6);  // kept from the file
}

TEST(MagcalCli, RefusesYawOnlyRecordingAndWritesNothing) {
  const std::string csv = write_csv("magcal_yaw.csv", true);
  const std::string vehicle = vehicle_copy("magcal_vehicle_yaw.toml");
  try {
    (void)run_magcal({"magcal", "--samples", csv, "--vehicle", vehicle});
    FAIL() << "accepted a yaw-only recording";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("magcal_yaw.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("refused"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(config::load_vehicle_magnetometer(vehicle).present);
}

TEST(MagcalCli, BadInputNamesTheFileLineAndRule) {
  const std::string path = (fs::temp_directory_path() / "magcal_bad.csv").string();
  std::ofstream(path) << "t_s,mx_ut,my_ut,mz_ut\n0,1,2,3\n0.1,abc,2,3\n";
  try {
    (void)run_magcal({"magcal", "--samples", path, "--dry-run"});
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("magcal_bad.csv: line 3"), std::string::npos) << e.what();
  }
  const std::string csv = write_csv("magcal_good2.csv", false, 300);
  EXPECT_THROW((void)run_magcal({"magcal", "--samples", csv, "--dry-run", "--field-ut", "500"}),
               config::ConfigError);
  EXPECT_THROW((void)run_magcal({"magcal", "--samples", csv}), config::ConfigError);  // nowhere to write
  // A vehicle file with a broken [magnetometer] table is refused by the loader with file, key and rule.
  const std::string vehicle = vehicle_copy("magcal_vehicle_bad.toml");
  std::ofstream(vehicle, std::ios::app)
      << "\n[magnetometer]\nsoft_iron = [[1, 0, 0], [0, -1, 0], [0, 0, 1]]\n";
  try {
    (void)config::load_vehicle_magnetometer(vehicle);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("magnetometer.soft_iron"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace firmware::design
