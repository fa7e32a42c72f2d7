// Issue 22's identification: the manoeuvre (host_sim/scenarios/identify/identification.toml) flown once on a
// plant whose added mass and damping are off by ±30 % from the vehicle file and whose buoyancy is off by 5 N,
// in sensors mode with the simulated sensors' noise; rov-design identify's fit (control/ident) of its flight
// log recovers them, also on the T200 vehicle with a sagging pack (τ through the T200 table at the logged
// battery voltage). The same log cut short (surge only) is refused, naming what it does not excite.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "control/thrusters/t200.hpp"

#include "control/ident/identify.hpp"
#include "control/model/model.hpp"
#include "control/thrusters/t200.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/identify_log.hpp"
#include "firmware/flightlog/log_reader.hpp"
#include "firmware/loop/identification_setpoints.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::kRoot;
namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("rov_ident_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

/// One identification run on a mismatched plant, logged, and the fit of its log. `sign` +1: added mass and
/// quadratic damping +30 % in surge, heave and pitch, −30 % in sway, roll and yaw, linear damping the other
/// way, 5 N more buoyancy; −1: every factor the other way and 5 N less buoyancy (the vehicle sinks).
/// `t200`: plant A's mismatch on the T200 vehicle (bluerov2_heavy_t200.toml, lqi_tuned_t200.toml) with its
/// battery at 35 % charge, sagging under the manoeuvre's load, no thrust lag (as A and B); its log is also
/// fitted with τ taken linear (u · the reference thrust through T, as if the thrusters were linear) for
/// comparison.
struct IdentRun {
  control::VehicleParams file, truth;
  std::vector<control::ident::Sample> samples;
  control::ident::Result result;
  std::vector<control::ident::Sample> linear_samples;  ///< t200 only: τ taken linear
  control::ident::Result linear_result;
  double v_min = 0.0, v_max = 0.0;  ///< t200 only: the logged battery voltage's range over the usable steps
  std::string dir;

  explicit IdentRun(int sign, bool t200 = false)
      : dir(temp_dir("run" + std::to_string(sign + 1) + (t200 ? "_t200" : ""))) {
    config::Scenario sc = config::load_scenario(kRoot + "/host_sim/scenarios/identify/identification.toml");
    if (t200) {
      sc.vehicle_file = kRoot + "/firmware/config/bluerov2_heavy_t200.toml";
      sc.controller_files = {kRoot + "/firmware/config/lqi_tuned_t200.toml"};
      sc.truth.battery_initial_soc = 0.35;
      // No thrust lag, as plants A and B (the file's 0.05 s lag biases surge's linear damping:
      // docs/identification.md).
      sc.truth.thruster_time_constant_s = 0.0;
    }
    file = config::load_vehicle(sc.vehicle_file);
    const control::Vec6 alt = (control::Vec6() << 0.3, -0.3, 0.3, -0.3, 0.3, -0.3).finished() * sign;
    sc.truth.added_mass_given = sc.truth.linear_damping_given = sc.truth.quadratic_damping_given = true;
    sc.truth.added_mass = file.added_mass.cwiseProduct(control::Vec6::Ones() + alt);
    sc.truth.linear_damping = file.linear_damping.cwiseProduct(control::Vec6::Ones() - alt);
    sc.truth.quadratic_damping = file.quadratic_damping.cwiseProduct(control::Vec6::Ones() + alt);
    sc.truth.buoyancy_n = file.buoyancy_n + 5.0 * sign;
    truth = config::apply_truth(file, sc.truth);
    SimOptions opt;
    opt.flight_log.dir = dir;
    const SimRun run = run_scenario(sc, sc.controller_files.front(), opt);
    EXPECT_EQ(run.status, "complete") << run.failure;
    const flightlog::LogFile log = flightlog::read_logs({dir});
    samples = design::identification_samples(log, file);
    result = control::ident::identify(samples, file, control::ident::Options{});
    if (!t200) return;
    control::VehicleParams linear = file;  // the old τ: clamp(u) · the reference thrust, through T
    linear.thruster_type = thrusters::ThrusterType::kLinear;
    for (auto& th : linear.thrusters) th.max_thrust_n = thrusters::t200_reference_thrust_n();
    linear_samples = design::identification_samples(log, linear);
    linear_result = control::ident::identify(linear_samples, file, control::ident::Options{});
    v_min = 1e9;
    v_max = 0.0;
    for (const auto& x : samples) {
      if (!x.usable) continue;
      v_min = std::min(v_min, x.supply_v);
      v_max = std::max(v_max, x.supply_v);
    }
  }
  ~IdentRun() { fs::remove_all(dir); }
};

const IdentRun& ident_run(int sign = 1) {
  static const IdentRun plus(1);
  if (sign > 0) return plus;
  static const IdentRun minus(-1);
  return minus;
}

const IdentRun& ident_run_t200() {
  static const IdentRun t200(1, true);
  return t200;
}

TEST(Identification, ExcitationSegmentsAreSmoothConsistentAndEndWhereTheyStarted) {
  // Each segment's velocity is its position's derivative and its acceleration the velocity's; doublets and
  // chirps start and end at rest at the hold pose.
  for (ExciteKind kind : {ExciteKind::kDoublet, ExciteKind::kChirp}) {
    ExciteSegment e;
    e.kind = kind;
    e.amplitude = kind == ExciteKind::kDoublet ? 0.35 : 0.25;
    const double d = e.duration_s(), h = 1e-5;
    double p = 0, v = 0, a = 0;
    e.at(d, p, v, a);
    EXPECT_NEAR(p, 0.0, 1e-9);
    EXPECT_NEAR(v, 0.0, 1e-9);
    for (double t = 0.05; t < d; t += 0.37) {
      double p0, v0, a0, p1, v1, a1;
      e.at(t - h, p0, v0, a0);
      e.at(t + h, p1, v1, a1);
      e.at(t, p, v, a);
      EXPECT_NEAR((p1 - p0) / (2 * h), v, 1e-5) << t;
      EXPECT_NEAR((v1 - v0) / (2 * h), a, 1e-4) << t;
    }
  }
}

TEST(Identification, RestoringRegressorsAreTheModelsRestoringForces) {
  control::VehicleParams p = control::bluerov2_heavy_defaults();
  p.cg_m = control::Vec3(0.01, -0.02, 0.03);
  p.cb_m = control::Vec3(0.0, 0.005, -0.01);
  const control::Model m(p);
  const Eigen::Vector4d rho(p.weight_n - p.buoyancy_n, p.cg_m(0) * p.weight_n - p.cb_m(0) * p.buoyancy_n,
                            p.cg_m(1) * p.weight_n - p.cb_m(1) * p.buoyancy_n,
                            p.cg_m(2) * p.weight_n - p.cb_m(2) * p.buoyancy_n);
  const control::Vec6 eta = (control::Vec6() << 1, 2, 3, 0.4, -0.3, 1.1).finished();
  const control::Vec6 g = m.g(eta);
  const control::Vec6 r = control::ident::restoring_regressors(eta) * rho;
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(r(j), g(j), 1e-9) << j;
}

double rel_err(double est, double truth) {
  return std::abs(est - truth) / std::abs(truth);
}

/// Each DoF's error of the identified value from the plant's: added mass, linear and quadratic damping.
struct DofErrors {
  std::array<double, 6> added{}, linear{}, quadratic{};
  double wb_err_n = 0.0;
};
DofErrors errors_of(const control::ident::Result& res, const control::VehicleParams& truth) {
  DofErrors e;
  const control::VehicleParams& v = res.vehicle;
  for (int j = 0; j < 6; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    e.added[jj] = rel_err(v.added_mass(j), truth.added_mass(j));
    e.linear[jj] = rel_err(v.linear_damping(j), truth.linear_damping(j));
    e.quadratic[jj] = rel_err(v.quadratic_damping(j), truth.quadratic_damping(j));
  }
  e.wb_err_n = std::abs((v.weight_n - v.buoyancy_n) - (truth.weight_n - truth.buoyancy_n));
  return e;
}
void print_errors(const char* what, const DofErrors& e) {
  for (std::size_t j = 0; j < 6; ++j)
    std::printf(
        "%s DoF %zu: added mass %.1f %%, linear damping %.1f %%, quadratic damping %.1f %% off the plant\n",
        what, j, 100 * e.added[j], 100 * e.linear[j], 100 * e.quadratic[j]);
  std::printf("%s W-B %.3f N off the plant\n", what, e.wb_err_n);
}

void expect_recovered(const IdentRun& r) {
  const double plant_time_constant_s = r.truth.thruster_time_constant_s;
  const control::VehicleParams& v = r.result.vehicle;
  for (const auto& e : r.result.estimates)
    std::printf("%-44s %10.4g ± %-8.2g %s\n", e.name.c_str(), e.value, e.ci95,
                e.excited ? "" : "NOT EXCITED");
  const DofErrors err = errors_of(r.result, r.truth);
  print_errors("fit", err);
  const double wb_truth = r.truth.weight_n - r.truth.buoyancy_n;
  std::printf("W-B %.3f N (plant %.3f N); thruster time constant %.3f s [%.3f, %.3f] (plant %.3f)\n",
              v.weight_n - v.buoyancy_n, wb_truth, r.result.time_constant_s, r.result.time_constant_lo_s,
              r.result.time_constant_hi_s, plant_time_constant_s);
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_LT(err.added[j], 0.05) << "added mass, DoF " << j;
    EXPECT_LT(err.quadratic[j], 0.10) << "quadratic damping, DoF " << j;
    EXPECT_LT(err.linear[j], 0.05) << "linear damping, DoF " << j;
  }
  // Each linear damping's 95 % interval holds the plant's value (the added mass's are optimistic:
  // docs/identification.md).
  const auto expect_within = [&](const std::string& prefix, double truth) {
    for (const auto& e : r.result.estimates) {
      if (e.name.rfind(prefix, 0) != 0) continue;
      EXPECT_LE(std::abs(e.value - truth), e.ci95)
          << e.name << " " << e.value << " ± " << e.ci95 << ", plant " << truth;
    }
  };
  constexpr const char* kDofName[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
  for (int j = 0; j < 6; ++j) {
    const std::string d = std::string(" ") + kDofName[j] + " (";
    expect_within("linear damping" + d, r.truth.linear_damping(j));
  }
  EXPECT_LT(err.wb_err_n, 0.5);
  EXPECT_NEAR(v.cg_m(2), r.truth.cg_m(2), 1e-3);
  EXPECT_LE(r.result.time_constant_lo_s, plant_time_constant_s + 1e-9);
  EXPECT_GE(r.result.time_constant_hi_s, plant_time_constant_s - 1e-9);
  EXPECT_LE(r.result.time_constant_hi_s - r.result.time_constant_lo_s, 0.02);
  // The fit refuses nothing of this flight.
  for (const std::string& n : r.result.not_excited) ADD_FAILURE() << "not excited: " << n;
}

TEST(Identification, FreeDecayLeavesItsDofUncontrolledAfterTheTiltAndFollowsTheEstimateThere) {
  IdentPlan plan;
  plan.start_s = 1.0;
  plan.n = 1;
  ExciteSegment& e = plan.seg[0];
  e.dof = 3;
  e.kind = ExciteKind::kFree;
  e.amplitude = 0.1;
  e.ramp_s = 0.8;
  e.hold_s = 2.0;
  e.free_s = 5.0;
  plan.schedule();
  IdentificationSetpoints src(plan);
  control::VehicleState st;
  st.eta << 1.0, 2.0, 1.5, 0.03, 0.0, 0.4;
  st.nu(3) = -0.2;
  control::Setpoint sp;
  const auto at = [&](double t) {
    EXPECT_TRUE(src.setpoint_at(t, st, sp));
    return src.free_mask();
  };
  EXPECT_EQ(at(0.0), 0);  // the lead-in: held
  EXPECT_EQ(at(1.0 + 0.4), 0);
  EXPECT_NEAR(sp.eta_d(3), 0.05, 1e-9);  // halfway up the raised-cosine tilt
  EXPECT_EQ(at(1.0 + 2.5), 0);
  EXPECT_NEAR(sp.eta_d(3), 0.1, 1e-12);  // held at the tilt
  EXPECT_EQ(at(1.0 + 3.0), 1 << 3);      // free: roll follows the estimate, the rest held
  EXPECT_EQ(sp.eta_d(3), st.eta(3));
  EXPECT_EQ(sp.nu_d(3), st.nu(3));
  EXPECT_EQ(sp.eta_d(5), 0.4);
  EXPECT_EQ(sp.eta_d(4), 0.0);
  EXPECT_EQ(at(1.0 + 7.9), 0);  // over: held again
  EXPECT_EQ(sp.eta_d(3), 0.0);
}

TEST(Identification, TheLoopFliesNoMomentInTheFreeDof) {
  // In the run's log: over each free-decay segment (after the first step of it) the thrusters' moment in the
  // free DoF is nil, while the controller works in it elsewhere.
  const IdentRun& r = ident_run();
  const config::Scenario sc =
      config::load_scenario(kRoot + "/host_sim/scenarios/identify/identification.toml");
  int segments = 0;
  for (std::size_t i = 0; i < sc.ident.n; ++i) {
    const ExciteSegment& e = sc.ident.seg[i];
    if (e.kind != ExciteKind::kFree) continue;
    ++segments;
    const double t0 = e.t0_s + e.ramp_s + e.hold_s, t1 = e.t0_s + e.duration_s();
    double free_peak = 0.0, held_peak = 0.0;
    std::size_t n = 0;
    for (const auto& s : r.samples) {
      if (s.t_s > t0 + 0.05 && s.t_s < t1 - 0.05) {
        free_peak = std::max(free_peak, std::abs(s.tau_cmd(e.dof)));
        ++n;
      } else if (s.t_s > e.t0_s && s.t_s < t0 - 0.05) {
        held_peak = std::max(held_peak, std::abs(s.tau_cmd(e.dof)));
      }
    }
    EXPECT_GT(n, 100U) << i;
    EXPECT_LT(free_peak, 1e-4) << "segment " << i;
    EXPECT_GT(held_peak, 0.05) << "segment " << i;  // holding the tilt against the restoring moment
  }
  EXPECT_EQ(segments, 2);
}

TEST(Identification, RecoversAddedMassDampingAndBuoyancyOfAMismatchedPlantFromOneSensorsModeRun) {
  expect_recovered(ident_run(1));
}

TEST(Identification, RecoversThePlantMismatchedTheOtherWay) {
  expect_recovered(ident_run(-1));
}

// The T200 vehicle on a sagging pack: each thruster's force is the T200 table's at the logged battery voltage
// (the plant's own model, thrusters::command_thrust_n), and the fit recovers plant A's mismatch as on the
// linear vehicle. The same log fitted with τ taken linear is printed beside it.
TEST(Identification, RecoversTheMismatchedT200VehicleOnASaggingPackWithTauFromTheT200Table) {
  const IdentRun& r = ident_run_t200();
  ASSERT_EQ(r.file.thruster_type, thrusters::ThrusterType::kT200);
  std::printf("battery voltage over the usable steps (the log's battery records): %.3f ... %.3f V\n", r.v_min,
              r.v_max);
  EXPECT_LT(r.v_max, 14.8);  // the pack is below its nominal voltage, and sags under load
  EXPECT_GT(r.v_max - r.v_min, 0.2);
  // How far τ taken linear is from the T200 table's at the logged voltage over the usable steps.
  ASSERT_EQ(r.linear_samples.size(), r.samples.size());
  control::Vec6 worst = control::Vec6::Zero();
  std::size_t differ = 0, usable = 0;
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    if (!r.samples[i].usable) continue;
    ++usable;
    const control::Vec6 d = (r.samples[i].tau_cmd - r.linear_samples[i].tau_cmd).cwiseAbs();
    worst = worst.cwiseMax(d);
    if (d.maxCoeff() > 1e-3) ++differ;
  }
  std::printf(
      "tau linear vs T200 table: %zu of %zu usable steps differ by > 1e-3; worst |diff| X %.3g Y %.3g "
      "Z %.3g N, K %.3g M %.3g N %.3g N*m\n",
      differ, usable, worst(0), worst(1), worst(2), worst(3), worst(4), worst(5));
  expect_recovered(r);
  const DofErrors lin = errors_of(r.linear_result, r.truth);
  print_errors("tau linear:", lin);
  std::printf("tau linear: thruster time constant %.3f s; not excited: %zu\n",
              r.linear_result.time_constant_s, r.linear_result.not_excited.size());
}

