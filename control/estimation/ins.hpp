#pragma once
/// Inertial navigation (docs/navigation.md): an error-state Kalman filter. The nominal state (position and
/// velocity in NED, body→NED attitude quaternion, accelerometer and gyro biases) is propagated with every IMU
/// sample; a 15-element error state [δp δv δθ δb_a δb_g] (δθ a rotation in body axes: q_true = q ⊗ exp(δθ/2))
/// carries the covariance. Corrections, each gated on its normalised innovation:
/// - DVL bottom-track velocity at the DVL's mounting point (lever arm), at its time of validity (a short
/// history of
///   the nominal state), with the figure of merit as its noise;
/// - depth from pressure;
/// - magnetometer heading (the complementary filter's field screening: docs/magnetometer.md);
/// - an absolute horizontal position fix (an acoustic positioning system), when one is given.
/// Plain structs in, plain struct out; update() is noexcept and allocation-free (fixed-size Eigen only).
#include <array>
#include <cstdint>

#include "control/estimation/estimator.hpp"

namespace control {

inline constexpr int kInsStates = 15;
using InsMat = Eigen::Matrix<double, kInsStates, kInsStates>;
using InsVec = Eigen::Matrix<double, kInsStates, 1>;

/// Error-state indices.
namespace ins {
inline constexpr int kPos = 0, kVel = 3, kAtt = 6, kAccelBias = 9, kGyroBias = 12;
}

/// An absolute position in NED (e.g. Water Linked Underwater GPS, converted to the local frame).
struct PositionFixMeasurement {
  Vec2 xy_m = Vec2::Zero();
  double std_m = 0.5;  ///< 1σ per axis
  bool fresh = false;
};

struct InsParams {
  // IMU model: white noise per sample at the loop rate, bias random walks per √s.
  double gyro_noise_radps = 0.003;
  double accel_noise_mps2 = 0.03;
  double gyro_bias_walk_radps = 2e-5;  ///< per √s
  double accel_bias_walk_mps2 = 2e-4;  ///< per √s
  double gyro_bias_limit_radps =
      0.05;  ///< estimates are clamped here (a bias beyond it is a fault, not a bias)
  double accel_bias_limit_mps2 = 0.5;
  // DVL: measurement point and noise.
  Vec3 dvl_lever_arm_m = Vec3::Zero();  ///< DVL centre from the body origin, body axes
  double dvl_std_floor_mps = 0.004;     ///< 1σ when the figure of merit is smaller or absent
  double dvl_std_max_mps = 0.2;         ///< a sample reporting a worse figure of merit is not used
  double dvl_default_delay_s = 0.0;     ///< time of validity before arrival, when the sample does not say
  // Depth and heading.
  double depth_std_m = 0.005;
  double surface_depth_m =
      0.05;  ///< depth samples shallower than this are not fused (the sensor may be in air)
  double heading_std_rad = 0.03;
  // Innovation gates on the normalised innovation squared (χ² at 99.9 %: 3 dof 16.3, 2 dof 13.8, 1 dof 10.8).
  double gate_dvl = 16.27, gate_depth = 10.83, gate_heading = 10.83, gate_fix = 13.82;
  /// A source rejected for this long is accepted again with its covariance opened (an estimate that has
  /// drifted must not lock out the sensor that would correct it).
  double gate_reset_s = 2.0;
  // Initial 1σ.
  double init_position_std_m = 0.01;
  double init_velocity_std_mps = 0.05;
  double init_tilt_std_rad = 0.02;
  double init_yaw_std_rad = 0.05;
  double init_accel_bias_std_mps2 = 0.05;
  double init_gyro_bias_std_radps = 0.005;
  double calibrated_gyro_bias_std_radps = 0.0005;  ///< after the at-rest calibration
  // Health.
  double xy_std_limit_m = 0.5;           ///< above: xy_valid false (position hold refused)
  double velocity_std_limit_mps = 0.15;  ///< above: velocity_valid false
  double sensor_timeout_s = 0.5;
  double gravity_mps2 = kStandardGravityMps2;
  MagFusionParams mag{};
};

struct InsSourceCounters {
  uint32_t accepted = 0, rejected = 0, resets = 0;
  double rejected_for_s = 0.0;   ///< time since the last accepted sample while samples are being rejected
  double last_nis = 0.0;         ///< normalised innovation squared of the latest sample
  double reject_start_s = -1.0;  ///< filter time of the first of the current run of rejections (< 0: none)
};

/// One propagation step, kept for the DVL's time of validity: the state at a past time is the present state
/// with the later steps undone, so every correction made since applies to it too.
struct InsSnapshot {
  Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();  ///< body rotation over the step
  Vec3 dv = Vec3::Zero();                                  ///< NED velocity change over the step
  Vec3 rate_radps = Vec3::Zero();                          ///< bias-corrected body rate
  double t_s = 0.0;                                        ///< end of the step
};

struct InsState {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< body → NED
  Vec3 accel_bias = Vec3::Zero(), gyro_bias = Vec3::Zero();
  InsMat cov = InsMat::Identity();
  double t_s = 0.0;
  static constexpr int kHistory = 64;  ///< 0.64 s at 100 Hz: longer than any DVL time of validity we accept
  std::array<InsSnapshot, kHistory> history{};
  int history_head = 0, history_count = 0;
  Vec3 last_gyro = Vec3::Zero(), last_accel = Vec3::Zero();
  bool have_imu = false, levelled = false, initialised = false;
  double imu_age_s = 1e9, depth_age_s = 1e9, dvl_age_s = 1e9, fix_age_s = 1e9;
  InsSourceCounters dvl{}, depth{}, heading{}, fix{};
  Vec3 dvl_innovation_mps = Vec3::Zero();
  // Magnetometer screening and heading (as EstimatorState's).
  double mag_age_s = 1e9;
  bool heading_aligned = false, mag_rejected = false;
  uint32_t mag_rejections = 0, mag_accepted = 0, mag_ref_samples = 0;
  double mag_ref_norm_ut = 0.0, mag_ref_inclination_rad = 0.0;
  double mag_heading_error_rad = 0.0, mag_norm_ut = 0.0, mag_inclination_rad = 0.0;
};

/// The error state's transition over one IMU step, F = I + A·dt (Solà, "Quaternion kinematics for the
/// error-state Kalman filter", 2017, §6.2, local angular error): the identity but for five 3×3 blocks.
struct InsTransition {
  double dt_s = 0.0;                   ///< F_pv = I·dt and F_θbg = −I·dt
  Mat3 vel_att = Mat3::Zero();         ///< F_vθ = −R [f]× dt
  Mat3 vel_accel_bias = Mat3::Zero();  ///< F_vba = −R dt
  Mat3 att_att = Mat3::Identity();     ///< F_θθ = R(ω dt)ᵀ
};

/// P ← F P Fᵀ for that F, formed from its blocks (about a seventh of the dense products' multiplications).
void propagate_covariance(InsMat& cov, const InsTransition& f) noexcept;

class InsFilter {
 public:
  explicit InsFilter(const InsParams& p = {}) noexcept : p_(p) {}
  /// Start from a known pose (the start point); roll and pitch are levelled from the first IMU sample.
  void reset(InsState& s, const Vec6& eta0) const noexcept;
  /// Start again from another estimate (the complementary filter's, after the inertial solution lost its
  /// aiding): its pose and velocity with the initial uncertainty; biases, the field reference and counters
  /// are kept.
  void restart_from(InsState& s, const VehicleState& v) const noexcept;
  /// The at-rest calibration's gyro bias (tightens the bias covariance).
  void set_gyro_bias(InsState& s, const Vec3& bias_radps) const noexcept;
  [[nodiscard]] VehicleState update(const ImuMeasurement& imu, const DepthMeasurement& depth,
                                    const DvlMeasurement& dvl, const MagMeasurement& mag,
                                    const PositionFixMeasurement& fix, double dt_s,
                                    InsState& s) const noexcept;
  [[nodiscard]] const InsParams& params() const noexcept { return p_; }

  /// 1σ of the horizontal position (the larger axis of the xy covariance).
  [[nodiscard]] static double xy_std_m(const InsState& s) noexcept;

 private:
  void propagate(const Vec3& gyro, const Vec3& accel, double dt_s, InsState& s) const noexcept;
  InsParams p_;
};

}  // namespace control
