#pragma once
/// Leak probe on a GPIO input (Blue Robotics SOS leak sensor: output high when wet), debounced: the reported
/// state changes only after the raw level has held the other state for `debounce_ns` without interruption.
#include <cstdint>

#include "hal/buses.hpp"
#include "hal/clock.hpp"
#include "hal/devices.hpp"

namespace drivers {

struct LeakProbeConfig {
  bool active_high = true;           ///< level that means "water"
  int64_t debounce_ns = 50'000'000;  ///< 50 ms
};

class LeakProbe final : public hal::LeakSensor {
 public:
  LeakProbe(hal::GpioLine& line, hal::Clock& clock, const LeakProbeConfig& config) noexcept
      : line_(line), clock_(clock), config_(config) {}

  /// Samples the line once. A GPIO error is returned as is and leaves `leak` at the last debounced state.
  [[nodiscard]] hal::Status read(bool& leak) noexcept override;

  [[nodiscard]] uint32_t read_errors() const noexcept { return read_errors_; }

 private:
  hal::GpioLine& line_;
  hal::Clock& clock_;
  LeakProbeConfig config_;
  bool stable_ = false;
  bool candidate_ = false;
  int64_t candidate_since_ns_ = 0;
  uint32_t read_errors_ = 0;
};

}  // namespace drivers
