#include "drivers/leak/leak_probe.hpp"

#include <gtest/gtest.h>

#include "host_sim/chips/fake_gpio.hpp"
#include "host_sim/chips/manual_clock.hpp"

namespace {

using hal::Status;

TEST(LeakProbe, DebounceRejectsGlitchesAndLatchesAfterHold) {
  host_sim::chips::ManualClock clock;
  host_sim::chips::FakeGpioLine line;
  drivers::LeakProbe probe(line, clock, {true, 50'000'000});
  bool leak = true;
  ASSERT_EQ(probe.read(leak), Status::kOk);
  EXPECT_FALSE(leak);
  // 30 ms glitch high, then low: never reported.
  line.set_level(true);
  for (int i = 0; i < 30; ++i) {
    ASSERT_EQ(probe.read(leak), Status::kOk);
    EXPECT_FALSE(leak);
    clock.advance_ns(1'000'000);
  }
  line.set_level(false);
  ASSERT_EQ(probe.read(leak), Status::kOk);
  EXPECT_FALSE(leak);
  // Held high: reported after 50 ms, not before.
  line.set_level(true);
  int ms = 0;
  for (; ms < 100; ++ms) {
    ASSERT_EQ(probe.read(leak), Status::kOk);
    if (leak) break;
    clock.advance_ns(1'000'000);
  }
  EXPECT_EQ(ms, 50);
  // Back to dry also needs the hold time.
  line.set_level(false);
  ASSERT_EQ(probe.read(leak), Status::kOk);
  EXPECT_TRUE(leak);
  clock.advance_ns(50'000'000);
  ASSERT_EQ(probe.read(leak), Status::kOk);
  EXPECT_FALSE(leak);
}

TEST(LeakProbe, ActiveLowAndErrors) {
  host_sim::chips::ManualClock clock;
  host_sim::chips::FakeGpioLine line;
  line.set_level(true);  // dry with an active-low probe
  drivers::LeakProbe probe(line, clock, {false, 0});
  bool leak = true;
  ASSERT_EQ(probe.read(leak), Status::kOk);
  EXPECT_FALSE(leak);
  line.set_level(false);
  ASSERT_EQ(probe.read(leak), Status::kOk);
  EXPECT_TRUE(leak);
  line.set_fail(true);
  leak = false;
  EXPECT_EQ(probe.read(leak), Status::kBusError);
  EXPECT_TRUE(leak);  // last debounced state kept
  EXPECT_EQ(probe.read_errors(), 1u);
}

}  // namespace
