#include <gtest/gtest.h>

#include <random>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"

namespace control {
namespace {

Mat68 tk_of(const VehicleParams& p) {
  Vec8 k;
  for (int i = 0; i < kThrusters; ++i) k(i) = p.thrusters[static_cast<std::size_t>(i)].max_thrust_n;
  return thruster_matrix(p) * k.asDiagonal();
}

Vec6 random_wrench(std::mt19937& rng, double force, double moment) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Vec6 t;
  for (int i = 0; i < 3; ++i) t(i) = force * d(rng);
  for (int i = 3; i < 6; ++i) t(i) = moment * d(rng);
  return t;
}

TEST(Allocation, IsARightInverseOfTK) {
  const VehicleParams p = bluerov2_heavy_defaults();
  const Allocator a(p);
  EXPECT_LT((tk_of(p) * a.matrix() - Mat6::Identity()).norm(), 1e-12);
  // K⁻¹T⁺ exactly: also for thrusters of different strength.
  VehicleParams q = p;
  q.thrusters[2].max_thrust_n = 25.0;
  q.thrusters[6].max_thrust_n = 55.0;
  const Allocator b(q);
  EXPECT_LT((tk_of(q) * b.matrix() - Mat6::Identity()).norm(), 1e-12);
  Vec8 k;
  for (int i = 0; i < kThrusters; ++i) k(i) = q.thrusters[static_cast<std::size_t>(i)].max_thrust_n;
  // K·A_u is T⁺: the four Penrose conditions define the pseudo-inverse uniquely (no second decomposition).
  const Mat68 t = thruster_matrix(q);
  const Mat86 x = k.asDiagonal() * b.matrix();
  EXPECT_LT((t * x * t - t).norm(), 1e-12);
  EXPECT_LT((x * t * x - x).norm(), 1e-12);
  const Mat6 tx = t * x;
  const Eigen::Matrix<double, 8, 8> xt = x * t;
  EXPECT_LT((tx - tx.transpose()).norm(), 1e-12);
  EXPECT_LT((xt - xt.transpose()).norm(), 1e-12);
}

TEST(Allocation, ReportTwoNewtonHold) {
  // Report, "Linear Controller Model": holding against 2 N net buoyancy, thrusters 5, 8 at −1.25e-2 and
  // 6, 7 at +1.25e-2, 1–4 at zero.
  const Allocator a(bluerov2_heavy_defaults());
  const AllocationResult r = a.allocate((Wrench() << 0, 0, 2, 0, 0, 0).finished());
  EXPECT_FALSE(r.saturated);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.u(i), 0.0, 1e-12) << "thruster " << i + 1;
  EXPECT_NEAR(r.u(4), -0.0125, 1e-12);
  EXPECT_NEAR(r.u(5), 0.0125, 1e-12);
  EXPECT_NEAR(r.u(6), 0.0125, 1e-12);
  EXPECT_NEAR(r.u(7), -0.0125, 1e-12);
  EXPECT_LT((r.achieved - (Wrench() << 0, 0, 2, 0, 0, 0).finished()).norm(), 1e-12);
  // And it is what the model needs: the restoring force g(0) of the default vehicle is exactly this τ.
  const Model m(bluerov2_heavy_defaults());
  EXPECT_LT((m.g(Vec6::Zero()) - (Wrench() << 0, 0, 2, 0, 0, 0).finished()).norm(), 1e-12);
}

// The achieved wrench of each priority group is its commanded wrench times the group's scale.
void expect_groups_parallel(const Wrench& tau, const AllocationResult& r) {
  const std::array<std::array<int, 3>, 3> groups{
      {{kHeave, kRoll, kPitch}, {kYaw, -1, -1}, {kSurge, kSway, -1}}};
  for (int g = 0; g < 3; ++g)
    for (int dof : groups[static_cast<std::size_t>(g)])
      if (dof >= 0) {
        EXPECT_NEAR(r.achieved(dof), r.scale[static_cast<std::size_t>(g)] * tau(dof), 1e-9)
            << "group " << g << " dof " << dof;
      }
}

