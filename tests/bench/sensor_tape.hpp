#pragma once
// The benchmarks' recorded-style sensor samples (tests/bench/loop_bench.cpp, ins_bench.cpp).
#include <array>
#include <cmath>

#include "control/estimation/estimator.hpp"

namespace bench {

/// Sensor samples for the full-step benchmarks, computed before timing (so the sines that make them do not
/// count as control work) and replayed in a ring: a slowly rotating, gently moving vehicle, an 8 Hz DVL at
/// 100 Hz.
struct SensorTape {
  static constexpr int kLength = 1200;
  std::array<control::ImuMeasurement, kLength> imu{};
  std::array<control::DepthMeasurement, kLength> depth{};
  std::array<control::DvlMeasurement, kLength> dvl{};
  std::array<control::MagMeasurement, kLength>
      mag{};  ///< a steady field, turning with the vehicle's slow yaw
  SensorTape() {
    for (int k = 0; k < kLength; ++k) {
      const double t = k * 1e-3;
      const auto i = static_cast<std::size_t>(k);
      imu[i].fresh = true;
      imu[i].gyro_radps << 0.01 * std::sin(t), 0.02 * std::cos(t), 0.005;
      imu[i].accel_mps2 << 0.1 * std::sin(t), 0.05, -9.80665;
      depth[i].fresh = true;
      depth[i].depth_m = 0.5 + 0.1 * std::sin(t);
      dvl[i].fresh = (k % 12) == 0;
      dvl[i].velocity_mps << 0.2, 0.1 * std::sin(t), 0.0;
      mag[i].fresh = true;
      mag[i].field_ut << 20.0 * std::cos(0.005 * t), -20.0 * std::sin(0.005 * t), 40.0;
    }
  }
};

}  // namespace bench
