// Closed loop against the nonlinear plant: LQR/LQI + allocation holding set-points, with current, buoyancy
// error and single thruster failures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "control/allocation/allocator.hpp"
#include "control/lqr/lqr.hpp"
#include "firmware/configio/lqr_config.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "tests/support/alloc_counter.hpp"
#include "host_sim/plant.hpp"

namespace {

using namespace control;

LqrGains default_gains() {
  const firmware::config::TomlDoc doc =
      firmware::config::TomlDoc::load(std::string(ROV_SOURCE_DIR) + "/firmware/config/lqi_default.toml");
  const auto cfg = firmware::config::parse_lqr_config(doc);
  return pack_gains(firmware::config::design_lqr(bluerov2_heavy_defaults(), cfg, doc), cfg.integral_limit);
}

std::string fmt(const Vec6& v) {
  char b[160];
  std::snprintf(b, sizeof b, "[%.2e %.2e %.2e %.2e %.2e %.2e]", v(0), v(1), v(2), v(3), v(4), v(5));
  return b;
}

struct SimRun {
  Vec6 final_error = Vec6::Zero();
  double max_u = 0.0;
  bool finite = true;
};

// Controller at 100 Hz on a 100 Hz RK4 plant; `failed` thrusters are dead in the plant and masked in the
// allocator.
template <typename Ctl>
SimRun simulate(Ctl& ctl, const VehicleParams& truth, const Vec6& eta0, const Setpoint& sp, double duration_s,
                FailureMask failed = 0, const Vec3& current = Vec3::Zero()) {
  host_sim::Plant plant(truth, 0.01);
  plant.set_state(eta0, Vec6::Zero());
  plant.set_current(current);
  Allocator alloc(bluerov2_heavy_defaults());
  EXPECT_TRUE(alloc.set_failure_mask(failed));
  ControlInput in;
  in.dt_s = 0.01;
  SimRun run;
  const int steps = static_cast<int>(duration_s / 0.01);
  for (int k = 0; k < steps; ++k) {
    in.state.eta = plant.state().eta;
    in.state.nu = plant.state().nu;
    const ControlOutput out = ctl.step(sp, in);
    if (!out.valid || !out.tau.allFinite()) {
      run.finite = false;
      break;
    }
    const AllocationResult a = alloc.allocate(out.tau);
    in.saturated = a.saturated;
    ThrusterCommands u = a.u;
    for (int i = 0; i < kThrusters; ++i)
      if (failed & (1u << i)) u(i) = 0.0;  // the dead thruster produces nothing whatever it is told
    run.max_u = std::max(run.max_u, u.cwiseAbs().maxCoeff());
    plant.set_commands(u);
    plant.step();
  }
  run.final_error = plant.state().eta - sp.eta_d;
  for (int i = 3; i < 6; ++i) run.final_error(i) = wrap_angle(run.final_error(i));
  return run;
}

TEST(LqrSim, LqiRemovesTheSteadyStateErrorThatLqrLeaves) {
  const LqrGains g = default_gains();
  VehicleParams truth = bluerov2_heavy_defaults();
  truth.buoyancy_n += 3.0;  // the model believes 2 N net buoyancy, the water says 5 N
  const Vec3 current(0.2, -0.15, 0.0);
  Setpoint sp;
  sp.eta_d << 1.0, -1.0, 2.0, 0.0, 0.0, 0.5;
  Lqr lqr(g, bluerov2_heavy_defaults());
  Lqi lqi(g, bluerov2_heavy_defaults());
  const SimRun a = simulate(lqr, truth, Vec6::Zero(), sp, 120.0, 0, current);
  const SimRun b = simulate(lqi, truth, Vec6::Zero(), sp, 120.0, 0, current);
  ASSERT_TRUE(a.finite && b.finite);
  std::printf("LQR final pose error %s\nLQI final pose error %s\n", fmt(a.final_error).c_str(),
              fmt(b.final_error).c_str());
  EXPECT_GT(a.final_error.head<3>().norm(), 0.03) << "LQR error " << a.final_error.transpose();
  EXPECT_LT(b.final_error.head<3>().norm(), 1e-3) << "LQI error " << b.final_error.transpose();
  EXPECT_LT(b.final_error.tail<3>().cwiseAbs().maxCoeff(), 1e-3) << "LQI error " << b.final_error.transpose();
}

TEST(LqrSim, EverySingleFailureStillHoldsAllSixDof) {
  const LqrGains g = default_gains();
  Setpoint sp;
  sp.eta_d << 0.0, 0.0, 1.0, 0.0, 0.0, 0.0;
  const Vec6 eta0 = (Vec6() << 0.5, -0.5, 0.5, 0.15, -0.15, 0.4).finished();
  for (int f = 0; f < kThrusters; ++f) {
    Lqi lqi(g, bluerov2_heavy_defaults());
    const SimRun r =
        simulate(lqi, bluerov2_heavy_defaults(), eta0, sp, 60.0, static_cast<FailureMask>(1u << f));
    ASSERT_TRUE(r.finite) << "thruster " << f + 1;
    EXPECT_LT(r.final_error.cwiseAbs().maxCoeff(), 0.01)
        << "thruster " << f + 1 << " failed: error " << r.final_error.transpose();
    EXPECT_LE(r.max_u, 1.0);
  }
}

TEST(LqrSim, LargeStepSaturatesWithoutWindupAndSettles) {
  const LqrGains g = default_gains();
  Setpoint sp;
  sp.eta_d << 8.0, 6.0, 4.0, 0.0, 0.0, 2.5;
  Lqi lqi(g, bluerov2_heavy_defaults());
  const SimRun r = simulate(lqi, bluerov2_heavy_defaults(), Vec6::Zero(), sp, 90.0);
  ASSERT_TRUE(r.finite);
  EXPECT_NEAR(r.max_u, 1.0, 1e-9);  // it did saturate
  EXPECT_LT(r.final_error.cwiseAbs().maxCoeff(), 0.01) << r.final_error.transpose();
}

TEST(LqrSim, RollSetPointFarFromZeroUsesItsOwnDesignPoint) {
  const LqrGains g = default_gains();
  Setpoint sp;
  sp.eta_d << 0.0, 0.0, 1.0, 1.571, 0.0, 0.0;  // the report's φ_d = 1.57
  Lqi lqi(g, bluerov2_heavy_defaults());
  const SimRun r = simulate(lqi, bluerov2_heavy_defaults(), Vec6::Zero(), sp, 60.0);
  ASSERT_TRUE(r.finite);
  EXPECT_NEAR(g.points[static_cast<std::size_t>(lqi.active_point())].roll_rad, 1.571, 1e-12);
  EXPECT_LT(r.final_error.cwiseAbs().maxCoeff(), 0.01) << r.final_error.transpose();
}

TEST(LqrSim, StepAllocateAndMaskSwitchAllocateNothing) {
  const LqrGains g = default_gains();
  Lqr lqr(g, bluerov2_heavy_defaults());
  Lqi lqi(g, bluerov2_heavy_defaults());
  Allocator alloc(bluerov2_heavy_defaults());
  Setpoint sp;
  ControlInput in;
  double sum = 0.0;
  firmware::alloc::reset();
  {
    firmware::alloc::CountingScope scope;
    for (int k = 0; k < 1000; ++k) {
      in.state.eta(0) = 0.001 * k;
      sp.eta_d(kRoll) = (k % 200 < 100) ? 0.0 : 1.5;  // set-point changes: trim and design point recomputed
      if (!alloc.set_failure_mask(static_cast<FailureMask>(k % 9 == 8 ? 0 : 1u << (k % 9)))) sum += 1e9;
      const AllocationResult a = alloc.allocate(lqr.step(sp, in).tau + lqi.step(sp, in).tau);
      in.saturated = a.saturated;
      sum += a.u.sum();
    }
  }
  EXPECT_EQ(firmware::alloc::count(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

// The sampled closed-loop check of loaded gains (firmware::config::lqr_gains_stability, 100 Hz zero-order
// hold) against the nonlinear plant at the same rate: the default LQI scaled by 3 passes it (spectral radius
// 0.9955) and holds, scaled by 5 fails it (1.13) and the loop does not settle (it grows into thruster
// saturation).
TEST(LqrSim, TheSampledStabilityCheckAgreesWithThePlant) {
  const VehicleParams p = bluerov2_heavy_defaults();
  Setpoint sp;
  sp.eta_d << 0.0, 0.0, 1.0, 0.0, 0.0, 0.0;
  const Vec6 eta0 = (Vec6() << 0.02, -0.02, 1.02, 0.01, -0.01, 0.01).finished();
  for (double factor : {3.0, 5.0}) {
    LqrGains g = default_gains();
    for (int i = 0; i < g.count; ++i) {
      g.points[static_cast<std::size_t>(i)].k *= factor;
      g.points[static_cast<std::size_t>(i)].k_lqi *= factor;
    }
    double radius = 0.0;
    for (const auto& s : firmware::config::lqr_gains_stability(g, p, 100.0))
      radius = std::max(radius, s.s.spectral_radius());
    Lqi lqi(g, p);
    const SimRun r = simulate(lqi, p, eta0, sp, 20.0);
    const double err = r.finite ? r.final_error.cwiseAbs().maxCoeff() : INFINITY;
    std::printf("K x %g: sampled spectral radius %.4f, final pose error %.3g, max |u| %.3f\n", factor, radius,
                err, r.max_u);
    if (radius < 1.0) {
      EXPECT_LT(err, 1e-3) << "K x " << factor;
    } else {
      EXPECT_GT(err, 1e-2) << "K x " << factor;
      EXPECT_GT(r.max_u, 0.99) << "K x " << factor;  // grown into saturation
    }
  }
}

}  // namespace
