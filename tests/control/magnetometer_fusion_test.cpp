// Ellipsoid calibration fit and the estimator's magnetometer term, on synthetic data.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "control/estimation/estimator.hpp"
#include "control/estimation/mag_fit.hpp"
#include "control/model/kinematics.hpp"

namespace control {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Vec3 earth_ned(double strength, double incl_deg, double decl_deg) {
  return strength * Vec3(std::cos(incl_deg * kDeg) * std::cos(decl_deg * kDeg),
                         std::cos(incl_deg * kDeg) * std::sin(decl_deg * kDeg), std::sin(incl_deg * kDeg));
}

struct Iron {
  Vec3 hard = Vec3(23.0, -41.0, 12.5);
  Mat3 soft =
      (Mat3() << 1.08, 0.05, -0.03, 0.05, 0.93, 0.04, -0.03, 0.04, 1.02).finished();  // A: raw = A·b + hard
};

/// Raw samples under random attitudes (or yaw only).
std::vector<Vec3> samples(const Iron& iron, std::size_t n, double noise_ut, bool yaw_only, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Vec3 e = earth_ned(50.0, 60.0, 3.0);
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = yaw_only ? 0.05 * u(rng) : std::numbers::pi * u(rng);
    const double theta = yaw_only ? 0.05 * u(rng) : 0.5 * std::numbers::pi * u(rng);
    const double psi = std::numbers::pi * u(rng);
    const Vec3 body = rotation_zyx(phi, theta, psi).transpose() * e;
    out.push_back(iron.soft * body + iron.hard + noise_ut * Vec3(n01(rng), n01(rng), n01(rng)));
  }
  return out;
}

TEST(MagFit, RecoversKnownHardAndSoftIron) {
  const Iron iron;
  const auto raw = samples(iron, 3000, 0.2, false, 1);
  MagFitOptions opt;
  opt.field_ut = 50.0;
  const MagFitResult r = fit_magnetometer(raw, opt);
  ASSERT_EQ(r.status, MagFitStatus::kOk) << to_string(r.status);
  const double offset_err = (r.calibration.hard_iron_ut - iron.hard).norm() / iron.hard.norm();
  const Mat3 s_true = iron.soft.inverse();
  const double matrix_err = (r.calibration.soft_iron - s_true).norm() / s_true.norm();
  EXPECT_LT(offset_err, 0.01) << r.calibration.hard_iron_ut.transpose();
  EXPECT_LT(matrix_err, 0.02) << r.calibration.soft_iron;
  EXPECT_LT(r.residual_pct, 1.0);
  EXPECT_GE(r.coverage, 0.99);
  std::printf("magcal synthetic: offset error %.4f %%, matrix error %.4f %%, residual %.3f %%\n",
              100 * offset_err, 100 * matrix_err, r.residual_pct);
}

TEST(MagFit, RefusesPoorCoverageAndTooFewSamples) {
  const Iron iron;
  const MagFitResult yaw = fit_magnetometer(samples(iron, 3000, 0.2, true, 2));
  EXPECT_NE(yaw.status, MagFitStatus::kOk);
  EXPECT_LT(yaw.coverage, 0.85);
  const MagFitResult few = fit_magnetometer(samples(iron, 50, 0.2, false, 3));
  EXPECT_EQ(few.status, MagFitStatus::kTooFewSamples);
  // A vehicle that did not move: a noise cloud around one field vector, whatever ellipsoid fits it is not the
  // Earth's.
  std::vector<Vec3> still;
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 3000; ++i)
    still.push_back(Vec3(25.0, 0.0, 43.3) + 0.2 * Vec3(n01(rng), n01(rng), n01(rng)));
  EXPECT_NE(fit_magnetometer(still).status, MagFitStatus::kOk);
  // A field that changes during the recording does not lie on one ellipsoid.
  auto raw = samples(iron, 3000, 0.2, false, 4);
  for (std::size_t i = 0; i < raw.size(); i += 2) raw[i] *= 1.3;
  EXPECT_EQ(fit_magnetometer(raw).status, MagFitStatus::kPoorFit);
}

TEST(MagHeading, TiltCompensatedHeadingWithDeclination) {
  const Vec3 e = earth_ned(48.0, 65.0, -7.0);
  for (double psi : {-170.0, -60.0, 0.0, 45.0, 135.0})
    for (double phi : {-30.0, 0.0, 25.0})
      for (double theta : {-20.0, 0.0, 35.0}) {
        const Vec3 body = rotation_zyx(phi * kDeg, theta * kDeg, psi * kDeg).transpose() * e;
        const MagHeading h = mag_heading(MagCalibration{}, -7.0 * kDeg, body, phi * kDeg, theta * kDeg);
        EXPECT_NEAR(wrap_angle(h.heading_rad - psi * kDeg), 0.0, 1e-9) << psi << " " << phi << " " << theta;
        EXPECT_NEAR(h.inclination_rad, 65.0 * kDeg, 1e-9);
        EXPECT_NEAR(h.norm_ut, 48.0, 1e-9);
      }
}

