// Linear PID and the shared PID part: anti-windup, derivative filter and source, angle wrapping, e_b = Jᵀe,
// bumpless enable, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/model/kinematics.hpp"
#include "control/pid/pid_linear.hpp"

namespace {

using control::ControlInput;
using control::PidLinear;
using control::PidLinearParams;
using control::Setpoint;
using control::Vec6;

PidLinearParams p_only(const Vec6& kp) {
  PidLinearParams p;
  p.pid.kp = kp;
  return p;
}

ControlInput input_at(const Vec6& eta, double dt = 0.01) {
  ControlInput in;
  in.state.eta = eta;
  in.dt_s = dt;
  return in;
}

TEST(PidLinear, BodyErrorIsJacobianTransposeTimesWorldErrorForARotatedVehicle) {
  const Vec6 kp = (Vec6() << 3, 3, 3, 4, 4, 2).finished();
  const PidLinear pid(p_only(kp));
  const Vec6 eta = (Vec6() << 0.5, -1.0, 2.0, 0.4, -0.3, 1.2).finished();
  Setpoint sp;
  sp.eta_d << 3.0, 4.0, 1.0, 1.57, 0.1, -0.5;
  ControlInput in = input_at(eta);
  PidLinear::State s;
  pid.reset(s, in, sp);
  const control::ControlOutput out = pid.step(in, sp, s);
  ASSERT_TRUE(out.valid);
  const Vec6 e = sp.eta_d - eta;  // no angle wraps here
  const Vec6 e_b = control::jacobian(eta).j.transpose() * e;
  EXPECT_LT((s.e_b - e_b).norm(), 1e-12);
  EXPECT_LT((out.tau - kp.cwiseProduct(e_b)).norm(), 1e-12);
  // A rotated vehicle really does see a different error than the world one (the test is not trivially true).
  EXPECT_GT((e_b - e).norm(), 0.5);
}

TEST(PidCore, BodyErrorMapEqualsJacobianIncludingNearTheSingularity) {
  for (double theta : {0.0, 0.7, -1.2, 1.5705, -1.5707, 1.5708}) {
    const Vec6 eta = (Vec6() << 0, 0, 0, -2.0, theta, 2.9).finished();
    const control::BodyErrorMap m = control::body_error_map(eta);
    const control::Jacobian j = control::jacobian(eta);
    EXPECT_LT((m.r - j.j.topLeftCorner<3, 3>()).norm(), 1e-12) << theta;
    EXPECT_LT((m.t - j.j.bottomRightCorner<3, 3>()).norm(), 1e-9 * j.j.norm()) << theta;
    EXPECT_EQ(m.singular, j.singular) << theta;
  }
}

TEST(PidLinear, AntiWindupIntegratorFrozenWhileSaturatedAndClamped) {
  PidLinearParams p;
  p.pid.ki = Vec6::Constant(1.0);
  p.pid.integrator_limit = Vec6::Constant(0.5);
  const PidLinear pid(p);
  Setpoint sp;
  sp.eta_d << 1.0, 0, 0, 0, 0, 0;
  ControlInput in = input_at(Vec6::Zero());
  PidLinear::State s;
  pid.reset(s, in, sp);
  for (int k = 0; k < 10; ++k) (void)pid.step(in, sp, s);
  const double i_before = s.core.integral(0);
  EXPECT_NEAR(i_before, 10 * 0.01 * 1.0, 1e-12);
  in.saturated = true;
  for (int k = 0; k < 1000; ++k) {
    const control::ControlOutput out = pid.step(in, sp, s);
    EXPECT_EQ(out.tau(0), i_before);  // P and D are zero here: the output is the frozen integral
  }
  EXPECT_EQ(s.core.integral(0), i_before);
  in.saturated = false;
  for (int k = 0; k < 1000; ++k) (void)pid.step(in, sp, s);
  EXPECT_DOUBLE_EQ(s.core.integral(0), 0.5);  // grows again, up to the limit and no further
  sp.eta_d(0) = -1.0;
  for (int k = 0; k < 1000; ++k) (void)pid.step(in, sp, s);
  EXPECT_DOUBLE_EQ(s.core.integral(0), -0.5);
}

TEST(PidLinear, DerivativeFilterIsFirstOrderWithTheConfiguredCutoff) {
  PidLinearParams p;
  p.pid.kd = Vec6::Constant(1.0);
  p.pid.derivative_cutoff_hz = 2.0;
  const PidLinear pid(p);
  const double dt = 0.01, v = 0.3;  // the vehicle moves at 0.3 m/s in x; set-point held at 0
  const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * 2.0 * dt);
  Setpoint sp;
  ControlInput in = input_at(Vec6::Zero(), dt);
  PidLinear::State s;
  pid.reset(s, in, sp);
  (void)pid.step(in, sp, s);  // the enable sample itself (ė_b = 0), as the loop does
  for (int k = 1; k <= 50; ++k) {
    in.state.eta(0) = v * dt * k;
    (void)pid.step(in, sp, s);
    // ė_b = −v from the first sample on; the filter's step response is 1 − (1 − α)^k.
    EXPECT_NEAR(s.core.derivative(0), -v * (1.0 - std::pow(1.0 - alpha, k)), 1e-12) << k;
  }
  // Measurement noise at the Nyquist frequency: unfiltered D would pass it at full gain.
  PidLinearParams pu = p;
  pu.pid.derivative_cutoff_hz = 0.0;
  const PidLinear raw(pu);
  PidLinear::State sf, sr;
  in.state.eta.setZero();
  pid.reset(sf, in, sp);
  raw.reset(sr, in, sp);
  double peak_f = 0, peak_r = 0;
  for (int k = 1; k <= 400; ++k) {
    in.state.eta(0) = (k % 2 ? 1e-3 : -1e-3);
    const double tf = pid.step(in, sp, sf).tau(0), tr = raw.step(in, sp, sr).tau(0);
    if (k > 200) peak_f = std::max(peak_f, std::abs(tf)), peak_r = std::max(peak_r, std::abs(tr));
  }
  EXPECT_NEAR(peak_r, 2e-3 / dt, 1e-9);
  EXPECT_LT(peak_f, 0.08 * peak_r);  // |H(e^{jπ})| = α/(2 − α) ≈ 0.067 at 2 Hz / 100 Hz
}