TEST(Allocation, SaturationKeepsTheDirectionOfEachGroup) {
  const Allocator a(bluerov2_heavy_defaults());
  std::mt19937 rng(7);
  int saturated = 0, partial = 0;
  for (int n = 0; n < 2000; ++n) {
    const Wrench tau = random_wrench(rng, 300.0, 40.0);
    const AllocationResult r = a.allocate(tau);
    EXPECT_LE(r.u.cwiseAbs().maxCoeff(), 1.0 + 1e-12);
    expect_groups_parallel(tau, r);
    for (double s : r.scale) {
      EXPECT_GE(s, 0.0);
      EXPECT_LE(s, 1.0);
    }
    if (r.saturated) {
      ++saturated;
      // The scale is the largest that fits: some thruster is at its limit.
      EXPECT_NEAR(r.u.cwiseAbs().maxCoeff(), 1.0, 1e-9);
      if (r.scale[0] == 1.0 && r.scale[2] > 0.0 && r.scale[2] < 1.0) ++partial;
    }
  }
  EXPECT_GT(saturated, 1000);  // the test exercises saturation
  EXPECT_GT(partial, 10);      // and partial scaling of a lower group
}

// T200 capacity at 14.8 V: forward and reverse limits differ per thruster (and swap for `reversed` ones).
// Saturation still keeps every group's wrench direction, the limits hold, and where a group is scaled some
// thruster sits exactly at its own (directional) limit.
TEST(Allocation, AsymmetricT200CapacityKeepsDirectionsAndLimits) {
  VehicleParams p = bluerov2_heavy_defaults();
  p.thruster_type = thrusters::ThrusterType::kT200;
  Allocator a(p);
  const double k = thrusters::t200_reference_thrust_n();
  EXPECT_DOUBLE_EQ(a.scale().max_thrust_n(0), k);
  const ThrusterCapacity cap = thruster_capacity(p, 14.8);
  a.set_capacity(cap);
  for (int i = 0; i < kThrusters; ++i) {
    const bool rev = p.thrusters[static_cast<std::size_t>(i)].reversed;
    EXPECT_NEAR(a.upper()(i) * k, rev ? thrusters::t200_max_reverse_n(14.8) : thrusters::t200_max_forward_n(14.8),
                1e-9);
    EXPECT_NEAR(-a.lower()(i) * k, rev ? thrusters::t200_max_forward_n(14.8) : thrusters::t200_max_reverse_n(14.8),
                1e-9);
  }
  std::mt19937 rng(11);
  int saturated = 0;
  for (int n = 0; n < 2000; ++n) {
    const Wrench tau = random_wrench(rng, 300.0, 40.0);
    const AllocationResult r = a.allocate(tau);
    const Vec8 phys = r.u.cwiseProduct(a.sign());
    EXPECT_TRUE((phys.array() <= a.upper().array() + 1e-12).all());
    EXPECT_TRUE((phys.array() >= a.lower().array() - 1e-12).all());
    expect_groups_parallel(tau, r);
    if (r.saturated) {
      ++saturated;
      double slack = 1e9;
      for (int i = 0; i < kThrusters; ++i)
        slack = std::min({slack, a.upper()(i) - phys(i), phys(i) - a.lower()(i)});
      EXPECT_NEAR(slack, 0.0, 1e-9);
    }
  }
  EXPECT_GT(saturated, 1000);
  // Lower voltage, less capacity: the same large heave demand gets a smaller share.
  const Wrench heave = (Wrench() << 0, 0, 400.0, 0, 0, 0).finished();
  a.set_capacity(thruster_capacity(p, 20.0));
  const double at20 = a.allocate(heave).achieved(kHeave);
  a.set_capacity(thruster_capacity(p, 12.0));
  const double at12 = a.allocate(heave).achieved(kHeave);
  EXPECT_GT(at20, at12 * 1.5);
  std::printf("[ figure ] T200 heave capacity: %.1f N at 20 V, %.1f N at 12 V\n", at20, at12);
}

