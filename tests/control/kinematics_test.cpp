#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "control/model/kinematics.hpp"

namespace control {
namespace {

TEST(Kinematics, RotationIsOrthonormalWithUnitDeterminant) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ang(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> pitch(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    const Mat3 r = rotation_zyx(ang(rng), pitch(rng), ang(rng));
    EXPECT_LT((r.transpose() * r - Mat3::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
}

TEST(Kinematics, RotationMatchesElementaryRotations) {
  const double phi = 0.3, theta = -0.4, psi = 1.1;
  auto rx = [](double a) {
    Mat3 m;
    m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
    return m;
  };
  auto ry = [](double a) {
    Mat3 m;
    m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
    return m;
  };
  auto rz = [](double a) {
    Mat3 m;
    m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
    return m;
  };
  EXPECT_LT((rotation_zyx(phi, theta, psi) - rz(psi) * ry(theta) * rx(phi)).norm(), 1e-14);
}

// The Euler-rate map must agree with finite differences of the rotation: Ṙ = R S(ω) for ω = [p q r].
TEST(Kinematics, JacobianAgreesWithFiniteDifferencesOfTheKinematics) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-3.0, 3.0), pitch(-1.4, 1.4), rate(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Vec6 eta;
    eta << 1.0, -2.0, 3.0, ang(rng), pitch(rng), ang(rng);
    Vec6 nu;
    for (int k = 0; k < 6; ++k) nu(k) = rate(rng);
    const Jacobian j = jacobian(eta);
    ASSERT_FALSE(j.singular);
    const Vec6 eta_dot = j.j * nu;
    // Propagate the Euler angles a tiny step with η̇ and compare to R(t+h) = R(t) exp(S(ω)h).
    const double h = 1e-6;
    const Vec6 eta_p = eta + h * eta_dot, eta_m = eta - h * eta_dot;
    const Mat3 r_dot =
        (rotation_zyx(eta_p(3), eta_p(4), eta_p(5)) - rotation_zyx(eta_m(3), eta_m(4), eta_m(5))) / (2 * h);
    const Mat3 r = rotation_zyx(eta(3), eta(4), eta(5));
    const Mat3 expected = r * skew(nu.tail<3>());
    EXPECT_LT((r_dot - expected).norm(), 1e-6) << "sample " << i;
    // Translational part: ṗ = R v.
    EXPECT_LT((eta_dot.head<3>() - r * nu.head<3>()).norm(), 1e-12);
  }
}

TEST(Kinematics, GimbalLockIsReportedNotDividedByZero) {
  Vec6 eta = Vec6::Zero();
  eta(4) = std::numbers::pi / 2;
  const Jacobian j = jacobian(eta);
  EXPECT_TRUE(j.singular);
  EXPECT_TRUE(j.j.allFinite());
  eta(4) = -std::numbers::pi / 2 + 1e-5;
  EXPECT_TRUE(jacobian(eta).singular);
  eta(4) = 1.5;
  EXPECT_FALSE(jacobian(eta).singular);
}

TEST(Kinematics, WrapAngleIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(wrap_angle(-std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.1), 0.1, 1e-15);
  for (double a = -20; a < 20; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -std::numbers::pi);
    EXPECT_LE(w, std::numbers::pi);
    EXPECT_NEAR(std::remainder(w - a, 2 * std::numbers::pi), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace control
