#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "control/model/model.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "tests/support/text_regex.hpp"

namespace firmware::config {
namespace {

std::string read_default() {
  std::ifstream in(std::string(ROV_SOURCE_DIR) + "/firmware/config/bluerov2_heavy.toml");
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(VehicleConfig, DefaultFileEqualsBuiltInDefaults) {
  const auto p = load_vehicle(std::string(ROV_SOURCE_DIR) + "/firmware/config/bluerov2_heavy.toml");
  const auto d = control::bluerov2_heavy_defaults();
  EXPECT_EQ(p.mass_kg, d.mass_kg);
  EXPECT_EQ(p.weight_n, d.weight_n);
  EXPECT_EQ(p.buoyancy_n, d.buoyancy_n);
  EXPECT_EQ(p.added_mass, d.added_mass);
  EXPECT_EQ(p.linear_damping, d.linear_damping);
  EXPECT_EQ(p.quadratic_damping, d.quadratic_damping);
  EXPECT_EQ(p.cg_m, d.cg_m);
  EXPECT_LT((control::thruster_matrix(p) - control::thruster_matrix(d)).norm(), 1e-12);
}

// Replace the first match of `pattern` in the default file and expect a refusal that names `key`.
void expect_vehicle_refused(const std::string& pattern, const std::string& replacement,
                            const std::string& key, const std::string& value_fragment = "") {
  const std::string text = rov_test::regex_replace(read_default(), pattern, replacement, true);
  ASSERT_NE(text, read_default()) << "pattern did not match: " << pattern;
  try {
    (void)parse_vehicle(TomlDoc::parse(text, "bad_vehicle.toml"));
    FAIL() << "accepted a bad config (" << pattern << " -> " << replacement << ")";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_vehicle.toml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
    if (!value_fragment.empty()) {
      EXPECT_NE(msg.find(value_fragment), std::string::npos) << msg;
    }
  }
}

TEST(VehicleConfig, RefusesMissingKey) {
  expect_vehicle_refused(R"(mass_kg = 11.5\n)", "", "vehicle.mass_kg", "<missing>");
}
TEST(VehicleConfig, RefusesMistypedKey) {
  expect_vehicle_refused(R"(mass_kg = )", "mas_kg = ", "vehicle.mas_kg");
}
TEST(VehicleConfig, RefusesWrongType) {
  expect_vehicle_refused(R"(mass_kg = 11.5)", R"(mass_kg = "heavy")", "vehicle.mass_kg", "heavy");
}
TEST(VehicleConfig, RefusesWrongArrayLength) {
  expect_vehicle_refused(R"(inertia_kgm2 = \[0.16, 0.16, 0.16\])", "inertia_kgm2 = [0.16, 0.16]",
                         "vehicle.inertia_kgm2", "3 elements");
}
TEST(VehicleConfig, RefusesNonFinite) {
  expect_vehicle_refused(R"(weight_n = 112.8)", "weight_n = nan", "vehicle.weight_n");
}
TEST(VehicleConfig, RefusesInfinite) {
  expect_vehicle_refused(R"(buoyancy_n = 114.8)", "buoyancy_n = inf", "vehicle.buoyancy_n");
}
TEST(VehicleConfig, RefusesNonPositiveMass) {
  expect_vehicle_refused(R"(mass_kg = 11.5)", "mass_kg = 0.0", "vehicle.mass_kg", "0");
}
TEST(VehicleConfig, RefusesNegativeMass) {
  expect_vehicle_refused(R"(mass_kg = 11.5)", "mass_kg = -3", "vehicle.mass_kg", "-3");
}
TEST(VehicleConfig, RefusesInertiaNotPositiveDefinite) {
  expect_vehicle_refused(R"(inertia_kgm2 = \[0.16, 0.16, 0.16\])", "inertia_kgm2 = [0.16, -0.16, 0.16]",
                         "vehicle.inertia_kgm2", "positive definite");
}
TEST(VehicleConfig, RefusesInertiaProductsThatBreakDefiniteness) {
  expect_vehicle_refused(R"(cg_m = )",
                         "inertia_products_kgm2 = [0.3, 0.0, 0.0]\ncg_m = ", "vehicle.inertia_kgm2",
                         "positive definite");
}
TEST(VehicleConfig, RefusesNonUnitDirection) {
  expect_vehicle_refused(R"(direction = \[0.7071068, -0.7071068, 0.0\])",
                         "direction = [0.8, -0.7071068, 0.0]", "thruster[0].direction", "unit vector");
}
TEST(VehicleConfig, RefusesRankDeficientThrusterMatrix) {
  // Make all horizontal thrusters point forward: no sway, no yaw authority from them.
  std::string text = read_default();
  text = rov_test::regex_replace(text, R"(direction = \[-?0.7071068, -?0.7071068, 0.0\])",
                                 "direction = [1.0, 0.0, 0.0]");
  try {
    (void)parse_vehicle(TomlDoc::parse(text, "bad_vehicle.toml"));
    FAIL() << "accepted a rank-deficient T";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("full row rank"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("thruster"), std::string::npos) << e.what();
  }
}
TEST(VehicleConfig, RefusesWrongThrusterCount) {
  const std::string text = read_default();
  const auto cut = text.rfind("[[thruster]]");
  try {
    (void)parse_vehicle(TomlDoc::parse(text.substr(0, cut), "bad_vehicle.toml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("found 7"), std::string::npos) << e.what();
  }
}
TEST(VehicleConfig, SyntaxErrorNamesFileAndLine) {
  try {
    (void)TomlDoc::parse("[vehicle]\nmass_kg = = 3\n", "broken.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.toml:2"), std::string::npos) << e.what();
  }
}
TEST(VehicleConfig, MissingFileIsAnError) {
  EXPECT_THROW((void)load_vehicle("/nonexistent/vehicle.toml"), ConfigError);
}

}  // namespace
}  // namespace firmware::config
