#pragma once
/// hal::Clock on CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME): absolute sleeps, so loop deadlines don't drift.
#include "hal/clock.hpp"

namespace platform::linux_os {

class LinuxClock final : public hal::Clock {
 public:
  [[nodiscard]] int64_t now_ns() noexcept override;
  void sleep_until_ns(int64_t deadline_ns) noexcept override;
};

}  // namespace platform::linux_os
