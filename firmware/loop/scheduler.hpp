#pragma once
/// Fixed-rate scheduler on hal::Clock (Crazyflie/ArduPilot style): absolute deadlines t_k = t_0 + k·T, so
/// there is no drift; the step's execution time and the release jitter are recorded without allocation.
///
/// Overrun policy ("skip, do not burst"): when a step ends after the next deadline, the deadlines it overran
/// are skipped — the next step is released at the first future deadline of the original grid, never several
/// steps back to back to catch up. Each skipped period counts as one deadline miss. `consecutive_misses()`
/// feeds the loop supervisor (N consecutive misses → thrusters neutral).
#include <cstdint>

#include "firmware/loop/timing_stats.hpp"
#include "hal/clock.hpp"

namespace firmware {

class Scheduler {
 public:
  /// `timebase` sets the deadlines (and sleeps); `stopwatch` measures execution (the same clock on the
  /// vehicle; on the host the simulated timebase does not advance during a step, so a real monotonic
  /// stopwatch is passed).
  Scheduler(hal::Clock& timebase, hal::Clock& stopwatch, int64_t period_ns) noexcept
      : clock_(timebase), stopwatch_(stopwatch), period_ns_(period_ns) {}

  /// Start the grid now; the first step is released immediately. Returns the grid's origin (the first
  /// release): the vehicle's time zero, so no step's time is before it (a clock read after start() may
  /// already be later).
  int64_t start() noexcept {
    next_ns_ = clock_.now_ns();
    started_ = true;
    return next_ns_;
  }

  /// Sleep until the next release time; returns the release (deadline) time of the step about to run.
  int64_t wait_next() noexcept;

  /// Call around the step body.
  void begin_step() noexcept { step_start_ns_ = stopwatch_.now_ns(); }
  void end_step() noexcept;

  [[nodiscard]] int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] uint64_t steps() const noexcept { return steps_; }
  [[nodiscard]] uint64_t deadline_misses() const noexcept { return misses_; }
  [[nodiscard]] uint32_t consecutive_misses() const noexcept { return consecutive_misses_; }
  [[nodiscard]] const TimingStats& step_time() const noexcept { return exec_; }
  /// Lateness of each release against its deadline (wake-up jitter), µs.
  [[nodiscard]] const TimingStats& jitter() const noexcept { return jitter_; }
  [[nodiscard]] double last_step_us() const noexcept { return last_step_us_; }
  [[nodiscard]] double last_jitter_us() const noexcept { return last_jitter_us_; }

 private:
  hal::Clock& clock_;
  hal::Clock& stopwatch_;
  int64_t period_ns_;
  int64_t next_ns_ = 0;
  int64_t release_ns_ = 0;
  int64_t step_start_ns_ = 0;
  bool started_ = false;
  uint64_t steps_ = 0;
  uint64_t misses_ = 0;
  uint32_t consecutive_misses_ = 0;
  double last_step_us_ = 0.0;
  double last_jitter_us_ = 0.0;
  TimingStats exec_;
  TimingStats jitter_;
};

}  // namespace firmware
