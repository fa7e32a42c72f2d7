#include "control/trajectory/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "control/model/kinematics.hpp"

namespace control {
namespace {

constexpr double kTrajectoryDt = 0.01;

TrajectoryLimits test_limits() {
  TrajectoryLimits l;
  l.max_vel << 1.0, 1.2, 0.8, 0.5, 0.5, 0.6;
  l.max_acc << 1.5, 1.8, 2.0, 1.0, 1.0, 1.2;
  l.max_jerk = l.max_acc / 0.15;  // smoothing window 0.3 s
  return l;
}

struct Sample {
  Setpoint sp;
  Vec6 vel, acc;  // η̇_d, η̈_d
};

std::vector<Sample> run(TrajectoryGenerator& g, double t_s) {
  std::vector<Sample> out;
  for (int k = 0; k < static_cast<int>(std::lround(t_s / kTrajectoryDt)); ++k) {
    Sample s;
    s.sp = g.step(kTrajectoryDt);
    s.vel = g.eta_dot_d();
    s.acc = g.eta_ddot_d();
    out.push_back(s);
  }
  return out;
}

/// Per step, velocity and acceleration change no more than the limits allow (continuity), and stay within
/// them.
void expect_within_limits(const std::vector<Sample>& r, const TrajectoryLimits& l) {
  for (std::size_t k = 1; k < r.size(); ++k)
    for (int i = 0; i < 6; ++i) {
      ASSERT_LE(std::abs(r[k].vel(i)), l.max_vel(i) * (1 + 1e-9)) << "axis " << i << " step " << k;
      ASSERT_LE(std::abs(r[k].acc(i)), l.max_acc(i) * (1 + 1e-9)) << "axis " << i << " step " << k;
      // The box filter's jerk bound is 2 a_max / T_s = j_max.
      ASSERT_LE(std::abs(r[k].acc(i) - r[k - 1].acc(i)) / kTrajectoryDt, l.max_jerk(i) * (1 + 1e-6))
          << "axis " << i << " step " << k;
    }
}

TEST(Trajectory, RestToRestReachesTheTargetMonotoneWithinLimits) {
  TrajectoryGenerator g;
  const TrajectoryLimits l = test_limits();
  ASSERT_TRUE(g.configure(l));
  g.reset(Vec6::Zero(), Vec6::Zero());
  const Vec6 target = (Vec6() << 0.0, 2.0, 0.0, 0.0, 0.0, 0.0).finished();
  g.set_target(target);
  const auto r = run(g, 6.0);
  expect_within_limits(r, l);
  for (std::size_t k = 1; k < r.size(); ++k) {
    EXPECT_GE(r[k].sp.eta_d(1), r[k - 1].sp.eta_d(1) - 1e-12);  // monotone: no overshoot
    EXPECT_LE(r[k].sp.eta_d(1), 2.0 + 1e-12);
  }
  EXPECT_TRUE(g.done());
  EXPECT_NEAR(r.back().sp.eta_d(1), 2.0, 1e-9);
  // Trapezoid 2/1.2 + 1.2/1.8 = 2.33 s, plus the 0.3 s window: arrival within a few samples of 2.63 s.
  std::size_t arrive = 0;
  for (std::size_t k = 0; k < r.size(); ++k)
    if (std::abs(r[k].sp.eta_d(1) - 2.0) > 1e-6) arrive = k + 1;
  EXPECT_NEAR(arrive * kTrajectoryDt, 2.0 / 1.2 + 1.2 / 1.8 + 0.3, 0.05);
}

// A move started from the measured state (sensors mode): the axes it does not change start with the small
// rates the estimate shows (gyro noise, 1 mrad/s). They must come back to their target with the move, not
// drift at that rate for its whole length (the time scaling to the slowest axis left them almost no
// acceleration to stop with).
TEST(Trajectory, ASmallStartRateOnAnAxisTheMoveDoesNotChangeDoesNotDrift) {
  TrajectoryGenerator g;
  const TrajectoryLimits l = test_limits();
  ASSERT_TRUE(g.configure(l));
  const Vec6 rate = (Vec6() << 0.0, 0.0, 0.01, 0.001, -0.001, 0.0).finished();
  g.reset(Vec6::Zero(), rate);
  const Vec6 target = (Vec6() << 0.0, 0.0, 2.0, 0.0, 0.0, 0.0).finished();
  g.set_target(target);
  const auto r = run(g, 15.0);
  expect_within_limits(r, l);
  double worst_roll = 0.0, worst_pitch = 0.0;
  for (const Sample& x : r) {
    worst_roll = std::max(worst_roll, std::abs(x.sp.eta_d(3)));
    worst_pitch = std::max(worst_pitch, std::abs(x.sp.eta_d(4)));
  }
  EXPECT_LT(worst_roll, 0.002);  // 1 mrad/s for 15 s would be 0.015 rad
  EXPECT_LT(worst_pitch, 0.002);
  EXPECT_NEAR(r.back().sp.eta_d(3), 0.0, 1e-6);
  EXPECT_NEAR(r.back().sp.eta_d(4), 0.0, 1e-6);
  EXPECT_NEAR(r.back().sp.eta_d(2), 2.0, 1e-6);
}

TEST(Trajectory, AxesAreSynchronised) {
  TrajectoryGenerator g;
  ASSERT_TRUE(g.configure(test_limits()));
  g.reset(Vec6::Zero(), Vec6::Zero());
  const Vec6 target = (Vec6() << 1.0, 2.0, 1.0, 0.0, 0.0, 0.5).finished();
  g.set_target(target);
  const auto r = run(g, 8.0);
  std::array<double, 6> arrive{};
  for (int i = 0; i < 6; ++i)
    for (std::size_t k = 0; k < r.size(); ++k)
      if (std::abs(r[k].sp.eta_d(i) - target(i)) > 1e-6) arrive[i] = (k + 1) * kTrajectoryDt;
  for (int i : {0, 2, 5}) EXPECT_NEAR(arrive[i], arrive[1], 0.05) << "axis " << i;
  // From rest, a straight line in η: every axis is the same normalised profile, scaled by its distance.
  for (const auto& s : r)
    for (int i : {0, 2, 5}) ASSERT_NEAR(s.sp.eta_d(i) / target(i), s.sp.eta_d(1) / target(1), 1e-9) << i;
  EXPECT_TRUE(g.done());
}

TEST(Trajectory, YawTakesTheShortWayAcrossPi) {
  TrajectoryGenerator g;
  ASSERT_TRUE(g.configure(test_limits()));
  Vec6 start = Vec6::Zero();
  start(kYaw) = 3.0;
  g.reset(start, Vec6::Zero());
  Vec6 target = Vec6::Zero();
  target(kYaw) = -3.0;  // 0.283 rad ahead through +π, not 6 rad back
  g.set_target(target);
  const auto r = run(g, 4.0);
  double max_dist = 0.0;
  for (const auto& s : r) {
    EXPECT_GT(s.sp.eta_d(kYaw), -std::numbers::pi - 1e-12);
    EXPECT_LE(s.sp.eta_d(kYaw), std::numbers::pi + 1e-12);
    EXPECT_GE(s.vel(kYaw), -1e-12);  // always turning the positive way
    max_dist = std::max(max_dist, std::abs(wrap_angle(s.sp.eta_d(kYaw) - 3.0)));
  }
  EXPECT_LT(max_dist, 2 * std::numbers::pi - 6.0 + 1e-6);
  EXPECT_NEAR(wrap_angle(r.back().sp.eta_d(kYaw) + 3.0), 0.0, 1e-9);
  EXPECT_TRUE(g.done());
}

TEST(Trajectory, ReplanningMidMoveIsSmooth) {
  TrajectoryGenerator g;
  const TrajectoryLimits l = test_limits();
  ASSERT_TRUE(g.configure(l));
  g.reset(Vec6::Zero(), Vec6::Zero());
  g.set_target((Vec6() << 3.0, 0.0, 1.0, 0.0, 0.0, 0.0).finished());
  auto r = run(g, 1.2);
  ASSERT_GT(r.back().vel(0), 0.5);  // well under way
  // Reverse surge, add sway, cancel heave: the reference must not jump.
  const Vec6 second = (Vec6() << -1.0, 1.0, 0.0, 0.0, 0.0, 0.0).finished();
  g.set_target(second);
  const auto r2 = run(g, 10.0);
  r.insert(r.end(), r2.begin(), r2.end());
  expect_within_limits(r, l);
  for (std::size_t k = 1; k < r.size(); ++k)
    EXPECT_LE((r[k].sp.eta_d - r[k - 1].sp.eta_d).cwiseAbs().maxCoeff(), 1.2 * kTrajectoryDt + 1e-12);
  EXPECT_TRUE(g.done());
  EXPECT_LT((r.back().sp.eta_d - second).norm(), 1e-9);
}

TEST(Trajectory, BodyFeedForwardMatchesTheKinematics) {
  TrajectoryGenerator g;
  ASSERT_TRUE(g.configure(test_limits()));
  Vec6 start = Vec6::Zero();
  start(kRoll) = 0.2;
  g.reset(start, Vec6::Zero());
  g.set_target((Vec6() << 2.0, -1.0, 0.5, -0.1, 0.3, 1.5).finished());
  const auto r = run(g, 5.0);
  double worst_nu = 0.0, worst_nudot = 0.0;
  for (std::size_t k = 1; k + 1 < r.size(); ++k) {
    const Jacobian j = jacobian(r[k].sp.eta_d);
    worst_nu = std::max(worst_nu, (j.j * r[k].sp.nu_d - r[k].vel).norm());
    // ν̇_d against the central difference of ν_d (acceleration is continuous).
    const Vec6 fd = (r[k + 1].sp.nu_d - r[k - 1].sp.nu_d) / (2 * kTrajectoryDt);
    worst_nudot = std::max(worst_nudot, (fd - r[k].sp.nu_dot_d).norm());
  }
  EXPECT_LT(worst_nu, 1e-12);
  EXPECT_LT(worst_nudot, 0.1);  // O(jerk·dt) from the one-sample difference
}

TEST(Trajectory, RefusesBadLimitsAndIgnoresNonFiniteTargets) {
  TrajectoryGenerator g;
  ASSERT_TRUE(g.configure(test_limits()));
  TrajectoryLimits bad = test_limits();
  bad.max_acc(2) = 0.0;
  EXPECT_FALSE(g.configure(bad));
  bad = test_limits();
  bad.max_vel(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(g.configure(bad));
  EXPECT_EQ(g.limits().max_acc, test_limits().max_acc);
  g.reset(Vec6::Zero(), Vec6::Zero());
  Vec6 t = Vec6::Zero();
  t(0) = std::numeric_limits<double>::infinity();
  g.set_target(t);
  const Setpoint s = g.step(kTrajectoryDt);
  EXPECT_TRUE(s.eta_d.allFinite());
  EXPECT_TRUE(g.done());
  EXPECT_TRUE(g.step(-1.0).eta_d.allFinite());  // bad dt: no advance
}

TEST(Trajectory, LimitsFromTheAllocationAccountForTrimAndMargin) {
  const VehicleParams p = bluerov2_heavy_defaults();
  const Model m(p);
  const Allocator a(p);
  const TrajectoryLimits l = limits_from_allocation(m, a, 0.8, 0.15);
  // Heave: four vertical thrusters of 40 N, one of them the limit once the 2 N trim is shared (0.0125 each):
  // (1 − 0.0125)·160 N = 158 N; half of 0.8 of it over M_zz = 11.5 + 14.57 kg.
  EXPECT_NEAR(l.max_acc(kHeave), 0.5 * 0.8 * 160.0 * (1 - 0.0125) / (11.5 + 14.57), 1e-6);
  // Its velocity: D_l v + D_q v² = the other half.
  const double half = 0.5 * 0.8 * 160.0 * (1 - 0.0125), v = l.max_vel(kHeave);
  EXPECT_NEAR(p.linear_damping(2) * v + p.quadratic_damping(2) * v * v, half, 1e-6);
  EXPECT_NEAR(l.max_jerk(kHeave), l.max_acc(kHeave) / 0.15, 1e-9);
  EXPECT_EQ(l.max_acc(kSurge), l.max_acc(kSway));  // world x/y: the weaker of surge and sway for both
  const TrajectoryLimits half_margin = limits_from_allocation(m, a, 0.4, 0.15);
  EXPECT_NEAR(half_margin.max_acc(kYaw), 0.5 * l.max_acc(kYaw), 1e-12);
  EXPECT_TRUE((l.max_vel.array() > 0).all() && l.max_acc.allFinite());
}

}  // namespace
}  // namespace control
