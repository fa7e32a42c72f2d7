// Vehicle plausibility (firmware/configio/vehicle_config.cpp, docs/config.md): sweeps over each rule's value
// range, generated from the shipped BlueROV2 Heavy file, accepted exactly inside the range and refused
// outside it with the file, the key, the value and the rule in the message.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "control/physics.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "tests/support/text_regex.hpp"

namespace firmware::config {
namespace {

std::string base_text() {
  std::ifstream in(std::string(ROV_SOURCE_DIR) + "/firmware/config/bluerov2_heavy.toml");
  return {std::istreambuf_iterator<char>(in), {}};
}

/// The default file with `key = …` (its n-th occurrence, 0-based) set to `value`.
std::string with(std::string text, const std::string& key, const std::string& value, int n = 0) {
  const std::vector<rov_test::RegexMatch> lines =
      rov_test::regex_find_all(text, "(^|\n)" + key + " = [^\n#]*");
  EXPECT_LT(static_cast<std::size_t>(n), lines.size()) << key << " #" << n;
  if (static_cast<std::size_t>(n) >= lines.size()) return text;
  const rov_test::RegexMatch& m = lines[static_cast<std::size_t>(n)];
  const std::size_t lead = m.groups[1].size();
  return text.replace(m.position + lead, m.length - lead, key + " = " + value);
}

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  std::string s = b;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

/// "" when accepted, else the message.
std::string verdict(const std::string& text) {
  try {
    (void)parse_vehicle(TomlDoc::parse(text, "v.toml"));
    return "";
  } catch (const ConfigError& e) {
    return e.what();
  }
}

void expect_verdict(const std::string& text, bool accept, const std::string& key, const std::string& what) {
  const std::string msg = verdict(text);
  if (accept) {
    EXPECT_EQ(msg, "") << what;
    return;
  }
  ASSERT_NE(msg, "") << "accepted: " << what;
  EXPECT_EQ(msg.rfind("v.toml: ", 0), 0u) << msg;
  EXPECT_NE(msg.find(key + " = "), std::string::npos) << what << ": " << msg;
}

TEST(VehiclePlausibility, MassAcrossDecadesWithAConsistentVehicle) {
  // Weight, buoyancy and inertia scale with the mass, so only the mass range decides.
  int n = 0;
  for (double m : {1e-300, 1e-6, 1e-3, 0.0999, 0.1, 0.5, 11.5, 300.0, 9999.0, 10000.0, 10001.0, 1e6, 1e300}) {
    std::string t = with(base_text(), "mass_kg", num(m));
    const double w = m * control::kStandardGravityMps2;
    t = with(t, "weight_n", num(w));
    t = with(t, "buoyancy_n", num(w * 1.01));
    const double i = 0.16 * m / 11.5;
    t = with(t, "inertia_kgm2", "[" + num(i) + ", " + num(i) + ", " + num(i) + "]");
    const bool in = m >= kVehicleMassMinKg && m <= kVehicleMassMaxKg;
    expect_verdict(t, in, "vehicle.mass_kg", "mass " + num(m));
    ++n;
  }
  EXPECT_EQ(n, 13);
}

TEST(VehiclePlausibility, WeightIsTheMassUnderGravityWithinTheStatedTolerance) {
  const double mg = 11.5 * control::kStandardGravityMps2;
  for (double pct : {-50.0, -5.5, -4.5, 0.0, 4.5, 5.5, 50.0, 1e6 / mg * 100.0}) {
    const std::string t = with(base_text(), "weight_n", num(mg * (1.0 + pct / 100.0)));
    expect_verdict(t, std::abs(pct) <= 5.0, "vehicle.weight_n", "weight off by " + num(pct) + " %");
  }
  // Stated: a 20 % tolerance accepts 15 % off, and still refuses 25 %.
  const std::string tol = with(base_text(), "fluid_density_kgm3", "1000.0\nweight_tolerance_pct = 20.0");
  expect_verdict(with(tol, "weight_n", num(mg * 1.15)), true, "vehicle.weight_n", "15 % with 20 % stated");
  expect_verdict(with(tol, "weight_n", num(mg * 1.25)), false, "vehicle.weight_n", "25 % with 20 % stated");
  // 1e6 N with 11.5 kg: refused whatever tolerance is stated.
  const std::string any = with(base_text(), "fluid_density_kgm3", "1000.0\nweight_tolerance_pct = 100.0");
  expect_verdict(with(any, "weight_n", "1e6"), false, "vehicle.weight_n", "1e6 N");
}

TEST(VehiclePlausibility, BuoyancyBetweenZeroAndThreeTimesTheWeight) {
  for (double ratio : {0.0, 0.5, 1.0, 2.99, 3.01, 10.0}) {
    const std::string t = with(base_text(), "buoyancy_n", num(112.8 * ratio));
    expect_verdict(t, ratio <= 3.0, "vehicle.buoyancy_n", "buoyancy ratio " + num(ratio));
  }
}

TEST(VehiclePlausibility, PrincipalMomentsObeyTheTriangleInequality) {
  // Iz swept against Ix = Iy = 0.16: a rigid body needs Iz <= Ix + Iy = 0.32.
  for (double iz : {0.01, 0.16, 0.3, 0.32, 0.33, 0.5, 5.0}) {
    const std::string t = with(base_text(), "inertia_kgm2", "[0.16, 0.16, " + num(iz) + "]");
    const std::string msg = verdict(t);
    if (iz <= 0.32) {
      EXPECT_EQ(msg, "") << iz;
    } else {
      EXPECT_NE(msg.find("vehicle.inertia_kgm2 = "), std::string::npos) << msg;
      EXPECT_NE(msg.find("triangle inequality"), std::string::npos) << msg;
    }
  }
}

TEST(VehiclePlausibility, RadiusOfGyrationBetweenAMillimetreAndTenMetres) {
  // I = m r²: r swept across decades at the 11.5 kg mass.
  for (double r : {1e-4, 9e-4, 1.1e-3, 0.118, 9.9, 10.1, 1e3, 1e150}) {
    const double i = 11.5 * r * r;
    const std::string t =
        with(base_text(), "inertia_kgm2", "[" + num(i) + ", " + num(i) + ", " + num(i) + "]");
    const bool in = r >= 1e-3 && r <= 10.0;
    expect_verdict(t, in, "vehicle.inertia_kgm2", "radius of gyration " + num(r));
  }
}

TEST(VehiclePlausibility, EachThrusterRatedThrustInRange) {
  for (int k = 0; k < 8; ++k) {
    for (double f : {1e-3, 0.01, 40.0, 20000.0, 20001.0, 1e300}) {
      const std::string t = with(base_text(), "max_thrust_n", num(f), k);
      const bool in = f >= kThrustMinN && f <= kThrustMaxN;
      expect_verdict(t, in, "thruster[" + std::to_string(k) + "].max_thrust_n",
                     "thruster " + std::to_string(k) + " " + num(f) + " N");
    }
  }
}

TEST(VehiclePlausibility, NoTwoThrustersAtOnePoint) {
  // Thruster k moved onto thruster j (j < k): refused naming thruster k. Thruster positions of the file:
  const std::string text = base_text();
  std::vector<std::string> pos;
  for (const auto& m : rov_test::regex_find_all(text, "position_m = (\\[[^\\]]*\\])"))
    pos.push_back(m.groups[1]);
  ASSERT_EQ(pos.size(), 8u);
  int cases = 0;
  for (int k = 1; k < 8; ++k) {
    for (int j = 0; j < k; ++j) {
      const std::string msg = verdict(with(text, "position_m", pos[static_cast<std::size_t>(j)], k));
      EXPECT_NE(msg.find("thruster[" + std::to_string(k) + "].position_m = "), std::string::npos) << msg;
      EXPECT_NE(msg.find("within 1 cm"), std::string::npos) << msg;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 28);
}

TEST(VehiclePlausibility, CentresAndThrustersNearTheVehicle) {
  expect_verdict(with(base_text(), "cg_m", "[0.0, 0.0, 11.0]"), false, "vehicle.cg_m", "cg 11 m");
  expect_verdict(with(base_text(), "cb_m", "[1e300, 0.0, 0.0]"), false, "vehicle.cb_m", "cb 1e300 m");
  expect_verdict(with(base_text(), "position_m", "[25.0, 0.0, 0.0]", 3), false, "thruster[3].position_m",
                 "thruster 25 m away");
}

}  // namespace
}  // namespace firmware::config
