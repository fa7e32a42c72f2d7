#pragma once
/// The loop's sensor front end, the first stage of a step: read each device once, keep the fresh and valid
/// samples, calibrate the surface pressure and the gyro bias at rest before arming, and convert the samples
/// to the estimator's measurements. Plain structs and noexcept functions; the Loop logs what they report.
#include <cstdint>

#include "control/estimation/estimator.hpp"
#include "hal/devices.hpp"

namespace firmware {

struct LoopDevices;
enum class EstimatorMode : uint8_t;

/// This step's samples and whether each is new.
struct SensorSamples {
  hal::NavSample nav{};
  hal::ImuSample imu{};
  hal::DepthSample depth{};
  hal::DvlSample dvl{};
  hal::MagSample mag{};
  bool nav_fresh = false, imu_fresh = false, depth_fresh = false, dvl_fresh = false, mag_fresh = false;
  int64_t imu_last_ts = -1, depth_last_ts = -1;  ///< a repeated timestamp is not a new sample
};

/// Truth mode reads the navigation source only; sensors mode the IMU, pressure sensor, DVL and magnetometer.
void read_sensors(const LoopDevices& dev, EstimatorMode mode, SensorSamples& s) noexcept;

/// Before arming (sensors mode): the vehicle sits still at start_depth_m for calibration_s.
struct Calibration {
  bool ready = false;
  double elapsed_s = 0.0;
  double sum_pa = 0.0;
  uint32_t n = 0;
  control::Vec3 gyro_sum = control::Vec3::Zero();
  uint32_t gyro_n = 0;
  double surface_pa = 101325.0;
};

enum class CalibrationOutcome : uint8_t { kNone, kDone, kDoneGyroRefused };

/// Accumulates this step's samples; when calibration_s has passed with samples of both, sets surface_pa,
/// ready, and gyro_bias (unless the mean exceeds max_gyro_bias_radps: the vehicle was turning). Returns what
/// happened this step (kNone while pending or once ready).
[[nodiscard]] CalibrationOutcome calibrate(const SensorSamples& s, double dt_s, double calibration_s,
                                           double start_depth_m, double fluid_density_kgm3,
                                           double max_gyro_bias_radps, Calibration& c,
                                           control::Vec3& gyro_bias) noexcept;

struct Measurements {
  control::ImuMeasurement imu;
  control::DepthMeasurement depth;
  control::DvlMeasurement dvl;
  control::MagMeasurement mag;
};

/// The samples as the estimator takes them; depth from pressure with the calibrated surface pressure (no
/// depth before calibration).
[[nodiscard]] Measurements to_measurements(const SensorSamples& s, const Calibration& c,
                                           double fluid_density_kgm3) noexcept;

}  // namespace firmware
