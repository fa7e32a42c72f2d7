#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/app/controller_factory.hpp"
#include "firmware/configio/lqr_config.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/gains/lqi_default_gains.hpp"
#include "tests/firmware/design_cli_support.hpp"
#include "tests/support/source_tree.hpp"
#include "tests/support/text_regex.hpp"

namespace firmware::config {
namespace {

using rov_test::kRoot;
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

const std::string kDefaultController = kRoot + "/firmware/config/lqi_default.toml";
const std::string kDefaultGains = kRoot + "/firmware/config/lqi_default_gains.toml";

LqrGainsFile default_design() {
  const std::string ctl = kDefaultController;
  const TomlDoc doc = TomlDoc::load(ctl);
  const LqrConfig cfg = parse_lqr_config(doc);
  const control::VehicleParams p = load_vehicle(kVehicle);
  LqrGainsFile f;
  f.gains = control::pack_gains(design_lqr(p, cfg, doc), cfg.integral_limit);
  f.vehicle_file = "firmware/config/bluerov2_heavy.toml";
  f.vehicle_hash = file_hash(kVehicle);
  f.controller_file = "firmware/config/lqi_default.toml";
  f.controller_hash = file_hash(ctl);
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
  const LqrGainsFile g =
      parse_lqr_gains(TomlDoc::parse(lqr_gains_toml(f), "g.toml"), kVehicle, kDefaultController);
  expect_same_gains(f.gains, g.gains, 0.0);
  EXPECT_EQ(g.vehicle_hash, f.vehicle_hash);
  EXPECT_EQ(g.controller_hash, f.controller_hash);
  EXPECT_EQ(g.weight_n, f.weight_n);
}

TEST(LqrGainsFile, CommittedDefaultGainsAreCurrent) {
  // firmware/config/lqi_default_gains.toml and firmware/gains/lqi_default_gains.hpp are rov-design output; if
  // this fails, rerun: rov-design lqr --vehicle firmware/config/bluerov2_heavy.toml
  //   --controller firmware/config/lqi_default.toml --write firmware/config/lqi_default_gains.toml
  //   --header firmware/gains/lqi_default_gains.hpp
  const LqrGainsFile fresh = default_design();
  const LqrGainsFile file = load_lqr_gains(kDefaultGains, kVehicle, kDefaultController);
  expect_same_gains(fresh.gains, file.gains, 1e-9);
  expect_same_gains(fresh.gains, control::generated::lqr_gains(), 1e-9);  // the compiled-in copy
  EXPECT_EQ(std::string(control::generated::lqr_gains_vehicle_hash), file_hash(kVehicle));
  EXPECT_EQ(std::string(control::generated::lqr_gains_controller_hash), file_hash(kDefaultController));
}

TEST(LqrGainsFile, StaleOrForeignFilesAreRefused) {
  const std::string text = lqr_gains_toml(default_design());
  auto refused = [&](const std::string& t, const std::string& key) {
    try {
      (void)parse_lqr_gains(TomlDoc::parse(t, "gains.toml"), kVehicle, kDefaultController);
      ADD_FAILURE() << "accepted, expected refusal of " << key;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("gains.toml: " + key), std::string::npos) << e.what();
    }
  };
  refused(
      rov_test::regex_replace(text, "vehicle_hash = \"[0-9a-f]+\"", "vehicle_hash = \"0123456789abcdef\""),
      "gains.vehicle_hash");
  refused(rov_test::regex_replace(text, "controller_hash = \"[0-9a-f]+\"",
                                  "controller_hash = \"0123456789abcdef\""),
          "gains.controller_hash");
  refused(rov_test::regex_replace(text, "version = 2", "version = 3"), "gains.version");
  refused(rov_test::regex_replace(text, "rovctl-lqr-gains", "something-else"), "gains.format");
  refused(rov_test::regex_replace(text, "k = \\[\n  \\[[^\\]]*\\],\n", "k = [\n", true), "design[0].k");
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

// --- Gains files as the firmware flies them (load_flight_gains, make_controller) ---------------------------

const double kLoopRateHz = 100.0;

std::string temp_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("rov_lqr_config_test_" + name)).string();
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = temp_file(name);
  write_text_file(path, text);
  return path;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// load_flight_gains of `gains_path` with the default controller and vehicle must throw a ConfigError
// containing every fragment; returns the message.
std::string expect_flight_refusal(const std::string& gains_path, const std::vector<std::string>& fragments,
                                  const std::string& controller = kDefaultController) {
  try {
    (void)load_flight_gains(gains_path, controller, kVehicle, load_vehicle(kVehicle), kLoopRateHz);
    ADD_FAILURE() << gains_path << " accepted";
    return "";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const std::string& f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in " << msg;
    return msg;
  }
}

// The LQ controller files shipped in firmware/config (those with an [lqr] table).
std::vector<std::string> shipped_lq_controllers() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(kRoot + "/firmware/config")) {
    if (e.path().extension() != ".toml" || e.path().stem().string().ends_with("_gains")) continue;
    if (TomlDoc::load(e.path().string()).has("lqr")) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string shipped_gains_of(const std::string& controller) {
  const TomlDoc doc = TomlDoc::load(controller);
  if (!doc.has("controller.gains_file")) return "";
  return resolve_path(doc.string("controller.gains_file"), controller);
}

TEST(LqrFlightGains, EveryShippedControllerNamesItsGainsFileAndItLoads) {
  const std::vector<std::string> controllers = shipped_lq_controllers();
  ASSERT_GE(controllers.size(), 9u);
  for (const std::string& c : controllers) {
    const std::string stem = std::filesystem::path(c).stem().string();
    const std::string g = shipped_gains_of(c);
    ASSERT_FALSE(g.empty()) << c << " names no [controller] gains_file";
    EXPECT_EQ(std::filesystem::path(g).filename().string(), stem + "_gains.toml");
    // Each against the vehicle it was designed for (the T200 controller's is bluerov2_heavy_t200.toml); the
    // hash check of load_flight_gains holds the file to that vehicle.
    const std::string vehicle_file = kRoot + "/" + load_lqr_gains(g, "", "").vehicle_file;
    const control::VehicleParams vehicle = load_vehicle(vehicle_file);
    const LqrGainsFile f = load_flight_gains(g, c, vehicle_file, vehicle, kLoopRateHz);
    // The margins measured on the shipped files (printed for the docs).
    double max_real = -1e300, max_radius = 0.0;
    for (const LqrGainStability& s : lqr_gains_stability(f.gains, vehicle, kLoopRateHz)) {
      max_real = std::max(max_real, s.s.max_real_part());
      max_radius = std::max(max_radius, s.s.spectral_radius());
    }
    std::printf(
        "%-26s %d point(s)%s: slowest continuous pole real part %.4g 1/s, sampled spectral radius at "
        "%.0f Hz %.6f\n",
        stem.c_str(), f.gains.count, f.gains.has_lqi ? " + LQI" : "", max_real, kLoopRateHz, max_radius);
    // The lowest loop rate these gains stay stable at (bisection on the sampled check).
    auto stable_at = [&](double hz) {
      for (const LqrGainStability& s : lqr_gains_stability(f.gains, vehicle, hz))
        if (!lqr_instability(s, hz).empty()) return false;
      return true;
    };
    double lo = 1.0, hi = kLoopRateHz;
    for (int k = 0; k < 30; ++k) (stable_at(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
    std::printf("%-26s stable down to a %.1f Hz loop rate\n", stem.c_str(), hi);
    // Flown as the vehicle does: design at start refused, so the gains come from the file.
    const firmware::BuiltController b =
        firmware::make_controller(c, vehicle, vehicle_file, firmware::kGainsFileRequired);
    EXPECT_FALSE(b.designed_at_start) << c;
    EXPECT_EQ(b.gains_file, g);
    ASSERT_NE(b.slot, nullptr);
  }
}

TEST(LqrFlightGains, EveryScenarioLoadsItsControllersFromGainsFilesAtItsRate) {
  // host_sim/scenarios/**: the controllers each names, with its vehicle file and loop rate, as rov-sim builds
  // them, but with design at start refused.
  int lq = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(kRoot + "/host_sim/scenarios")) {
    if (e.path().extension() != ".toml") continue;
    const firmware::config::Scenario sc = load_scenario(e.path().string());
    const control::VehicleParams vehicle = load_vehicle(sc.vehicle_file);
    for (const std::string& c : sc.controller_files) {
      SCOPED_TRACE(e.path().string() + ": " + c + " at " + std::to_string(sc.rate_hz) + " Hz");
      const firmware::BuiltController b =
          firmware::make_controller(c, vehicle, sc.vehicle_file, firmware::kGainsFileRequired, sc.rate_hz);
      EXPECT_FALSE(b.designed_at_start);
      if (b.type == "lqr" || b.type == "lqi") {
        EXPECT_FALSE(b.gains_file.empty());
        ++lq;
      }
    }
  }
  EXPECT_GE(lq, 20);
}

TEST(LqrFlightGains, AGainsFileOfAnotherControllerIsRefused) {
  // lqi_default's gains named by a copy of lqi_tuned.
  const std::string ctl = write_temp(
      "tuned_with_default_gains.toml",
      rov_test::regex_replace(read_text(kRoot + "/firmware/config/lqi_tuned.toml"), "gains_file = \"[^\"]*\"",
                              "gains_file = \"" + kDefaultGains + "\""));
  const std::string found = "'" + load_lqr_gains(kDefaultGains, "", "").controller_hash + "'";
  const std::string expected = "'" + file_hash(ctl) + "'";
  expect_flight_refusal(kDefaultGains,
                        {kDefaultGains + ": gains.controller_hash = " + found, "expected " + expected, ctl,
                         "regenerate: rov-design lqr --vehicle " + kVehicle + " --controller " + ctl +
                             " --write " + kDefaultGains},
                        ctl);
  try {
    (void)firmware::make_controller(ctl, load_vehicle(kVehicle), kVehicle, firmware::kDesignAtStartAllowed);
    ADD_FAILURE() << "make_controller flew another controller's gains";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gains.controller_hash"), std::string::npos) << e.what();
  }
  // The vehicle file is checked the same way.
  const std::string vehicle = write_temp("other_vehicle.toml", read_text(kVehicle) + "\n# another vehicle\n");
  try {
    (void)load_flight_gains(kDefaultGains, kDefaultController, vehicle, load_vehicle(vehicle), kLoopRateHz);
    ADD_FAILURE() << "accepted gains designed for another vehicle file";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("gains.vehicle_hash = '" + file_hash(kVehicle) + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("expected '" + file_hash(vehicle) + "'"), std::string::npos) << msg;
  }
}

TEST(LqrFlightGains, ADesignForAnotherWeightBuoyancyOrAddedMassIsRefused) {
  // Made by rov-design with the override flags, for the right vehicle and controller files: only the design
  // flags are wrong.
  struct Case {
    std::vector<std::string> flags;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {{"--weight-n", "110"}, {"gains.weight_n = 110", "W = 110 N", "expected the vehicle's 112.8 N"}},
      {{"--buoyancy-n", "120"}, {"gains.buoyancy_n = 120", "B = 120 N", "expected the vehicle's 114.8 N"}},
      {{"--no-added-mass"}, {"gains.added_mass = false", "expected true"}},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string out = temp_file("flags_" + std::to_string(i++) + ".toml");
    std::vector<std::string> args = {"lqr",     "--vehicle", kVehicle, "--controller", kDefaultController,
                                     "--write", out};
    args.insert(args.end(), c.flags.begin(), c.flags.end());
    (void)firmware::design::run_design({firmware::design::add_lqr_command}, args);
    std::vector<std::string> fragments = c.fragments;
    fragments.push_back(out + ": ");
    fragments.push_back("regenerate: rov-design lqr --vehicle " + kVehicle);
    expect_flight_refusal(out, fragments);
  }
}

// The default gains with every k (and k_lqi) of design point `point` multiplied by `factor`, written to a
// file.
std::string scaled_gains(const std::string& name, int point, double factor) {
  LqrGainsFile f = load_lqr_gains(kDefaultGains, "", "");
  f.gains.points[static_cast<std::size_t>(point)].k *= factor;
  f.gains.points[static_cast<std::size_t>(point)].k_lqi *= factor;
  return write_temp(name, lqr_gains_toml(f));
}

TEST(LqrFlightGains, ANegatedKIsRefusedAsUnstable) {
  const std::string g = scaled_gains("negated.toml", 1, -1.0);
  const std::string msg =
      expect_flight_refusal(g, {g + ": design[1].k = ", "closed loop unstable: eigenvalue ",
                                "at design point roll=0.785, pitch=0", "regenerate: rov-design lqr"});
  std::printf("negated K: %s\n", msg.c_str());
}

TEST(LqrFlightGains, AKScaledBy1000IsRefusedAtTheLoopRate) {
  // LQR keeps the continuous loop stable for any gain scaling >= 1/2 (its gain margin), so 1000 K passes the
  // continuous check; sampled at the loop rate it is far outside the unit circle.
  LqrGainsFile f = load_lqr_gains(kDefaultGains, "", "");
  f.gains.points[0].k *= 1000.0;
  f.gains.points[0].k_lqi *= 1000.0;
  const control::VehicleParams vehicle = load_vehicle(kVehicle);
  const std::vector<LqrGainStability> st = lqr_gains_stability(f.gains, vehicle, kLoopRateHz);
  ASSERT_GE(st.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    std::printf(
        "1000 K at design point 0%s: slowest continuous pole %.4g%+.4gi, sampled spectral radius at "
        "%.0f Hz %.4g\n",
        st[i].lqi ? " (LQI)" : "", st[i].s.slowest_pole.real(), st[i].s.slowest_pole.imag(), kLoopRateHz,
        st[i].s.spectral_radius());
    EXPECT_LT(st[i].s.max_real_part(), kMaxClosedLoopRealPart);
    EXPECT_GT(st[i].s.spectral_radius(), 1.0);
  }
  const std::string g = write_temp("times_1000.toml", lqr_gains_toml(f));
  const std::string msg = expect_flight_refusal(
      g, {g + ": design[0].k = ", "closed loop unstable: eigenvalue ", "sampled at 100 Hz",
          "at design point roll=0, pitch=0", "regenerate: rov-design lqr"});
  std::printf("1000 K: %s\n", msg.c_str());
  // Where the loop rate starts to bite: the largest sampled spectral radius over every gain of the file.
  for (double factor : {1.0, 2.0, 3.0, 5.0, 10.0, 100.0, 1000.0}) {
    LqrGainsFile scaled = load_lqr_gains(kDefaultGains, "", "");
    double radius = 0.0, max_real = -1e300;
    for (int i = 0; i < scaled.gains.count; ++i) {
      scaled.gains.points[static_cast<std::size_t>(i)].k *= factor;
      scaled.gains.points[static_cast<std::size_t>(i)].k_lqi *= factor;
    }
    for (const LqrGainStability& x : lqr_gains_stability(scaled.gains, vehicle, kLoopRateHz)) {
      radius = std::max(radius, x.s.spectral_radius());
      max_real = std::max(max_real, x.s.max_real_part());
    }
    std::printf("lqi_default K x %g: slowest continuous real part %.4g 1/s, sampled spectral radius %.4g\n",
                factor, max_real, radius);
  }
  // K scaled by 10 is refused too (the loop rate, not the factor, is what limits it).
  expect_flight_refusal(scaled_gains("times_10.toml", 0, 10.0),
                        {"closed loop unstable", "sampled at 100 Hz"});
  // The unchanged file passes.
  EXPECT_NO_THROW((void)load_flight_gains(kDefaultGains, kDefaultController, kVehicle, vehicle, kLoopRateHz));
}

TEST(LqrFlightGains, Version1IsRefusedWithTheCommandToRerun) {
  std::string text = read_text(kDefaultGains);
  text = rov_test::regex_replace(text, "version = 2", "version = 1");
  text = rov_test::regex_replace(text, "controller_hash = [^\n]*\n", "");
  const std::string g = write_temp("version1.toml", text);
  expect_flight_refusal(g, {g + ": gains.version = 1: this firmware reads version 2", "no controller_hash",
                            "regenerate: rov-design lqr --vehicle " + kVehicle + " --controller " +
                                kDefaultController + " --write " + g});
}

TEST(LqrFlightGains, DesignAtStartIsRefusedWhenNotAllowed) {
  const std::string text = rov_test::regex_replace(read_text(kRoot + "/firmware/config/lqr_report.toml"),
                                                   "gains_file = [^\n]*\n", "");
  const std::string ctl = write_temp("no_gains_file.toml", text);
  const control::VehicleParams vehicle = load_vehicle(kVehicle);
  try {
    (void)firmware::make_controller(ctl, vehicle, kVehicle, firmware::kGainsFileRequired);
    ADD_FAILURE() << "designed at start although not allowed";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(ctl + ": controller.gains_file = <missing>: required"), std::string::npos) << msg;
    EXPECT_NE(msg.find("rov-design lqr --vehicle " + kVehicle + " --controller " + ctl + " --write " +
                       temp_file("no_gains_file_gains.toml")),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("gains_file = \"rov_lqr_config_test_no_gains_file_gains.toml\""), std::string::npos)
        << msg;
  }
  // The simulator's default: designed at start, and it says so.
  const firmware::BuiltController b =
      firmware::make_controller(ctl, vehicle, kVehicle, firmware::kDesignAtStartAllowed);
  EXPECT_TRUE(b.designed_at_start);
  EXPECT_TRUE(b.gains_file.empty());
  // PID controllers have nothing to design or load.
  const firmware::BuiltController pid = firmware::make_controller(
      kRoot + "/firmware/config/pid_linear.toml", vehicle, kVehicle, firmware::kGainsFileRequired);
  EXPECT_FALSE(pid.designed_at_start);
}

// CI staleness check: every shipped gains file equals what rov-design writes today (regenerated into a temp
// dir). K to 1e-12 of its largest entry: the CARE solution is deterministic on one build, but another
// compiler or target (cross builds under qemu) may differ in the last bits.
TEST(LqrFlightGains, ShippedGainsFilesAreWhatRovDesignWrites) {
  for (const std::string& c : shipped_lq_controllers()) {
    const std::string g = shipped_gains_of(c);
    ASSERT_FALSE(g.empty()) << c;
    const LqrGainsFile shipped = load_lqr_gains(g, "", "");
    const std::string rel_c = std::filesystem::relative(c, kRoot).string();
    const std::string rel_g = std::filesystem::relative(g, kRoot).string();
    std::string command = "cd " + kRoot + " && " + lqr_gains_command(shipped.vehicle_file, rel_c, rel_g);
    if (rel_g == "firmware/config/lqi_default_gains.toml")
      command += " --header firmware/gains/lqi_default_gains.hpp";
    const std::string out = temp_file("regenerated_" + std::filesystem::path(g).filename().string());
    (void)firmware::design::run_design(
        {firmware::design::add_lqr_command},
        {"lqr", "--vehicle", kRoot + "/" + shipped.vehicle_file, "--controller", c, "--write", out});
    const LqrGainsFile fresh = load_lqr_gains(out, "", "");
    SCOPED_TRACE(rel_g + " is stale; regenerate: " + command);
    EXPECT_TRUE(shipped.vehicle_file == "firmware/config/bluerov2_heavy.toml" ||
                (rel_c == "firmware/config/lqi_tuned_t200.toml" &&
                 shipped.vehicle_file == "firmware/config/bluerov2_heavy_t200.toml"))
        << shipped.vehicle_file;
    EXPECT_EQ(shipped.controller_file, rel_c);
    EXPECT_EQ(shipped.vehicle_hash, fresh.vehicle_hash);
    EXPECT_EQ(shipped.controller_hash, fresh.controller_hash);
    EXPECT_EQ(shipped.weight_n, fresh.weight_n);
    EXPECT_EQ(shipped.buoyancy_n, fresh.buoyancy_n);
    EXPECT_EQ(shipped.added_mass, fresh.added_mass);
    ASSERT_EQ(shipped.gains.count, fresh.gains.count);
    EXPECT_EQ(shipped.gains.has_lqi, fresh.gains.has_lqi);
    EXPECT_EQ(shipped.gains.integral_limit, fresh.gains.integral_limit);
    auto close = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
      return (a - b).cwiseAbs().maxCoeff() <=
             1e-12 * std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
    };
    for (int i = 0; i < shipped.gains.count; ++i) {
      const auto& p = shipped.gains.points[static_cast<std::size_t>(i)];
      const auto& q = fresh.gains.points[static_cast<std::size_t>(i)];
      EXPECT_EQ(p.roll_rad, q.roll_rad) << "design[" << i << "]";
      EXPECT_EQ(p.pitch_rad, q.pitch_rad) << "design[" << i << "]";
      EXPECT_TRUE(close(p.k, q.k)) << "design[" << i << "].k differs by "
                                   << (p.k - q.k).cwiseAbs().maxCoeff();
      EXPECT_TRUE(close(p.k_lqi, q.k_lqi))
          << "design[" << i << "].k_lqi differs by " << (p.k_lqi - q.k_lqi).cwiseAbs().maxCoeff();
    }
  }
}

}  // namespace
}  // namespace firmware::config
