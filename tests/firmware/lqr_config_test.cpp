#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <string>

#include "firmware/configio/lqr_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/gains/lqi_default_gains.hpp"

namespace firmware::config {
namespace {

const std::string kRoot = ROV_SOURCE_DIR;
const std::string kVehicle = kRoot + "/firmware/config/bluerov2_heavy.toml";

// Parse (and design, for the default vehicle) `text`; expect a refusal naming `key` and the file.
void expect_refused(const std::string& text, const std::string& key, const std::string& fragment = "") {
  try {
    const TomlDoc doc = TomlDoc::parse(text, "bad_controller.toml");
    const LqrConfig cfg = parse_lqr_config(doc);
    (void)design_lqr(control::bluerov2_heavy_defaults(), cfg, doc);
    FAIL() << "accepted:\n" << text;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_controller.toml: " + key + " = "), std::string::npos) << msg;
    if (!fragment.empty()) {
      EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
    }
  }
}

const std::string kR = "r = [1, 1, 1, 1, 1, 1]\n";
const std::string kQ = "q = [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";

TEST(LqrConfig, ReportFileIsItsQAndR) {
  const LqrConfig c = load_lqr_config(kRoot + "/firmware/config/lqr_report.toml");
  EXPECT_LT((c.weights.q - Eigen::MatrixXd::Identity(12, 12)).norm(), 1e-15);
  const Eigen::MatrixXd r = 0.9 * Eigen::MatrixXd::Identity(6, 6) + 0.1 * Eigen::MatrixXd::Ones(6, 6);
  EXPECT_LT((c.weights.r - r).norm(), 1e-15);
  EXPECT_FALSE(c.lqi);
  ASSERT_EQ(c.design_points_rad.size(), 1u);
}

TEST(LqrConfig, DiagonalAndFullMatrixAreTheSame) {
  const LqrConfig a = parse_lqr_config(TomlDoc::parse("[lqr]\n" + kQ + "r = [2, 2, 2, 2, 2, 2]\n", "a.toml"));
  const LqrConfig b = parse_lqr_config(TomlDoc::parse(
      "[lqr]\n" + kQ +
          "r = [[2,0,0,0,0,0],[0,2,0,0,0,0],[0,0,2,0,0,0],[0,0,0,2,0,0],[0,0,0,0,2,0],[0,0,0,0,0,2]]\n",
      "b.toml"));
  EXPECT_EQ(a.weights.r, b.weights.r);
}

TEST(LqrConfig, RefusesBadWeightsByName) {
  expect_refused("[lqr]\n" + kR, "lqr.q", "missing");
  expect_refused("[lqr]\nq = [1, 1, 1]\n" + kR, "lqr.q", "12");
  expect_refused("[lqr]\nq = [1, 1, 1, -1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + kR, "lqr.q", "positive semidefinite");
  expect_refused("[lqr]\n" + kQ + "r = [1, 1, 0, 1, 1, 1]\n", "lqr.r", "positive definite");
  expect_refused("[lqr]\n" + kQ + "r = [1, 1, 1, 1, 1, nan]\n", "lqr.r");
  expect_refused("[lqr]\n" + kQ + "r = \"big\"\n", "lqr.r");
  expect_refused(
      "[lqr]\n" + kQ +
          "r = [[1,0.5,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]\n",
      "lqr.r", "symmetric");
  expect_refused("[lqr]\n" + kQ + "r = [[1,0,0,0,0,0],[0,1,0,0,0,0]]\n", "lqr.r", "rows");
  // PSD but ill-posed: no weight on x, a marginal mode the cost never sees.
  expect_refused("[lqr]\nq = [0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + kR, "lqr.q", "detectable");
  expect_refused("[lqr]\n" + kQ + kR + "qq = 1\n", "lqr.qq");
  expect_refused("[lqr]\n" + kQ + kR + "[lqi]\nq_integral = [1, 1, 1, 1, 1]\n", "lqi.q_integral", "6");
  expect_refused("[lqr]\n" + kQ + kR + "[lqi]\nq_integral = [1, 1, 0, 1, 1, 1]\n", "lqi.q_integral",
                 "detectable");
  expect_refused(
      "[lqr]\n" + kQ + kR + "[lqi]\nq_integral = [1, 1, 1, 1, 1, 1]\nintegral_limit = [1,1,1,1,1,0]\n",
      "lqi.integral_limit");
}

TEST(LqrConfig, RefusesBadOperatingPointsByName) {
  expect_refused("[lqr]\n" + kQ + kR + "design_points_rad = [[0.0, 1.5]]\n", "lqr.design_points_rad",
                 "singular");
  expect_refused("[lqr]\n" + kQ + kR + "design_points_rad = [[4.0, 0.0]]\n", "lqr.design_points_rad", "roll");
  expect_refused("[lqr]\n" + kQ + kR + "design_points_rad = [[0.0]]\n", "lqr.design_points_rad");
  expect_refused("[lqr]\n" + kQ + kR + "design_points_rad = []\n", "lqr.design_points_rad");
  // A point the thrusters cannot hold: a vehicle 300 N heavy needs more than 8 × 40 N... of heave at the
  // trim.
  const std::string text = "[lqr]\n" + kQ + kR;
  const TomlDoc doc = TomlDoc::parse(text, "bad_controller.toml");
  control::VehicleParams heavy = control::bluerov2_heavy_defaults();
  heavy.weight_n = 400.0;
  try {
    (void)design_lqr(heavy, parse_lqr_config(doc), doc);
    FAIL() << "accepted an operating point the thrusters cannot hold";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lqr.design_points_rad"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot hold"), std::string::npos) << e.what();
  }
}

LqrGainsFile default_design() {
  const std::string ctl = kRoot + "/firmware/config/lqi_default.toml";
  const TomlDoc doc = TomlDoc::load(ctl);
  const LqrConfig cfg = parse_lqr_config(doc);
  const control::VehicleParams p = load_vehicle(kVehicle);
  LqrGainsFile f;
  f.gains = control::pack_gains(design_lqr(p, cfg, doc), cfg.integral_limit);
  f.vehicle_file = "firmware/config/bluerov2_heavy.toml";
  f.vehicle_hash = file_hash(kVehicle);
  f.controller_file = "firmware/config/lqi_default.toml";
  f.weight_n = p.weight_n;
  f.buoyancy_n = p.buoyancy_n;
  return f;
}

void expect_same_gains(const control::LqrGains& a, const control::LqrGains& b, double tol) {
  ASSERT_EQ(a.count, b.count);
  EXPECT_EQ(a.has_lqi, b.has_lqi);
  EXPECT_LE((a.integral_limit - b.integral_limit).cwiseAbs().maxCoeff(), tol);
  for (int i = 0; i < a.count; ++i) {
    const auto &p = a.points[static_cast<std::size_t>(i)], &q = b.points[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.roll_rad, q.roll_rad);
    EXPECT_EQ(p.pitch_rad, q.pitch_rad);
    EXPECT_LE((p.k - q.k).cwiseAbs().maxCoeff(), tol) << "point " << i;
    EXPECT_LE((p.k_lqi - q.k_lqi).cwiseAbs().maxCoeff(), tol) << "point " << i;
  }
}

TEST(LqrGainsFile, RoundTripsExactly) {
  const LqrGainsFile f = default_design();
  ASSERT_TRUE(f.gains.has_lqi);
  ASSERT_EQ(f.gains.count, 7);
  const LqrGainsFile g = parse_lqr_gains(TomlDoc::parse(lqr_gains_toml(f), "g.toml"), kVehicle);
  expect_same_gains(f.gains, g.gains, 0.0);
  EXPECT_EQ(g.vehicle_hash, f.vehicle_hash);
  EXPECT_EQ(g.weight_n, f.weight_n);
}

TEST(LqrGainsFile, CommittedDefaultGainsAreCurrent) {
  // firmware/config/lqi_default_gains.toml and firmware/gains/lqi_default_gains.hpp are rov-design output; if
  // this fails, rerun: rov-design lqr --controller firmware/config/lqi_default.toml
  //   --out firmware/config/lqi_default_gains.toml --header firmware/gains/lqi_default_gains.hpp
  const LqrGainsFile fresh = default_design();
  const LqrGainsFile file = load_lqr_gains(kRoot + "/firmware/config/lqi_default_gains.toml", kVehicle);
  expect_same_gains(fresh.gains, file.gains, 1e-9);
  expect_same_gains(fresh.gains, control::generated::lqr_gains(), 1e-9);  // the compiled-in copy
  EXPECT_EQ(std::string(control::generated::lqr_gains_vehicle_hash), file_hash(kVehicle));
}

TEST(LqrGainsFile, StaleOrForeignFilesAreRefused) {
  const std::string text = lqr_gains_toml(default_design());
  auto refused = [&](const std::string& t, const std::string& key) {
    try {
      (void)parse_lqr_gains(TomlDoc::parse(t, "gains.toml"), kVehicle);
      ADD_FAILURE() << "accepted, expected refusal of " << key;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("gains.toml: " + key), std::string::npos) << e.what();
    }
  };
  refused(std::regex_replace(text, std::regex("vehicle_hash = \"[0-9a-f]+\""),
                             "vehicle_hash = \"0123456789abcdef\""),
          "gains.vehicle_hash");
  refused(std::regex_replace(text, std::regex("version = 1"), "version = 2"), "gains.version");
  refused(std::regex_replace(text, std::regex("rovctl-lqr-gains"), "something-else"), "gains.format");
  refused(std::regex_replace(text, std::regex("k = \\[\n  \\[[^\\]]*\\],\n"), "k = [\n",
                             std::regex_constants::format_first_only),
          "design[0].k");
}

TEST(LqrGainsFile, DesignVehicleAppliesTheDesignOverrides) {
  LqrGainsFile f;
  f.weight_n = 110;
  f.buoyancy_n = 120;
  f.added_mass = false;
  const control::VehicleParams p = design_vehicle(control::bluerov2_heavy_defaults(), f);
  EXPECT_EQ(p.weight_n, 110);
  EXPECT_EQ(p.buoyancy_n, 120);
  EXPECT_EQ(p.added_mass, control::Vec6::Zero());
}

}  // namespace
}  // namespace firmware::config