/// A vehicle sitting still at heading psi, turning slowly; gyro z biased.
struct Bench {
  Estimator est;
  EstimatorState st;
  double psi = 0.7, bias_z = 0.5 * kDeg;
  Vec3 disturbance = Vec3::Zero();
  std::mt19937_64 rng{5};
  std::normal_distribution<double> n01{0.0, 1.0};
  explicit Bench(const EstimatorParams& p) : est(p) { est.reset(st, Vec6::Zero()); }
  VehicleState step(bool with_mag, double rate = 0.02) {
    psi = wrap_angle(psi + rate * 0.01);
    const Mat3 r = rotation_zyx(0.0, 0.0, psi);
    ImuMeasurement imu;
    imu.fresh = true;
    imu.gyro_radps = Vec3(0.0, 0.0, rate + bias_z) + 0.002 * Vec3(n01(rng), n01(rng), n01(rng));
    imu.accel_mps2 = Vec3(0.0, 0.0, -9.80665);
    MagMeasurement mag;
    mag.fresh = with_mag;
    mag.field_ut =
        r.transpose() * (earth_ned(50.0, 60.0, 0.0) + disturbance) + 0.2 * Vec3(n01(rng), n01(rng), n01(rng));
    return est.update(imu, DepthMeasurement{}, DvlMeasurement{}, mag, 0.01, st);
  }
};

TEST(EstimatorMag, HeadingAndGyroZBiasConvergeWithTheMagnetometer) {
  Bench b{EstimatorParams{}};
  VehicleState out;
  double worst_late = 0.0;
  for (int k = 0; k < 60000; ++k) {  // 10 min at 100 Hz
    out = b.step(true);
    if (k > 6000) worst_late = std::max(worst_late, std::abs(wrap_angle(out.eta(5) - b.psi)));
  }
  EXPECT_TRUE(out.health.heading_valid);
  EXPECT_TRUE(b.st.heading_aligned);
  EXPECT_LT(worst_late, 1.0 * kDeg);
  EXPECT_NEAR(b.st.gyro_bias.z(), b.bias_z, 0.05 * kDeg);
  EXPECT_EQ(b.st.mag_rejections, 0u);
}

TEST(EstimatorMag, OldCallWithoutMagnetometerDriftsWithTheBias) {
  Bench b{EstimatorParams{}};
  VehicleState out;
  for (int k = 0; k < 6000; ++k) {
    ImuMeasurement imu;
    imu.fresh = true;
    imu.gyro_radps = Vec3(0.0, 0.0, 0.02 + b.bias_z);
    imu.accel_mps2 = Vec3(0.0, 0.0, -9.80665);
    out = b.est.update(imu, DepthMeasurement{}, DvlMeasurement{}, 0.01, b.st);  // the five-argument API
    b.psi = wrap_angle(b.psi + 0.0002);
  }
  EXPECT_FALSE(out.health.heading_valid);
  // 60 s × 0.5 °/s = 30° of drift (plus the 0.7 rad the start pose did not know).
  EXPECT_NEAR(wrap_angle(out.eta(5) - b.psi + 0.7), 30.0 * kDeg, 0.5 * kDeg);
}

TEST(EstimatorMag, DisturbedFieldIsRejectedAndHeadingHeldOnTheGyro) {
  Bench b{EstimatorParams{}};
  for (int k = 0; k < 12000; ++k) (void)b.step(true);  // converged: bias learned
  const uint32_t rejected_before = b.st.mag_rejections;
  // 30 µT east of steel: if accepted it would swing the heading by ~40°; the norm moves by > 8 %.
  b.disturbance = Vec3(0.0, 30.0, 0.0);
  double worst = 0.0;
  bool lost = false;
  for (int k = 0; k < 2000; ++k) {  // 20 s
    const VehicleState out = b.step(true);
    worst = std::max(worst, std::abs(wrap_angle(out.eta(5) - b.psi)));
    lost = lost || !out.health.heading_valid;
  }
  EXPECT_GT(b.st.mag_rejections - rejected_before, 900u);
  EXPECT_TRUE(lost);  // longer than timeout_s: flagged
  EXPECT_LT(worst, 1.0 * kDeg);
  b.disturbance.setZero();
  VehicleState out;
  for (int k = 0; k < 100; ++k) out = b.step(true);
  EXPECT_TRUE(out.health.heading_valid);
}

}  // namespace
}  // namespace control