TEST(Allocation, FeasibleScaleWithAsymmetricLimits) {
  const Vec8 lo = -0.5 * Vec8::Ones(), hi = Vec8::Ones();
  EXPECT_NEAR(feasible_scale(Vec8::Zero(), -Vec8::Ones(), lo, hi), 0.5, 1e-15);
  EXPECT_NEAR(feasible_scale(Vec8::Zero(), Vec8::Ones(), lo, hi), 1.0, 1e-15);
  EXPECT_NEAR(feasible_scale(0.5 * Vec8::Ones(), Vec8::Ones(), lo, hi), 0.5, 1e-15);
}

TEST(Allocation, PriorityKeepsDepthAndAttitudeOverSurge) {
  const Allocator a(bluerov2_heavy_defaults());
  const Wrench tau = (Wrench() << 400, 0, 60, 3, 0, 0).finished();
  const AllocationResult r = a.allocate(tau);
  EXPECT_TRUE(r.saturated);
  EXPECT_EQ(r.scale[0], 1.0);
  EXPECT_NEAR(r.achieved(kHeave), 60.0, 1e-9);
  EXPECT_NEAR(r.achieved(kRoll), 3.0, 1e-9);
  EXPECT_LT(r.achieved(kSurge), 400.0);
  EXPECT_GT(r.achieved(kSurge), 50.0);
  // Independent clipping of the raw allocation would rotate the wrench: show it does, so the test above means
  // something.
  const Vec8 clipped = (a.matrix() * tau).cwiseMax(-1.0).cwiseMin(1.0);
  const Wrench w = tk_of(bluerov2_heavy_defaults()) * clipped;
  EXPECT_GT(std::abs(w.normalized().dot(tau.normalized()) - 1.0), 1e-4);
}

TEST(Allocation, TopGroupAloneIsScaledWhenItCannotFit) {
  const Allocator a(bluerov2_heavy_defaults());
  const Wrench tau = (Wrench() << 10, 0, 500, 0, 10, 5).finished();
  const AllocationResult r = a.allocate(tau);
  EXPECT_TRUE(r.saturated);
  EXPECT_LT(r.scale[0], 1.0);
  EXPECT_EQ(r.scale[1], 0.0);
  EXPECT_EQ(r.scale[2], 0.0);
  expect_groups_parallel(tau, r);
}

TEST(Allocation, FeasibleScaleIsTheLargestThatFits) {
  const Vec8 a = (Vec8() << 0.5, -0.5, 0, 0, 0.9, 0, 0, 0).finished();
  const Vec8 b = (Vec8() << 1.0, 1.0, 0, 0, 0.05, 0, 0, -0.1).finished();
  EXPECT_NEAR(feasible_scale(a, b), 0.5, 1e-15);  // thruster 0: 0.5 + 0.5·1 = 1
  EXPECT_EQ(feasible_scale(a, Vec8::Zero()), 1.0);
  EXPECT_EQ(feasible_scale(Vec8::Ones(), Vec8::Ones()), 0.0);
}

TEST(Allocation, EverySingleFailureStillReachesEveryWrench) {
  const VehicleParams p = bluerov2_heavy_defaults();
  const Mat68 tk = tk_of(p);
  Allocator a(p);
  for (int f = 0; f < kThrusters; ++f) {
    const FailureMask mask = static_cast<FailureMask>(1u << f);
    ASSERT_TRUE(a.set_failure_mask(mask));
    EXPECT_TRUE(a.controllable());
    EXPECT_EQ(a.failure_mask(), mask);
    // Hold in all 6 DoF: each unit wrench and the 2 N buoyancy hold are produced exactly, thruster f silent.
    for (int dof = 0; dof < kDof; ++dof) {
      const Wrench tau = Wrench::Unit(dof) * (dof < 3 ? 5.0 : 1.0);
      const AllocationResult r = a.allocate(tau);
      EXPECT_FALSE(r.saturated);
      EXPECT_EQ(r.u(f), 0.0);
      EXPECT_LT((r.achieved - tau).norm(), 1e-9) << "failed " << f + 1 << " dof " << dof;
      EXPECT_LT((tk * r.u - tau).norm(), 1e-9);  // physics: T K u with the healthy matrix
    }
    EXPECT_LT((tk * a.matrix() - Mat6::Identity()).norm(), 1e-9);
  }
}

