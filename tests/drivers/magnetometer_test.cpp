// MMC5983MA and AK09915 drivers against their register-level fakes, and the probe that picks one.
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/ak09915/ak09915.hpp"
#include "drivers/magnetometer/auto_magnetometer.hpp"
#include "drivers/mmc5983ma/mmc5983ma.hpp"
#include "host_sim/chips/fake_ak09915.hpp"
#include "host_sim/chips/fake_i2c.hpp"
#include "host_sim/chips/fake_mmc5983ma.hpp"
#include "host_sim/chips/manual_clock.hpp"

namespace {

using hal::Status;
using host_sim::chips::FakeAk09915;
using host_sim::chips::FakeI2cBus;
using host_sim::chips::FakeMmc5983ma;
using host_sim::chips::ManualClock;

constexpr int64_t kStepNs = 10'000'000;  // the loop's 100 Hz

/// Steps the clock at 100 Hz until the driver delivers a sample (or gives up).
Status next_sample(hal::Magnetometer& m, ManualClock& clock, hal::MagSample& out, int max_steps = 20) {
  Status s = Status::kNotReady;
  for (int i = 0; i < max_steps; ++i) {
    clock.advance_ns(kStepNs);
    s = m.read(out);
    if (s != Status::kNotReady) return s;
  }
  return s;
}

TEST(Mmc5983ma, IdentifiesByProductIdAndRefusesOthers) {
  ManualClock clock;
  FakeMmc5983ma chip(clock);
  drivers::Mmc5983ma mag(chip, clock, {});
  EXPECT_EQ(mag.identify(), Status::kOk);
  ASSERT_EQ(mag.init(), Status::kOk);
  EXPECT_EQ(chip.reg(0x0A), 0x00);  // BW 100 Hz
  EXPECT_EQ(chip.set_pulses(), 1);
  EXPECT_EQ(chip.reset_pulses(), 1);

  FakeMmc5983ma other(clock, 0x31);
  drivers::Mmc5983ma wrong(other, clock, {});
  EXPECT_EQ(wrong.identify(), Status::kNoDevice);
  EXPECT_EQ(wrong.init(), Status::kNoDevice);
  hal::MagSample s;
  EXPECT_EQ(wrong.read(s), Status::kNoDevice);
}

TEST(Mmc5983ma, ScalesAndRemovesTheBridgeOffsetWithSetReset) {
  ManualClock clock;
  FakeMmc5983ma chip(clock);
  chip.set_field_ut({21.0, -3.5, 44.25});
  chip.set_bridge_offset_ut({12.0, -30.0, 7.5});  // 10–60 % of the field: what SET/RESET is for
  drivers::Mmc5983ma mag(chip, clock, {});
  ASSERT_EQ(mag.init(), Status::kOk);
  hal::MagSample s;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
    EXPECT_TRUE(s.valid);
    // One count is 1/163.84 µT; half the difference of two rounded readings is within a count.
    EXPECT_NEAR(s.field_ut[0], 21.0, 0.01);
    EXPECT_NEAR(s.field_ut[1], -3.5, 0.01);
    EXPECT_NEAR(s.field_ut[2], 44.25, 0.01);
  }
  EXPECT_NEAR(mag.offset_ut()[0], 12.0, 0.01);
  EXPECT_NEAR(mag.offset_ut()[1], -30.0, 0.01);
  EXPECT_NEAR(mag.offset_ut()[2], 7.5, 0.01);
  // The offset drifts (temperature): the next pair follows it, the field output does not move.
  chip.set_bridge_offset_ut({-5.0, 2.0, 40.0});
  ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
  ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
  EXPECT_NEAR(s.field_ut[0], 21.0, 0.01);
  EXPECT_NEAR(s.field_ut[2], 44.25, 0.01);
  EXPECT_NEAR(mag.offset_ut()[2], 40.0, 0.01);
}

TEST(Mmc5983ma, ContinuousModeSubtractsTheStartUpOffset) {
  ManualClock clock;
  FakeMmc5983ma chip(clock);
  chip.set_field_ut({-15.0, 25.0, 40.0});
  chip.set_bridge_offset_ut({8.0, 8.0, -8.0});
  drivers::Mmc5983maConfig cfg;
  cfg.mode = drivers::Mmc5983maMode::kContinuous;
  drivers::Mmc5983ma mag(chip, clock, cfg);
  ASSERT_EQ(mag.init(), Status::kOk);
  EXPECT_EQ(chip.reg(0x0B), 0x08 | 5);  // Cmm_en, 100 Hz
  hal::MagSample s;
  ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
  EXPECT_NEAR(s.field_ut[0], -15.0, 0.01);
  EXPECT_NEAR(s.field_ut[1], 25.0, 0.01);
  EXPECT_NEAR(s.field_ut[2], 40.0, 0.01);
}

