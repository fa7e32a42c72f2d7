#include <gtest/gtest.h>

#include <vector>

#include "firmware/loop/scheduler.hpp"
#include "hal/clock.hpp"

namespace firmware {
namespace {

/// A clock that only moves when told: sleeping jumps to the deadline, work is charged explicitly.
class SchedulerClock final : public hal::Clock {
 public:
  int64_t now_ns() noexcept override { return t_; }
  void sleep_until_ns(int64_t d) noexcept override {
    sleeps_.push_back(d);
    if (d > t_) t_ = d;
  }
  void charge(int64_t ns) { t_ += ns; }
  int64_t t_ = 1'000'000;  // arbitrary epoch
  std::vector<int64_t> sleeps_;
};

constexpr int64_t kPeriod = 10'000'000;  // 100 Hz

TEST(Scheduler, DeadlinesAreAbsoluteSoStepTimeDoesNotDrift) {
  SchedulerClock c;
  Scheduler s(c, c, kPeriod);
  s.start();
  const int64_t t0 = c.now_ns();
  for (int k = 0; k < 1000; ++k) {
    const int64_t release = s.wait_next();
    EXPECT_EQ(release, t0 + k * kPeriod);  // no accumulation of step durations or sleep lateness
    s.begin_step();
    c.charge(3'000'000 + (k % 7) * 100'000);  // varying work, always within the period
    s.end_step();
  }
  EXPECT_EQ(s.deadline_misses(), 0u);
  EXPECT_EQ(s.steps(), 1000u);
  EXPECT_NEAR(s.step_time().max_us(), 3600.0, 1e-6);
  EXPECT_NEAR(s.step_time().min_us(), 3000.0, 1e-6);
}

// The vehicle's time zero is what start() returns, the first release: a clock read after start() is already
// later on a loaded machine, and the first step's time would be before zero (rov-sim's MAVLink link then
// converted a negative time to an unsigned field: undefined, the UBSan build stopped).
TEST(Scheduler, StartReturnsTheFirstReleaseSoNoStepIsBeforeTimeZero) {
  struct MovingClock final : hal::Clock {
    int64_t now_ns() noexcept override { return t_ += 13'000; }  // every read 13 µs later
    void sleep_until_ns(int64_t d) noexcept override {
      if (d > t_) t_ = d;
    }
    int64_t t_ = 1'000'000;
  } c;
  Scheduler s(c, c, kPeriod);
  const int64_t t0 = s.start();
  EXPECT_LT(t0, c.now_ns());
  for (int k = 0; k < 3; ++k) {
    const int64_t release = s.wait_next();
    EXPECT_EQ(release - t0, k * kPeriod);
    s.begin_step();
    s.end_step();
  }
}

TEST(Scheduler, OverrunSkipsMissedReleasesInsteadOfBursting) {
  SchedulerClock c;
  Scheduler s(c, c, kPeriod);
  s.start();
  const int64_t t0 = c.now_ns();
  (void)s.wait_next();
  s.begin_step();
  c.charge(25'000'000);  // 2.5 periods: releases at t0+10 ms and t0+20 ms are passed
  s.end_step();
  EXPECT_EQ(s.deadline_misses(), 2u);
  EXPECT_EQ(s.consecutive_misses(), 1u);
  const int64_t next = s.wait_next();
  EXPECT_EQ(next, t0 + 3 * kPeriod);  // the next grid point in the future, not t0+10 ms
  s.begin_step();
  c.charge(1'000'000);
  s.end_step();
  EXPECT_EQ(s.consecutive_misses(), 0u);
  EXPECT_EQ(s.wait_next(), t0 + 4 * kPeriod);  // back on the original grid
}

TEST(Scheduler, ConsecutiveMissesCountForTheSupervisor) {
  SchedulerClock c;
  Scheduler s(c, c, kPeriod);
  s.start();
  for (int k = 0; k < 5; ++k) {
    (void)s.wait_next();
    s.begin_step();
    c.charge(kPeriod + 1);  // just over a period each time
    s.end_step();
    EXPECT_EQ(s.consecutive_misses(), static_cast<uint32_t>(k + 1));
  }
  EXPECT_EQ(s.deadline_misses(), 5u);
  (void)s.wait_next();
  s.begin_step();
  s.end_step();
  EXPECT_EQ(s.consecutive_misses(), 0u);
}

TEST(Scheduler, StepEndingExactlyOnTheDeadlineIsNotAMiss) {
  SchedulerClock c;
  Scheduler s(c, c, kPeriod);
  s.start();
  (void)s.wait_next();
  s.begin_step();
  c.charge(kPeriod);
  s.end_step();
  EXPECT_EQ(s.deadline_misses(), 0u);
}

TEST(Scheduler, JitterIsTheLatenessOfEachRelease) {
  // A clock whose sleep wakes 50 µs late.
  class LateClock final : public hal::Clock {
   public:
    int64_t now_ns() noexcept override { return t_; }
    void sleep_until_ns(int64_t d) noexcept override {
      if (d + 50'000 > t_) t_ = d + 50'000;
    }
    int64_t t_ = 0;
  } c;
  Scheduler s(c, c, kPeriod);
  s.start();
  for (int k = 0; k < 10; ++k) {
    (void)s.wait_next();
    s.begin_step();
    s.end_step();
  }
  EXPECT_NEAR(s.jitter().max_us(), 50.0, 1e-9);
  EXPECT_NEAR(s.jitter().quantile_us(0.5), 50.0, TimingStats::kBinUs);
}

TEST(TimingStats, QuantilesFromTheHistogram) {
  TimingStats t;
  for (int i = 1; i <= 1000; ++i) t.add(i * 0.1);  // 0.1 … 100 µs
  EXPECT_NEAR(t.quantile_us(0.5), 50.0, 0.11);
  EXPECT_NEAR(t.quantile_us(0.99), 99.0, 0.11);
  EXPECT_DOUBLE_EQ(t.max_us(), 100.0);
  EXPECT_DOUBLE_EQ(t.min_us(), 0.1);
  t.add(5000.0);  // beyond the histogram: the overflow bin, max exact
  EXPECT_DOUBLE_EQ(t.max_us(), 5000.0);
  EXPECT_DOUBLE_EQ(t.quantile_us(1.0), 5000.0);
}

}  // namespace
}  // namespace firmware
