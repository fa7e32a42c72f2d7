#pragma once
/// Everything the vehicle program needs from hardware, as ArduPilot's AP_HAL boards: the vehicle code
/// (run_vehicle) is the same on every board. LinuxBoard (firmware/vehicle) opens the devices a `[hardware]`
/// file names on Linux buses; SimBoard (firmware/app) builds the simulated devices, register-level fake chips
/// or simulated CAN ESCs around a nonlinear plant. Start-up code: may allocate and throw.
#include <string>
#include <vector>

#include "firmware/loop/loop.hpp"
#include "hal/clock.hpp"

namespace firmware {

/// One device's start-up result, by name (config::kDeviceNames).
struct DeviceReport {
  std::string name;
  bool ok = false;
  bool required = false;
  std::string detail;  ///< what was opened, or what failed (path, status)
};

class Board {
 public:
  virtual ~Board() = default;
  [[nodiscard]] virtual const char* name() const noexcept = 0;
  /// The loop's time: the Linux monotonic clock, or the simulated clock whose waits advance the plant.
  [[nodiscard]] virtual hal::Clock& clock() noexcept = 0;
  /// CPU time of a step (the monotonic clock on every board: the simulated clock does not pass during a
  /// step).
  [[nodiscard]] virtual hal::Clock& stopwatch() noexcept = 0;
  /// True when clock() follows the wall clock: a topside link talks in wall-clock time.
  [[nodiscard]] virtual bool wall_clock() const noexcept = 0;
  /// Opens every device, never throws for a missing one: one report per device.
  [[nodiscard]] virtual std::vector<DeviceReport> open() = 0;
  /// The devices that opened (null for the others); thrusters must be non-null to run.
  [[nodiscard]] virtual LoopDevices devices() noexcept = 0;
  /// Real-time settings for the calling (loop) thread; the report's text ("" when the board has none).
  [[nodiscard]] virtual std::string apply_rt() { return {}; }
  /// While on, SIGINT/SIGTERM/SIGABRT set the thrusters neutral from the signal handler (real ESCs).
  virtual void neutral_on_signal(bool /*on*/) noexcept {}
};

}  // namespace firmware