TEST(Mmc5983ma, MapsChipAxesAndReadsTemperature) {
  ManualClock clock;
  FakeMmc5983ma chip(clock);
  chip.set_field_ut({10.0, 20.0, 30.0});
  chip.set_noise_ut(0.05);
  chip.set_temperature_c(31.0);
  drivers::Mmc5983maConfig cfg;
  cfg.axes.axis = {1, 0, 2};
  cfg.axes.sign = {1, -1, -1};
  cfg.temperature_period = 3;
  drivers::Mmc5983ma mag(chip, clock, cfg);
  ASSERT_EQ(mag.init(), Status::kOk);
  hal::MagSample s;
  for (int k = 0; k < 6; ++k) ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
  EXPECT_NEAR(s.field_ut[0], 20.0, 0.3);
  EXPECT_NEAR(s.field_ut[1], -10.0, 0.3);
  EXPECT_NEAR(s.field_ut[2], -30.0, 0.3);
  EXPECT_NEAR(s.temperature_c, 31.0, 0.8);
}

TEST(Mmc5983ma, OverflowAtTheRailIsBadData) {
  ManualClock clock;
  FakeMmc5983ma chip(clock);
  chip.set_field_ut({20.0, 0.0, 40.0});
  drivers::Mmc5983ma mag(chip, clock, {});
  ASSERT_EQ(mag.init(), Status::kOk);
  hal::MagSample s;
  ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
  chip.set_field_ut({900.0, 0.0, 40.0});  // > 8 G: the 18-bit counter saturates
  EXPECT_EQ(next_sample(mag, clock, s), Status::kBadData);
  EXPECT_FALSE(s.valid);
  EXPECT_GE(mag.overflow_count(), 1u);
  chip.set_field_ut({20.0, 0.0, 40.0});
  EXPECT_EQ(next_sample(mag, clock, s), Status::kOk);
  EXPECT_TRUE(s.valid);
}

TEST(Mmc5983ma, StaleAndStuckData) {
  ManualClock clock;
  FakeMmc5983ma chip(clock);
  chip.set_field_ut({20.0, 5.0, 40.0});
  chip.set_noise_ut(0.05);
  drivers::Mmc5983ma mag(chip, clock, {});
  ASSERT_EQ(mag.init(), Status::kOk);
  hal::MagSample s;
  ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
  // Conversions stop completing: not ready at first, then kTimeout once older than the stale limit (250 ms).
  chip.set_frozen(true);
  clock.advance_ns(kStepNs);
  EXPECT_EQ(mag.read(s), Status::kNotReady);
  EXPECT_EQ(next_sample(mag, clock, s, 40), Status::kTimeout);
  EXPECT_FALSE(s.valid);
  chip.set_frozen(false);
  EXPECT_EQ(next_sample(mag, clock, s), Status::kOk);
  // A noiseless chip repeats the same frame: after stuck_frames pairs it is declared stuck.
  chip.set_noise_ut(0.0);
  Status last = Status::kOk;
  for (int k = 0; k < 60 && last == Status::kOk; ++k) last = next_sample(mag, clock, s);
  EXPECT_EQ(last, Status::kBadData);
  EXPECT_GE(mag.stuck_count(), 1u);
}

TEST(Ak09915, IdentifiesByWiaAndConfiguresContinuousMode) {
  ManualClock clock;
  FakeI2cBus bus;
  FakeAk09915 chip(clock);
  bus.attach(0x0C, &chip);
  drivers::Ak09915 mag(bus, clock, {});
  ASSERT_EQ(mag.init(), Status::kOk);
  EXPECT_EQ(chip.reg(0x31), 0x08);  // continuous mode 4, 100 Hz

  FakeAk09915 ak09916(clock, 0x09);  // same company, another device
  FakeI2cBus bus2;
  bus2.attach(0x0C, &ak09916);
  drivers::Ak09915 wrong(bus2, clock, {});
  EXPECT_EQ(wrong.init(), Status::kNoDevice);
  FakeI2cBus empty;
  drivers::Ak09915 absent(empty, clock, {});
  EXPECT_EQ(absent.identify(), Status::kNack);
}