TEST(Allocation, DoubleFailureTable) {
  const Allocator a(bluerov2_heavy_defaults());
  int not_controllable = 0;
  for (const auto& e : a.entries()) {
    const int horizontal = __builtin_popcount(e.mask & 0x0Fu), vertical = __builtin_popcount(e.mask & 0xF0u);
    // Two lost in the same quartet leave two thrusters for three DoF (surge/sway/yaw or heave/roll/pitch).
    const bool expect_ok = horizontal < 2 && vertical < 2;
    EXPECT_EQ(e.controllable, expect_ok) << "mask " << int(e.mask);
    EXPECT_EQ(e.rank, expect_ok ? 6 : 5) << "mask " << int(e.mask);
    if (!e.controllable) ++not_controllable;
    for (int i = 0; i < kThrusters; ++i)
      if (e.mask & (1u << i)) {
        EXPECT_EQ(e.a_u.row(i).norm(), 0.0);
      }
  }
  EXPECT_EQ(not_controllable, 12);
  EXPECT_EQ(a.entries().size(), 37u);
}

TEST(Allocation, UnknownMaskIsRefusedAndTheOldOneKept) {
  Allocator a(bluerov2_heavy_defaults());
  ASSERT_TRUE(a.set_failure_mask(0x11));
  EXPECT_FALSE(a.set_failure_mask(0x07));  // three failures: not precomputed
  EXPECT_EQ(a.failure_mask(), 0x11);
  EXPECT_EQ(a.entry(0x07), nullptr);
  ASSERT_TRUE(a.set_failure_mask(0x03));  // rank deficient: selected, reported
  EXPECT_FALSE(a.controllable());
  const AllocationResult r = a.allocate((Wrench() << 0, 0, 2, 0, 0, 0).finished());
  EXPECT_LT((r.achieved - (Wrench() << 0, 0, 2, 0, 0, 0).finished()).norm(), 1e-9);  // heave still reachable
  ASSERT_TRUE(a.set_failure_mask(0));
  EXPECT_TRUE(a.controllable());
}

TEST(Allocation, ReversedThrustersFlipOnlyTheCommandSign) {
  const VehicleParams p = bluerov2_heavy_defaults();
  VehicleParams q = p;
  q.thrusters[2].reversed = true;
  q.thrusters[5].reversed = true;
  const Allocator a(p), b(q);
  EXPECT_LT((a.matrix() - b.matrix()).norm(), 1e-15);
  EXPECT_LT((a.T() - b.T()).norm(), 1e-15);
  std::mt19937 rng(3);
  for (int n = 0; n < 200; ++n) {
    const Wrench tau = random_wrench(rng, 200.0, 30.0);
    const AllocationResult ra = a.allocate(tau), rb = b.allocate(tau);
    for (int i = 0; i < kThrusters; ++i) EXPECT_EQ(rb.u(i), (i == 2 || i == 5) ? -ra.u(i) : ra.u(i));
    EXPECT_LT((ra.achieved - rb.achieved).norm(), 1e-15);
    EXPECT_EQ(ra.saturated, rb.saturated);
  }
}

TEST(Allocation, NonFiniteWrenchGivesNeutral) {
  const Allocator a(bluerov2_heavy_defaults());
  Wrench tau = Wrench::Ones();
  tau(3) = std::numeric_limits<double>::quiet_NaN();
  const AllocationResult r = a.allocate(tau);
  EXPECT_EQ(r.u, ThrusterCommands::Zero());
  tau(3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(a.allocate(tau).u, ThrusterCommands::Zero());
}

}  // namespace
}  // namespace control
