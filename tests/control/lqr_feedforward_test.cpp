// LQR/LQI along a moving reference: the feed-forward τ_ff makes the controller's own model follow the
// reference exactly when the vehicle is on it (no feedback needed), and vanishes for a set-point hold.
#include <gtest/gtest.h>

#include "control/lqr/lqr.hpp"
#include "control/lqr/lqr_design.hpp"

namespace control {
namespace {

LqrGains gains() {
  const Model m(bluerov2_heavy_defaults());
  LqrWeights w;
  w.q = Eigen::VectorXd::Constant(12, 10.0).asDiagonal();
  w.r = Mat6::Identity() * 0.01;
  w.q_integral = Mat6::Identity() * 2.0;
  return pack_gains({design_lqr_point(m, 0.0, 0.0, w)}, Vec6::Constant(0.5));
}

Setpoint moving() {
  Setpoint sp;
  sp.eta_d << 1.0, -0.5, 2.0, 0.05, -0.02, 0.7;
  sp.nu_d << 0.6, -0.3, 0.2, 0.05, -0.04, 0.3;
  sp.nu_dot_d << 0.4, 0.2, -0.3, 0.1, 0.05, -0.2;
  return sp;
}

TEST(LqrFeedForward, OnTheReferenceTheModelFollowsItExactly) {
  const Model m(bluerov2_heavy_defaults());
  const Setpoint sp = moving();
  ControlInput in;
  in.state.eta = sp.eta_d;
  in.state.nu = sp.nu_d;
  Lqr lqr(gains(), bluerov2_heavy_defaults());
  Lqi lqi(gains(), bluerov2_heavy_defaults());
  for (const Wrench& tau : {lqr.step(sp, in).tau, lqi.step(sp, in).tau})
    EXPECT_LT((m.nu_dot(sp.eta_d, sp.nu_d, tau) - sp.nu_dot_d).norm(), 1e-9) << tau.transpose();
}

TEST(LqrFeedForward, IsZeroForAHoldAndRefusesNonFiniteAcceleration) {
  const Model m(bluerov2_heavy_defaults());
  Setpoint sp;
  sp.eta_d << 1.0, 2.0, 1.0, 0.0, 0.0, 0.0;
  ControlInput in;
  in.state.eta = sp.eta_d;
  Lqr lqr(gains(), bluerov2_heavy_defaults());
  EXPECT_LT((lqr.step(sp, in).tau - m.g(sp.eta_d)).norm(), 1e-12);
  sp.nu_dot_d(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(lqr.step(sp, in).valid);
}

}  // namespace
}  // namespace control