TEST(Ak09915, ScalesLittleEndianCountsAndFlagsOverflow) {
  ManualClock clock;
  FakeI2cBus bus;
  FakeAk09915 chip(clock);
  bus.attach(0x0C, &chip);
  chip.set_field_ut({-18.3, 4.05, 47.1});
  drivers::Ak09915 mag(bus, clock, {});
  ASSERT_EQ(mag.init(), Status::kOk);
  hal::MagSample s;
  ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.field_ut[0], -18.3, 0.075);  // half an LSB of 0.15 µT
  EXPECT_NEAR(s.field_ut[1], 4.05, 0.075);
  EXPECT_NEAR(s.field_ut[2], 47.1, 0.075);
  // Nothing new until the next conversion (10 ms at 100 Hz): the same instant reads not ready.
  EXPECT_EQ(mag.read(s), Status::kNotReady);
  chip.set_field_ut({5000.0, 0.0, 0.0});
  EXPECT_EQ(next_sample(mag, clock, s), Status::kBadData);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(mag.overflow_count(), 1u);
  chip.set_field_ut({20.0, 0.0, 40.0});
  EXPECT_EQ(next_sample(mag, clock, s), Status::kOk);
}

TEST(Ak09915, StaleStuckAndOverrun) {
  ManualClock clock;
  FakeI2cBus bus;
  FakeAk09915 chip(clock);
  bus.attach(0x0C, &chip);
  chip.set_field_ut({20.0, 0.0, 40.0});
  chip.set_noise_ut(0.3);
  drivers::Ak09915 mag(bus, clock, {});
  ASSERT_EQ(mag.init(), Status::kOk);
  hal::MagSample s;
  ASSERT_EQ(next_sample(mag, clock, s), Status::kOk);
  clock.advance_ns(35'000'000);  // three conversions, two of them overwritten unread
  EXPECT_EQ(mag.read(s), Status::kOk);
  EXPECT_EQ(mag.overrun_count(), 1u);
  chip.set_frozen(true);
  EXPECT_EQ(next_sample(mag, clock, s, 40), Status::kTimeout);
  EXPECT_FALSE(s.valid);
  chip.set_frozen(false);
  EXPECT_EQ(next_sample(mag, clock, s), Status::kOk);
  chip.set_noise_ut(0.0);
  Status last = Status::kOk;
  for (int k = 0; k < 60 && last == Status::kOk; ++k) last = next_sample(mag, clock, s);
  EXPECT_EQ(last, Status::kBadData);
  EXPECT_GE(mag.stuck_count(), 1u);
}

TEST(AutoMagnetometer, IdentificationPicksTheDriver) {
  ManualClock clock;
  {
    FakeMmc5983ma mmc(clock);
    mmc.set_field_ut({20.0, 0.0, 40.0});
    mmc.set_noise_ut(0.05);
    FakeI2cBus bus;  // no AK09915 on it
    drivers::AutoMagnetometer mag(&mmc, &bus, clock, {}, {});
    ASSERT_EQ(mag.init(), Status::kOk);
    EXPECT_EQ(mag.model(), drivers::MagModel::kMmc5983ma);
    hal::MagSample s;
    EXPECT_EQ(next_sample(mag, clock, s), Status::kOk);
    EXPECT_NEAR(s.field_ut[2], 40.0, 0.3);
  }
  {
    FakeMmc5983ma absent(clock, 0x00);  // MISO reads zeros: nothing on that chip select
    FakeI2cBus bus;
    FakeAk09915 ak(clock);
    ak.set_field_ut({20.0, 0.0, 40.0});
    ak.set_noise_ut(0.3);
    bus.attach(0x0C, &ak);
    drivers::AutoMagnetometer mag(&absent, &bus, clock, {}, {});
    ASSERT_EQ(mag.init(), Status::kOk);
    EXPECT_EQ(mag.model(), drivers::MagModel::kAk09915);
    hal::MagSample s;
    EXPECT_EQ(next_sample(mag, clock, s), Status::kOk);
    EXPECT_NEAR(s.field_ut[0], 20.0, 1.5);
  }
  {
    FakeI2cBus bus;
    drivers::AutoMagnetometer mag(nullptr, &bus, clock, {}, {});
    EXPECT_EQ(mag.init(), Status::kNoDevice);
    EXPECT_EQ(mag.model(), drivers::MagModel::kNone);
  }
}

}  // namespace