TEST(Identification, RefusesALogThatDoesNotExciteAParameterNamingIt) {
  // The same flight up to the end of the surge segments: sway, heave, roll, pitch and yaw never moved.
  const IdentRun& r = ident_run();
  std::vector<control::ident::Sample> surge_only;
  for (const auto& s : r.samples)
    if (s.t_s < 47.0) surge_only.push_back(s);
  const control::ident::Result res = control::ident::identify(surge_only, r.file, control::ident::Options{});
  std::string all;
  for (const std::string& n : res.not_excited) all += n + "\n";
  EXPECT_NE(all.find("added mass sway (Y_vdot): "), std::string::npos) << all;
  EXPECT_NE(all.find("linear damping yaw (N_r)"), std::string::npos) << all;
  EXPECT_EQ(all.find("surge ("), std::string::npos) << all;  // surge itself is excited
  // Fitting surge alone from it is accepted.
  control::ident::Options surge;
  surge.dofs = {true, false, false, false, false, false};
  surge.fit_time_constant = false;
  const control::ident::Result ok = control::ident::identify(surge_only, r.file, surge);
  EXPECT_TRUE(ok.not_excited.empty()) << ok.not_excited.front();
}

TEST(Identification, RovDesignWritesAVehicleFileThatRovDesignLqrTakes) {
  // The command line on the run's log: exit 0, a vehicle file with the identified values that the LQR design
  // loads as it is.
#ifdef ROV_UNDER_EMULATION
  GTEST_SKIP() << "under emulation: std::system cannot start the target's rov-design (no binfmt for qemu)";
#endif
  const IdentRun& r = ident_run();
  const std::string bin = std::string(ROV_BINARY_DIR) + "/bin/rov-design";
  const std::string out = r.dir + "/identified.toml";
  const std::string cmd = bin + " identify --log " + r.dir + " --vehicle " + kRoot +
                          "/firmware/config/bluerov2_heavy.toml --write " + out + " > " + r.dir +
                          "/identify.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const control::VehicleParams v = config::load_vehicle(out);
  EXPECT_NEAR(v.added_mass(0), r.result.vehicle.added_mass(0), 1e-4 * r.result.vehicle.added_mass(0));
  EXPECT_NEAR(v.buoyancy_n, r.result.vehicle.buoyancy_n, 1e-3);
  EXPECT_EQ(v.mass_kg, r.file.mass_kg);
  const std::string lqr = bin + " lqr --vehicle " + out + " --controller " + kRoot +
                          "/firmware/config/lqi_tuned.toml > " + r.dir + "/lqr.txt 2>&1";
  EXPECT_EQ(std::system(lqr.c_str()), 0) << lqr;
}

}  // namespace
}  // namespace firmware
