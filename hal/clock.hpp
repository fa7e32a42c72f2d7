#pragma once
/// Monotonic time for the loop.
/// A backend guarantees: now_ns() is monotonic (never goes back), nanosecond units, epoch arbitrary but fixed for
/// the process; sleep_until_ns(t) returns at or after t (never early), or immediately when t is past; neither call
/// allocates or throws. The Linux backend uses CLOCK_MONOTONIC and clock_nanosleep(TIMER_ABSTIME); the host
/// simulation backend advances simulated time instead of sleeping.
#include <cstdint>

namespace hal {

class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual int64_t now_ns() noexcept = 0;
  virtual void sleep_until_ns(int64_t deadline_ns) noexcept = 0;
};

}  // namespace hal
