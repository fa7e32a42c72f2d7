// Model-based PID: the predictive force is the inverse dynamics of its own model on the virtual reference.
#include <gtest/gtest.h>

#include "control/model/model.hpp"
#include "control/pid/pid_model_based.hpp"

namespace {

using control::ControlInput;
using control::PidModelBased;
using control::Setpoint;
using control::Vec6;

TEST(PidModelBased, OnTheReferenceThePredictiveForceIsTheModelsInverseDynamics) {
  const control::VehicleParams vp = control::bluerov2_heavy_defaults();
  const PidModelBased c(control::report_pid_model_based_params(), vp);
  Setpoint sp;
  sp.eta_d << 1.0, 2.0, 3.0, 0.2, -0.1, 0.7;
  sp.nu_d << 0.3, -0.1, 0.2, 0.05, 0.02, -0.1;
  sp.nu_dot_d << 0.1, 0.05, -0.2, 0.01, 0.0, 0.03;
  ControlInput in;
  in.state.eta = sp.eta_d;  // on the trajectory: e_b = 0, ν = ν_d  ⇒  ν_ρ = ν, ν̇_ρ = ν̇_d
  in.state.nu = sp.nu_d;
  in.current_ned_mps = control::Vec3(0.2, -0.1, 0.05);
  PidModelBased::State s;
  c.reset(s, in, sp);
  const control::ControlOutput out = c.step(in, sp, s);
  ASSERT_TRUE(out.valid);
  EXPECT_LT(s.tau_pid.norm(), 1e-12);
  // Applied to the same model, τ produces exactly the desired acceleration.
  const control::Model m(vp);
  const Vec6 nu_dot = m.nu_dot(in.state.eta, in.state.nu, out.tau, in.current_ned_mps);
  EXPECT_LT((nu_dot - sp.nu_dot_d).norm(), 1e-10);
}

TEST(PidModelBased, VirtualReferenceAddsLambdaTimesBodyError) {
  control::PidModelBasedParams p;  // no PID part: only τ_m
  p.lambda_per_s = Vec6::Constant(0.5);
  control::VehicleParams vp = control::bluerov2_heavy_defaults();
  const PidModelBased c(p, vp);
  Setpoint sp;
  sp.eta_d << 1.0, 0, 0, 0, 0, 0;
  ControlInput in;
  PidModelBased::State s;
  c.reset(s, in, sp);
  (void)c.step(in, sp, s);
  // At rest, level, e_b = [1 0 0 0 0 0]: ν_ρ = [0.5 0 …], ν̇_ρ = 0 ⇒ τ_m = C_A(ν_ρ)ν_ρ + D(ν_ρ)ν_ρ + g.
  const control::Model m(vp);
  const Vec6 nu_r = (Vec6() << 0.5, 0, 0, 0, 0, 0).finished();
  const Vec6 expect = m.C_a(nu_r) * nu_r + m.damping_force(nu_r) + m.g(in.state.eta);
  EXPECT_LT((s.tau_model - expect).norm(), 1e-12);
  EXPECT_NEAR(s.tau_model(0), 4.03 * 0.5 + 18.18 * 0.25, 1e-12);
  EXPECT_NEAR(s.tau_model(2), 2.0, 1e-12);  // W − B = −2 N: push down against the net buoyancy
}

TEST(PidModelBased, NonFiniteInputIsRejected) {
  const PidModelBased c(control::report_pid_model_based_params(), control::bluerov2_heavy_defaults());
  Setpoint sp;
  ControlInput in;
  PidModelBased::State s;
  c.reset(s, in, sp);
  in.current_ned_mps.x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(c.step(in, sp, s).valid);
}

}  // namespace
