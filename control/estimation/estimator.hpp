#pragma once
/// State estimation from sensors (the firmware's "sensors" mode):
/// - attitude: Mahony complementary filter on the IMU (quaternion, gyro-bias estimate; accelerometer correction
///   gated when the specific force is far from 1 g). Yaw comes from the gyro alone until a heading source exists.
/// - depth: pressure → depth is done by the driver (surface calibrated at start); here an α-β filter gives z and ż.
/// - horizontal velocity from the DVL (body frame); horizontal position by dead reckoning ∫R(η)v dt.
/// Plain structs in, plain struct out; update() is noexcept and allocation-free.
#include "control/types.hpp"

namespace control {

struct ImuMeasurement {
  Vec3 gyro_radps = Vec3::Zero();
  Vec3 accel_mps2 = Vec3::Zero();  ///< specific force in body axes (≈ [0 0 −g] level at rest)
  bool fresh = false;              ///< a new valid sample this step
};
struct DepthMeasurement {
  double depth_m = 0.0;
  bool fresh = false;
};
struct DvlMeasurement {
  Vec3 velocity_mps = Vec3::Zero();  ///< body frame, over ground
  bool fresh = false;
};

struct EstimatorParams {
  double kp_attitude = 0.1;       ///< Mahony proportional gain (1/s): slow, so manoeuvring accelerations barely tilt it
  double ki_bias = 0.002;         ///< Mahony integral gain (gyro bias)
  double accel_gate = 0.15;       ///< skip the accelerometer correction when | |f| − g | > gate·g
  double depth_alpha = 0.3;       ///< α-β filter gains on depth (per step)
  double depth_beta = 0.02;
  double sensor_timeout_s = 0.5;  ///< a source older than this is invalid
  double accel_comp_tau_s = 0.3;  ///< low-pass of the DVL-derived acceleration used to clean the accelerometer
  double gravity_mps2 = 9.80665;
};

struct EstimatorState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< body → NED
  Vec3 gyro_bias = Vec3::Zero();
  double z_m = 0.0, z_rate_mps = 0.0;
  Vec3 velocity_body = Vec3::Zero();
  Vec2 xy_m = Vec2::Zero();
  double imu_age_s = 1e9, depth_age_s = 1e9, dvl_age_s = 1e9;
  bool initialised = false;
  Vec3 rates_radps = Vec3::Zero();
  Vec3 accel_body = Vec3::Zero();  ///< vehicle acceleration v̇ from DVL differences (removed from the specific force)
  double dvl_dt_s = 0.0;           ///< time since the previous DVL sample
};

class Estimator {
 public:
  explicit Estimator(const EstimatorParams& p = {}) noexcept : p_(p) {}
  /// Start from a known pose (e.g. the surface start point); attitude aligned from the first IMU sample otherwise.
  void reset(EstimatorState& s, const Vec6& eta0) const noexcept;
  [[nodiscard]] VehicleState update(const ImuMeasurement& imu, const DepthMeasurement& depth,
                                    const DvlMeasurement& dvl, double dt_s, EstimatorState& s) const noexcept;
  [[nodiscard]] const EstimatorParams& params() const noexcept { return p_; }

 private:
  EstimatorParams p_;
};

/// ZYX Euler angles [φ θ ψ] of a body→NED quaternion, and back.
[[nodiscard]] Vec3 euler_from_quaternion(const Eigen::Quaterniond& q) noexcept;
[[nodiscard]] Eigen::Quaterniond quaternion_from_euler(double phi, double theta, double psi) noexcept;

}  // namespace control