TEST(PidLinear, DerivativeOnMeasurementHasNoSetpointKickDerivativeOnErrorHas) {
  PidLinearParams p;
  p.pid.kd = Vec6::Constant(1.0);
  const PidLinear on_meas(p);
  p.pid.derivative_source = control::DerivativeSource::kError;
  const PidLinear on_err(p);
  Setpoint sp;
  ControlInput in = input_at(Vec6::Zero());
  PidLinear::State sm, se;
  on_meas.reset(sm, in, sp);
  on_err.reset(se, in, sp);
  (void)on_meas.step(in, sp, sm);
  (void)on_err.step(in, sp, se);
  sp.eta_d << 1.0, 0, 0, 0, 0, 0.5;  // set-point step
  EXPECT_EQ(on_meas.step(in, sp, sm).tau.norm(), 0.0);
  const control::ControlOutput ke = on_err.step(in, sp, se);
  EXPECT_NEAR(ke.tau(0), 1.0 / 0.01, 1e-9);
  EXPECT_NEAR(ke.tau(5), 0.5 / 0.01, 1e-9);
}

TEST(PidLinear, AngleErrorWrapsAcrossPi) {
  const Vec6 kp = Vec6::Constant(1.0);
  const PidLinear pid(p_only(kp));
  Setpoint sp;
  sp.eta_d << 0, 0, 0, 0, 0, 3.1;
  ControlInput in = input_at((Vec6() << 0, 0, 0, 0, 0, -3.1).finished());
  PidLinear::State s;
  pid.reset(s, in, sp);
  const double tau_n = pid.step(in, sp, s).tau(5);
  // Shortest way from −3.1 to 3.1 is −0.083 rad through −π, not +6.2 rad.
  EXPECT_NEAR(tau_n, 3.1 - (-3.1) - 2.0 * std::numbers::pi, 1e-12);
  sp.eta_d(3) = -3.0;
  in.state.eta(3) = 3.0;
  (void)pid.step(in, sp, s);
  EXPECT_NEAR(s.e_b(3), 2.0 * std::numbers::pi - 6.0, 1e-9);
}

