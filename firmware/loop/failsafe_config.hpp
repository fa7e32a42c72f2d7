#pragma once
/// The failsafe actions and limits the loop's supervisor applies (docs/failsafes.md). One schema: a
/// scenario's
/// `[failsafe]` table and the vehicle's (in the hardware file, read by rov-fw) are parsed by the same
/// config::parse_failsafe.
#include <cstdint>

namespace firmware {

/// What a failsafe does (docs/failsafes.md). warn: event only; hold: keep the pose of the moment; surface:
/// climb to z = 0 with the attitude level; disarm: thrusters neutral and disarmed.
enum class FailsafeAction : uint8_t { kWarn, kHold, kSurface, kDisarm };
[[nodiscard]] const char* to_string(FailsafeAction a) noexcept;

struct FailsafeConfig {
  FailsafeAction leak = FailsafeAction::kSurface;     ///< latched
  FailsafeAction imu_lost = FailsafeAction::kDisarm;  ///< no attitude: nothing can be controlled
  FailsafeAction depth_lost = FailsafeAction::kWarn;  ///< depth control is dropped (degrade), vehicle floats
  FailsafeAction nav_lost = FailsafeAction::kDisarm;  ///< truth mode: the full-state source is gone
  FailsafeAction depth_limit = FailsafeAction::kSurface;
  FailsafeAction crash = FailsafeAction::kDisarm;
  FailsafeAction link_lost = FailsafeAction::kHold;  ///< then surface after link_surface_s
  double sensor_timeout_s = 0.5;  ///< stale, non-finite, stuck or out of range for longer → lost
  uint32_t stuck_samples = 50;    ///< bit-identical consecutive samples that mean "stuck"
  double max_depth_m = 100.0;
  double crash_attitude_rad = 0.5236;  ///< 30°
  double crash_time_s = 2.0;
  double link_timeout_s = 3.0;
  double link_surface_s = 10.0;  ///< after link loss: hold this long, then surface
};

}  // namespace firmware
