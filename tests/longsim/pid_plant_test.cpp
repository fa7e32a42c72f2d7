// Both PIDs closed around the host plant (RK4 at 1 kHz, truth state, no noise), controller at 100 Hz, the
// allocator in between: the report's set-points, steady thruster commands, model-based tracking with a
// perfect and a 20 % wrong model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "control/allocation/allocator.hpp"
#include "control/model/kinematics.hpp"
#include "control/pid/pid_linear.hpp"
#include "control/pid/pid_model_based.hpp"
#include "control/tuning/dof_experiment.hpp"
#include "control/tuning/zn.hpp"
#include "control/vehicle_params.hpp"
#include "firmware/configio/pid_config.hpp"
#include "host_sim/plant.hpp"

namespace {

using control::Allocator;
using control::Setpoint;
using control::Vec3;
using control::Vec6;
using control::Vec8;

constexpr double kPlantDt = 0.001;
constexpr int kSub = 10;  // 100 Hz control
constexpr double kLoopDt = kPlantDt * kSub;

struct StepLog {
  double t_s;
  Vec6 eta, nu;
  control::Wrench tau;
  control::AllocationResult alloc;
};

/// The direct loop: truth state → controller → allocator → plant, for `duration_s`.
template <class C, class SpFn, class OnStep>
void run_loop(const C& c, host_sim::Plant& plant, const Allocator& alloc, double duration_s, SpFn sp_at,
              OnStep on_step, const Vec3& known_current = Vec3::Zero()) {
  typename C::State s;
  control::ControlInput in;
  in.dt_s = kLoopDt;
  in.current_ned_mps = known_current;
  in.state.eta = plant.state().eta;
  in.state.nu = plant.state().nu;
  c.reset(s, in, sp_at(0.0));
  const int steps = static_cast<int>(std::lround(duration_s / kLoopDt));
  for (int k = 0; k < steps; ++k) {
    const double t = k * kLoopDt;
    in.state.eta = plant.state().eta;
    in.state.nu = plant.state().nu;
    const Setpoint sp = sp_at(t);
    const control::ControlOutput out = c.step(in, sp, s);
    ASSERT_TRUE(out.valid) << "t = " << t;
    const control::AllocationResult a = alloc.allocate(out.tau);
    in.saturated = a.saturated;
    plant.set_commands(a.u);
    for (int i = 0; i < kSub; ++i) plant.step();
    on_step(StepLog{t, in.state.eta, in.state.nu, out.tau, a}, s);
  }
}

Setpoint hold(const Vec6& eta_d) {
  Setpoint sp;
  sp.eta_d = eta_d;
  return sp;
}

void print_u(const char* what, const Vec8& u) {
  std::printf("%s steady u =", what);
  for (int i = 0; i < 8; ++i) std::printf(" %+.5f", u(i));
  std::printf("\n");
}

/// The commands that hold the vehicle still at η: τ = g(η) (ν = 0, ν̇ = 0), allocated.
Vec8 static_hold_commands(const control::VehicleParams& vp, const Vec6& eta) {
  const control::Model m(vp);
  return Allocator(vp).allocate(m.g(eta)).u;
}

TEST(PidPlant, ConfigFilesHoldTheReportGains) {
  const auto lin =
      firmware::config::load_pid_config(std::string(ROV_SOURCE_DIR) + "/firmware/config/pid_linear.toml");
  const auto mb = firmware::config::load_pid_config(std::string(ROV_SOURCE_DIR) +
                                                    "/firmware/config/pid_model_based.toml");
  const auto rl = control::report_pid_linear_params().pid;
  const auto rm = control::report_pid_model_based_params();
  EXPECT_EQ(lin.gains.kp, rl.kp);
  EXPECT_EQ(lin.gains.ki, rl.ki);
  EXPECT_EQ(lin.gains.kd, rl.kd);
  EXPECT_EQ(lin.gains.integrator_limit, rl.integrator_limit);
  EXPECT_EQ(mb.gains.kp, rm.pid.kp);
  EXPECT_EQ(mb.gains.ki, rm.pid.ki);
  EXPECT_EQ(mb.gains.kd, rm.pid.kd);
  EXPECT_EQ(mb.lambda_per_s, rm.lambda_per_s);
}

TEST(PidPlant, LinearPidReachesTheReportSetpointWithRoll157) {
  const control::VehicleParams vp = control::bluerov2_heavy_defaults();
  host_sim::Plant plant(vp, kPlantDt);
  const Allocator alloc(vp);
  const control::PidLinear pid(
      firmware::config::load_pid_config(std::string(ROV_SOURCE_DIR) + "/firmware/config/pid_linear.toml")
          .linear());
  const Vec6 eta_d = (Vec6() << 3, 4, 1, 1.57, 0, 0).finished();
  StepLog last{};
  int saturated_steps = 0;
  run_loop(
      pid, plant, alloc, 400.0, [&](double) { return hold(eta_d); },
      [&](const StepLog& l, const control::PidLinear::State&) {
        last = l;
        saturated_steps += l.alloc.saturated ? 1 : 0;
      });
  const Vec6 err = control::world_error(eta_d, plant.state().eta);
  std::printf("linear PID final eta = [%.4f %.4f %.4f %.4f %.4f %.4f], saturated steps %d\n",
              plant.state().eta(0), plant.state().eta(1), plant.state().eta(2), plant.state().eta(3),
              plant.state().eta(4), plant.state().eta(5), saturated_steps);
  EXPECT_LT(err.head<3>().cwiseAbs().maxCoeff(), 0.01);
  EXPECT_LT(err.tail<3>().cwiseAbs().maxCoeff(), 0.005);
  EXPECT_LT(plant.state().nu.norm(), 1e-3);
  print_u("linear PID at [3,4,1,1.57,0,0]", last.alloc.u);
  // Physics, not the report: at φ = 1.57 the net buoyancy (2 N) acts along body y and r_g·W gives a roll
  // moment of 0.02·112.8 N·m, so the horizontal thrusters 1–4 must push sideways and the vertical ones must
  // roll.
  const Vec8 u_hold = static_hold_commands(vp, eta_d);
  print_u("static hold at [3,4,1,1.57,0,0] (alloc of g(eta_d))", u_hold);
  EXPECT_LT((last.alloc.u - u_hold).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT(last.alloc.u.head<4>().cwiseAbs().minCoeff(), 0.005);  // 1–4 do NOT settle to 0
}

TEST(PidPlant, BothPidsReachOneOneTwoWithTheReportsVerticalThrust) {
  const control::VehicleParams vp = control::bluerov2_heavy_defaults();
  const Allocator alloc(vp);
  const Vec6 eta_d = (Vec6() << 1, 1, 2, 0, 0, 0).finished();
  Vec8 expect_u = Vec8::Zero();
  expect_u << 0, 0, 0, 0, -0.0125, 0.0125, 0.0125, -0.0125;  // report: 2 N down over 4 × 40 N thrusters
  auto check = [&](const auto& c, const char* name, double duration_s, double tol_angle, double tol_u) {
    host_sim::Plant plant(vp, kPlantDt);
    StepLog last{};
    run_loop(
        c, plant, alloc, duration_s, [&](double) { return hold(eta_d); },
        [&](const StepLog& l, const auto&) { last = l; });
    const Vec6 err = eta_d - plant.state().eta;
    EXPECT_LT(err.head<3>().cwiseAbs().maxCoeff(), 0.01) << name;
    EXPECT_LT(err.tail<3>().cwiseAbs().maxCoeff(), tol_angle) << name;
    EXPECT_LT((last.alloc.u - expect_u).cwiseAbs().maxCoeff(), tol_u) << name;
    print_u(name, last.alloc.u);
  };
  const std::string dir = std::string(ROV_SOURCE_DIR) + "/firmware/config/";
  check(control::PidLinear(firmware::config::load_pid_config(dir + "pid_linear.toml").linear()),
        "linear PID at [1,1,2,0,0,0]", 300.0, 1e-4, 2e-5);
  // The report's K_I = 0.001 integrates the transient's large errors and then needs K_P/K_I ≈ 300–1000 s to
  // bleed them off: after 120 s small attitude offsets (< 0.01 rad) remain and u is within 1e-3 of ∓0.0125.
  const control::PidModelBasedParams mb =
      firmware::config::load_pid_config(dir + "pid_model_based.toml").model_based();
  check(control::PidModelBased(mb, vp), "model-based PID at [1,1,2,0,0,0]", 120.0, 0.01, 1e-3);
  // Without that integral the model alone holds the vehicle exactly where it should.
  control::PidModelBasedParams mb0 = mb;
  mb0.pid.ki.setZero();
  check(control::PidModelBased(mb0, vp), "model-based PID (K_I = 0) at [1,1,2,0,0,0]", 60.0, 1e-6, 1e-6);
}

/// A smooth trajectory in surge, sway, heave and yaw with consistent ν_d = J⁻¹(η_d)η̇_d and ν̇_d.
struct Trajectory {
  static Vec6 eta(double t) {
    return (Vec6() << 0.5 * std::sin(0.3 * t), 0.3 * std::sin(0.2 * t), 1.0 + 0.4 * std::sin(0.25 * t), 0.0,
            0.0, 0.5 * std::sin(0.15 * t))
        .finished();
  }
  static Vec6 eta_dot(double t) {
    return (Vec6() << 0.15 * std::cos(0.3 * t), 0.06 * std::cos(0.2 * t), 0.1 * std::cos(0.25 * t), 0.0, 0.0,
            0.075 * std::cos(0.15 * t))
        .finished();
  }
  static Vec6 nu(double t) {
    const Vec6 e = eta(t);
    return control::jacobian(e).j.inverse() * eta_dot(t);
  }
  static Setpoint at(double t) {
    Setpoint sp;
    sp.eta_d = eta(t);
    sp.nu_d = nu(t);
    constexpr double h = 1e-5;
    sp.nu_dot_d = (nu(t + h) - nu(t - h)) / (2.0 * h);
    return sp;
  }
};

TEST(PidPlant, ModelBasedWithAPerfectModelTracksWithThePidPartNearZero) {
  const control::VehicleParams vp = control::bluerov2_heavy_defaults();
  host_sim::Plant plant(vp, kPlantDt);
  plant.set_state(Trajectory::eta(0.0), Trajectory::nu(0.0));
  const Allocator alloc(vp);
  const control::PidModelBased c(control::report_pid_model_based_params(), vp);
  double max_pid = 0, max_model = 0, max_err = 0;
  run_loop(
      c, plant, alloc, 60.0, Trajectory::at, [&](const StepLog& l, const control::PidModelBased::State& s) {
        max_pid = std::max(max_pid, s.tau_pid.cwiseAbs().maxCoeff());
        max_model = std::max(max_model, (s.tau_model - control::Model(vp).g(l.eta)).cwiseAbs().maxCoeff());
        max_err = std::max(max_err, (Trajectory::eta(l.t_s) - l.eta).cwiseAbs().maxCoeff());
        EXPECT_FALSE(l.alloc.saturated);
      });
  std::printf("perfect model: max |tau_pid| = %.3g, max |tau_model - g| = %.3g, max tracking error = %.3g\n",
              max_pid, max_model, max_err);
  EXPECT_LT(max_err, 2e-3);
  EXPECT_LT(max_pid, 0.01 * max_model);  // the model does the work; the PID only corrects sampling effects
}

TEST(PidPlant, ModelBasedWithATwentyPercentWrongModelStillConverges) {
  const control::VehicleParams truth = control::bluerov2_heavy_defaults();
  for (double f : {1.2, 0.8}) {
    control::VehicleParams model = truth;  // the controller's belief: mass and damping 20 % off
    model.mass_kg *= f;
    model.inertia_kgm2 *= f;
    model.added_mass *= f;
    model.linear_damping /= f;
    model.quadratic_damping /= f;
    host_sim::Plant plant(truth, kPlantDt);
    const Allocator alloc(truth);
    const control::PidModelBased c(control::report_pid_model_based_params(), model);
    // Set-point hold ...
    const Vec6 eta_d = (Vec6() << 1, 1, 2, 0, 0, 0).finished();
    run_loop(
        c, plant, alloc, 90.0, [&](double) { return hold(eta_d); }, [](const StepLog&, const auto&) {});
    // Within 1 cm / 0.01 rad: what is left is the transient's integral (K_I = 0.001), as with the right
    // model.
    EXPECT_LT((eta_d - plant.state().eta).cwiseAbs().maxCoeff(), 0.012) << f;
    EXPECT_LT(plant.state().nu.norm(), 1e-3) << f;
    // ... and the trajectory: the tracking error stays bounded (it does not grow) though τ_m is 20 % wrong;
    // the report's small corrective gains cannot make it as small as with the right model.
    host_sim::Plant p2(truth, kPlantDt);
    p2.set_state(Trajectory::eta(0.0), Trajectory::nu(0.0));
    double mid_err = 0, late_err = 0, max_pid = 0;
    run_loop(c, p2, alloc, 120.0, Trajectory::at,
             [&](const StepLog& l, const control::PidModelBased::State& s) {
               const double e = (Trajectory::eta(l.t_s) - l.eta).cwiseAbs().maxCoeff();
               if (l.t_s > 30.0 && l.t_s <= 75.0) mid_err = std::max(mid_err, e);
               if (l.t_s > 75.0) late_err = std::max(late_err, e);
               max_pid = std::max(max_pid, s.tau_pid.cwiseAbs().maxCoeff());
             });
    std::printf("model x%.1f: tracking error 30-75 s %.3g, 75-120 s %.3g, max |tau_pid| %.3g\n", f, mid_err,
                late_err, max_pid);
    EXPECT_LT(late_err, 0.15) << f;
    EXPECT_LT(late_err, 1.2 * mid_err) << f;
  }
}

TEST(PidPlant, ModelBasedWithAKnownCurrentHoldsPosition) {
  const control::VehicleParams vp = control::bluerov2_heavy_defaults();
  host_sim::Plant plant(vp, kPlantDt);
  const Vec3 current(0.2, -0.1, 0.0);
  plant.set_current(current);
  const Allocator alloc(vp);
  const control::PidModelBased c(control::report_pid_model_based_params(), vp);
  const Vec6 eta_d = (Vec6() << 1, 1, 2, 0, 0, 0.5).finished();
  run_loop(
      c, plant, alloc, 90.0, [&](double) { return hold(eta_d); }, [](const StepLog&, const auto&) {},
      current);
  EXPECT_LT((eta_d - plant.state().eta).cwiseAbs().maxCoeff(), 0.01);
}

TEST(PidPlant, ZieglerNicholsOnOneRovDofFindsAFiniteUltimateGainThatLagLowers) {
  const control::VehicleParams vp = control::bluerov2_heavy_defaults();
  control::tuning::DofExperimentOptions o;
  o.dof = control::kYaw;
  o.hold = control::report_pid_linear_params().pid;
  control::tuning::ZnSearchOptions so;
  so.kp_min = 0.1;
  so.rel_tol = 1e-3;
  auto search = [&] {
    return control::tuning::find_ultimate_gain(
        [&](double k) { return control::tuning::run_dof_experiment<host_sim::Plant>(vp, o, k); }, so);
  };
  const control::tuning::ZnResult no_lag = search();
  ASSERT_TRUE(no_lag.found) << no_lag.reason;
  EXPECT_FALSE(no_lag.saturated);
  o.thruster_lag_s = 0.05;
  const control::tuning::ZnResult lag = search();
  ASSERT_TRUE(lag.found) << lag.reason;
  std::printf("yaw: K_U %.4g T_U %.4g s (no lag), K_U %.4g T_U %.4g s (50 ms lag)\n", no_lag.ku, no_lag.tu_s,
              lag.ku, lag.tu_s);
  // Sample-and-hold alone: the yaw inertia 0.28 kg m² with a 10 ms hold reaches −180° near 7–8 rad/s.
  EXPECT_GT(no_lag.ku, 5.0);
  EXPECT_LT(no_lag.ku, 50.0);
  EXPECT_LT(lag.ku, 0.7 * no_lag.ku);  // more phase lag, lower K_U, longer T_U
  EXPECT_GT(lag.tu_s, no_lag.tu_s);
  // Just below K_U the loop is stable, just above it is not: the bracket is real.
  const auto below = control::tuning::analyse_oscillation(
      control::tuning::run_dof_experiment<host_sim::Plant>(vp, o, 0.95 * lag.ku));
  const auto above = control::tuning::analyse_oscillation(
      control::tuning::run_dof_experiment<host_sim::Plant>(vp, o, 1.05 * lag.ku));
  EXPECT_NE(below.kind, control::tuning::OscillationKind::kGrowing);
  EXPECT_EQ(above.kind, control::tuning::OscillationKind::kGrowing);
}

}  // namespace