TEST(PidLinear, DerivativeHasNoSpikeWhenTheVehicleOrTheErrorCrossesPi) {
  for (auto src : {control::DerivativeSource::kMeasurement, control::DerivativeSource::kError}) {
    // ψ_d = 0: vehicle and error cross ±π together; ψ_d = 1: the vehicle at ψ = π, the error at ψ = 1 + π.
    for (double psi_d : {0.0, 1.0}) {
      PidLinearParams p;
      p.pid.kd = Vec6::Constant(1.0);
      p.pid.derivative_source = src;
      const PidLinear pid(p);
      Setpoint sp;
      sp.eta_d(5) = psi_d;
      ControlInput in = input_at(Vec6::Zero());
      double psi = 2.5;
      in.state.eta(5) = psi;
      PidLinear::State s;
      pid.reset(s, in, sp);
      const double r = 0.5;  // rad/s: 2.5 → 4.5 ≡ −1.78 rad over the run
      double peak = 0.0, e_min = 10.0, e_max = -10.0;
      for (int k = 0; k < 400; ++k) {
        psi = control::wrap_angle(psi + r * 0.01);
        in.state.eta(5) = psi;
        (void)pid.step(in, sp, s);
        peak = std::max(peak, std::abs(s.core.derivative(5)));
        e_min = std::min(e_min, s.e_b(5));
        e_max = std::max(e_max, s.e_b(5));
      }
      EXPECT_GT(e_max - e_min, 6.0) << "the error must really have jumped across ±π";
      EXPECT_NEAR(peak, r, 1e-6) << static_cast<int>(src) << " " << psi_d;  // never a 2π/dt spike
    }
  }
}

TEST(PidLinear, ResetIsBumpless) {
  const PidLinear pid(control::report_pid_linear_params());
  Setpoint sp;
  sp.eta_d << 1, 2, 0.5, 0, 0, 0.3;
  ControlInput in = input_at((Vec6() << 0.2, 0.1, 0.0, 0.05, -0.02, 0.1).finished());
  PidLinear::State s;
  // Plain enable: no derivative kick on the first step even though the vehicle is far from the set-point.
  pid.reset(s, in, sp);
  (void)pid.step(in, sp, s);
  EXPECT_EQ(s.core.derivative.norm(), 0.0);
  // Transfer: the first output continues the previous controller's wrench.
  const Vec6 tau_prev = (Vec6() << 4.0, 6.0, 3.0, 0.3, 0.1, 0.5).finished();
  pid.reset_bumpless(s, in, sp, tau_prev);
  const control::ControlOutput out = pid.step(in, sp, s);
  EXPECT_LT((out.tau - tau_prev).cwiseAbs().maxCoeff(), 0.05);
}

TEST(PidLinear, NonFiniteInputIsRejectedAndStateKept) {
  const PidLinear pid(control::report_pid_linear_params());
  Setpoint sp;
  sp.eta_d << 1, 0, 0, 0, 0, 0;
  ControlInput in = input_at(Vec6::Zero());
  PidLinear::State s;
  pid.reset(s, in, sp);
  (void)pid.step(in, sp, s);
  const PidLinear::State before = s;
  ControlInput bad = in;
  bad.state.eta(2) = std::nan("");
  EXPECT_FALSE(pid.step(bad, sp, s).valid);
  bad = in;
  bad.dt_s = 0.0;
  EXPECT_FALSE(pid.step(bad, sp, s).valid);
  EXPECT_EQ(s.core.integral, before.core.integral);
  EXPECT_EQ(s.core.prev_eta, before.core.prev_eta);
}

}  // namespace
