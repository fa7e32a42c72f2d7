// Issue 22's identification: the manoeuvre (host_sim/scenarios/identify/identification.toml) flown once on a
// plant whose added mass and damping are off by ±30 % from the vehicle file and whose buoyancy is off by 5 N,
// in sensors mode with the simulated sensors' noise; rov-design identify's fit (control/ident) of its flight
// log recovers them. The same log cut short (surge only) is refused, naming what it does not excite.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "control/ident/identify.hpp"
#include "control/model/model.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/identify_log.hpp"
#include "firmware/flightlog/log_reader.hpp"
#include "firmware/loop/identification_setpoints.hpp"

namespace firmware {
namespace {

const std::string kRoot = ROV_SOURCE_DIR;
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
struct IdentRun {
  control::VehicleParams file, truth;
  std::vector<control::ident::Sample> samples;
  control::ident::Result result;
  std::string dir;

  explicit IdentRun(int sign) : dir(temp_dir("run" + std::to_string(sign + 1))) {
    config::Scenario sc = config::load_scenario(kRoot + "/host_sim/scenarios/identify/identification.toml");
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
  }
  ~IdentRun() { fs::remove_all(dir); }
};

const IdentRun& ident_run(int sign = 1) {
  static const IdentRun plus(1);
  if (sign > 0) return plus;
  static const IdentRun minus(-1);
  return minus;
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
  const double rho[4] = {p.weight_n - p.buoyancy_n, p.cg_m(0) * p.weight_n - p.cb_m(0) * p.buoyancy_n,
                         p.cg_m(1) * p.weight_n - p.cb_m(1) * p.buoyancy_n,
                         p.cg_m(2) * p.weight_n - p.cb_m(2) * p.buoyancy_n};
  const control::Vec6 eta = (control::Vec6() << 1, 2, 3, 0.4, -0.3, 1.1).finished();
  const control::Vec6 g = m.g(eta);
  for (int j = 0; j < 6; ++j) {
    double r = 0;
    for (int i = 0; i < 4; ++i) r += control::ident::restoring_regressor(j, i, eta) * rho[i];
    EXPECT_NEAR(r, g(j), 1e-9) << j;
  }
}

double rel_err(double est, double truth) {
  return std::abs(est - truth) / std::abs(truth);
}

void expect_recovered(const IdentRun& r) {
  const control::VehicleParams& v = r.result.vehicle;
  for (const auto& e : r.result.estimates)
    std::printf("%-44s %10.4g ± %-8.2g %s\n", e.name.c_str(), e.value, e.ci95,
                e.excited ? "" : "NOT EXCITED");
  for (int j = 0; j < 6; ++j)
    std::printf(
        "DoF %d: added mass %.1f %%, linear damping %.1f %%, quadratic damping %.1f %% off the plant\n", j,
        100 * rel_err(v.added_mass(j), r.truth.added_mass(j)),
        100 * rel_err(v.linear_damping(j), r.truth.linear_damping(j)),
        100 * rel_err(v.quadratic_damping(j), r.truth.quadratic_damping(j)));
  const double wb_truth = r.truth.weight_n - r.truth.buoyancy_n;
  std::printf("W-B %.3f N (plant %.3f N); thruster time constant %.3f s [%.3f, %.3f] (plant 0)\n",
              v.weight_n - v.buoyancy_n, wb_truth, r.result.time_constant_s, r.result.time_constant_lo_s,
              r.result.time_constant_hi_s);
  for (int j = 0; j < 6; ++j) {
    EXPECT_LT(rel_err(v.added_mass(j), r.truth.added_mass(j)), 0.05) << "added mass, DoF " << j;
    EXPECT_LT(rel_err(v.quadratic_damping(j), r.truth.quadratic_damping(j)), 0.10)
        << "quadratic damping, DoF " << j;
    EXPECT_LT(rel_err(v.linear_damping(j), r.truth.linear_damping(j)), 0.05) << "linear damping, DoF " << j;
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
  EXPECT_LT(std::abs((v.weight_n - v.buoyancy_n) - wb_truth), 0.5);
  EXPECT_NEAR(v.cg_m(2), r.truth.cg_m(2), 1e-3);
  EXPECT_LE(r.result.time_constant_hi_s, 0.02);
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
