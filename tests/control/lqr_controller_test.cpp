#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/lqr/lqr.hpp"
#include "control/lqr/lqr_design.hpp"
#include "control/model/kinematics.hpp"

namespace control {
namespace {

LqrGains test_gains(bool two_points = false) {
  const Model m(bluerov2_heavy_defaults());
  LqrWeights w;
  w.q = (Eigen::VectorXd(12) << 10, 20, 30, 20, 20, 10, 1, 1, 1, 1, 1, 1).finished().asDiagonal();
  w.r = Mat6::Identity() * 0.01;
  w.q_integral = Mat6::Identity() * 2.0;
  std::vector<LqrPointDesign> d{design_lqr_point(m, 0.0, 0.0, w)};
  if (two_points) d.push_back(design_lqr_point(m, 1.2, 0.0, w));
  return pack_gains(d, Vec6::Constant(0.5));
}

TEST(LqrController, AtTheSetPointItOutputsTheTrim) {
  const LqrGains g = test_gains();
  Lqr c(g, bluerov2_heavy_defaults());
  const Model m(bluerov2_heavy_defaults());
  Setpoint sp;
  sp.eta_d << 1, 2, 3, 0.2, -0.1, 2.0;
  ControlInput in;
  in.state.eta = sp.eta_d;
  const ControlOutput out = c.step(sp, in);
  ASSERT_TRUE(out.valid);
  EXPECT_LT((out.tau - m.g(sp.eta_d)).norm(), 1e-12);
}

TEST(LqrController, IsTheDesignedLinearLaw) {
  const LqrGains g = test_gains();
  Lqr c(g, bluerov2_heavy_defaults());
  const Model m(bluerov2_heavy_defaults());
  Setpoint sp;
  sp.eta_d << 0.5, -0.3, 1.0, 0.0, 0.0, 0.0;
  ControlInput in;
  in.state.eta << 0.6, -0.1, 0.8, 0.05, -0.02, 0.1;
  in.state.nu << 0.1, 0.0, -0.05, 0.01, 0.0, 0.02;
  Vec12 dx;
  dx << in.state.eta - sp.eta_d, in.state.nu;
  EXPECT_LT((c.step(sp, in).tau - (m.g(sp.eta_d) - g.points[0].k * dx)).norm(), 1e-12);
}

TEST(LqrController, WrapsAngleErrors) {
  const LqrGains g = test_gains();
  Lqr c(g, bluerov2_heavy_defaults());
  Setpoint sp;
  sp.eta_d(kYaw) = -3.1;
  ControlInput in;
  in.state.eta(kYaw) = 3.1;  // 0.083 rad short of the set-point across ±π, not 6.2 rad past it
  const Wrench t1 = c.step(sp, in).tau;
  Lqr c2(g, bluerov2_heavy_defaults());
  Setpoint sp2;
  sp2.eta_d(kYaw) = 0.0;
  ControlInput in2;
  in2.state.eta(kYaw) = 6.2 - 2.0 * std::numbers::pi;
  const Wrench t2 = c2.step(sp2, in2).tau;
  EXPECT_LT((t1 - t2).norm(), 1e-9);
  EXPECT_GT(t1(kYaw), 0.0);
  EXPECT_LT(std::abs(t1(kYaw)), 5.0);  // K_ψ·0.083 rad, not K_ψ·6.2 rad
}

TEST(LqrController, PositionErrorIsTakenInTheSetPointHeadingFrame) {
  const LqrGains g = test_gains();
  Setpoint north, east;
  north.eta_d(kYaw) = 0.0;
  east.eta_d(kYaw) = std::numbers::pi / 2;
  ControlInput a, b;
  a.state.eta << 0.0, -0.4, 0.0, 0.0, 0.0, 0.0;                  // 0.4 m to port of a north-facing set-point
  b.state.eta << 0.4, 0.0, 0.0, 0.0, 0.0, std::numbers::pi / 2;  // 0.4 m to port of an east-facing one
  Lqr ca(g, bluerov2_heavy_defaults()), cb(g, bluerov2_heavy_defaults());
  const Wrench ta = ca.step(north, a).tau, tb = cb.step(east, b).tau;
  EXPECT_LT((ta - tb).norm(), 1e-9) << ta.transpose() << " vs " << tb.transpose();
  EXPECT_GT(ta(kSway), 1.0);  // pushes to starboard
}

TEST(LqrController, PicksTheNearestDesignPoint) {
  const LqrGains g = test_gains(true);
  Lqr c(g, bluerov2_heavy_defaults());
  Setpoint sp;
  ControlInput in;
  (void)c.step(sp, in);
  EXPECT_EQ(c.active_point(), 0);
  sp.eta_d(kRoll) = 1.0;
  (void)c.step(sp, in);
  EXPECT_EQ(c.active_point(), 1);
}

TEST(LqrController, RefusesNonFiniteInput) {
  const LqrGains g = test_gains();
  Lqr c(g, bluerov2_heavy_defaults());
  Lqi i(g, bluerov2_heavy_defaults());
  Setpoint sp;
  ControlInput in;
  in.state.nu(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(c.step(sp, in).valid);
  EXPECT_FALSE(i.step(sp, in).valid);
  in.state.nu(2) = 0.0;
  in.state.health.attitude_valid = false;
  EXPECT_FALSE(c.step(sp, in).valid);
  LqrGains empty;
  Lqr e(empty, bluerov2_heavy_defaults());
  in.state.health.attitude_valid = true;
  EXPECT_FALSE(e.step(sp, in).valid);
}

TEST(LqrController, LqiIntegratesFreezesWhenSaturatedAndClamps) {
  const LqrGains g = test_gains();
  Lqi c(g, bluerov2_heavy_defaults());
  Setpoint sp;
  ControlInput in;
  in.dt_s = 0.1;
  in.state.eta(kHeave) = 0.2;
  (void)c.step(sp, in);
  EXPECT_NEAR(c.integral()(kHeave), 0.02, 1e-15);
  in.saturated = true;
  for (int k = 0; k < 10; ++k) (void)c.step(sp, in);
  EXPECT_NEAR(c.integral()(kHeave), 0.02, 1e-15);  // frozen while the thrusters are at their limit
  in.saturated = false;
  for (int k = 0; k < 1000; ++k) (void)c.step(sp, in);
  EXPECT_NEAR(c.integral()(kHeave), 0.5, 1e-15);  // clamped at integral_limit
  // The integral acts: with ξ at the clamp the heave force is larger than LQR's.
  Lqr l(g, bluerov2_heavy_defaults());
  EXPECT_NE(c.step(sp, in).tau(kHeave), l.step(sp, in).tau(kHeave));
  c.reset();
  EXPECT_EQ(c.integral(), Vec6::Zero());
}

TEST(LqrController, LqiCarriesTheIntegralIntoANewHeadingFrame) {
  const LqrGains g = test_gains();
  Lqi c(g, bluerov2_heavy_defaults());
  Setpoint sp;
  ControlInput in;
  in.dt_s = 0.1;
  in.state.eta(kSurge) = 1.0;  // 1 m north of a north-facing set-point: a surge error
  (void)c.step(sp, in);
  EXPECT_NEAR(c.integral()(kSurge), 0.1, 1e-12);
  in.dt_s = 0.0;
  sp.eta_d(kYaw) = std::numbers::pi / 2;  // face east: that error is now to port
  (void)c.step(sp, in);
  EXPECT_NEAR(c.integral()(kSurge), 0.0, 1e-12);
  EXPECT_NEAR(c.integral()(kSway), -0.1, 1e-12);
}

}  // namespace
}  // namespace control
