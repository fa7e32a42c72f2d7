#pragma once
/// A hal::Clock for tests and the chip-level simulation: time moves only when told; sleep_until_ns jumps to
/// the deadline (a start-up wait costs nothing).
#include <cstdint>

#include "hal/clock.hpp"

namespace host_sim::chips {

class ManualClock final : public hal::Clock {
 public:
  explicit ManualClock(int64_t start_ns = 1'000'000'000) noexcept : now_ns_(start_ns) {}
  [[nodiscard]] int64_t now_ns() noexcept override { return now_ns_; }
  void sleep_until_ns(int64_t deadline_ns) noexcept override {
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
  }
  void advance_ns(int64_t dt_ns) noexcept { now_ns_ += dt_ns; }

 private:
  int64_t now_ns_;
};

}  // namespace host_sim::chips
