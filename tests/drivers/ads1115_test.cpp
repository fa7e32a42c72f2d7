// ADS1115 power-sense driver against the register-level fake: start-up read-back, single-shot timing, the
// Power Sense Module scaling, bus faults.
#include "drivers/ads1115/ads1115.hpp"

#include <gtest/gtest.h>

#include "host_sim/chips/fake_ads1115.hpp"
#include "host_sim/chips/fake_i2c.hpp"
#include "host_sim/chips/manual_clock.hpp"

namespace {

using drivers::Ads1115PowerSense;
using drivers::PowerSenseConfig;
using hal::Status;
using host_sim::chips::FakeAds1115;
using host_sim::chips::FakeI2cBus;
using host_sim::chips::ManualClock;

struct Ads1115Rig {
  ManualClock clock;
  FakeI2cBus bus;
  FakeAds1115 chip{clock};
  PowerSenseConfig cfg;
  Ads1115Rig() { bus.attach(0x48, &chip); }
  /// The PSM's outputs for a pack at `volts` delivering `amps`.
  void feed(double volts, double amps) {
    chip.set_input_v(cfg.voltage_channel, volts / cfg.volts_per_volt);
    chip.set_input_v(cfg.current_channel, cfg.amps_offset_v + amps / cfg.amps_per_volt);
  }
  /// Runs the driver every 1 ms until a sample arrives (at most `max_ms`).
  Status sample(Ads1115PowerSense& d, hal::PowerSample& s, int max_ms = 100) {
    for (int k = 0; k < max_ms; ++k) {
      clock.advance_ns(1'000'000);
      const Status st = d.read(s);
      if (st != Status::kNotReady) return st;
    }
    return Status::kNotReady;
  }
};

TEST(Ads1115, StartWordFollowsTheConfigRegisterLayout) {
  // AIN2 single-ended (MUX 110), ±4.096 V (PGA 001), single-shot, 128 SPS (DR 100), comparator off, OS = 1.
  EXPECT_EQ(drivers::ads1115_start_word(2, drivers::Ads1115Pga::k4096mV, drivers::Ads1115Rate::k128), 0xE383);
  // The power-on value is AIN0/AIN1 differential, ±2.048 V, single-shot, 128 SPS: 0x8583.
  EXPECT_EQ(drivers::ads1115_config::kReset, 0x8583);
}

TEST(Ads1115, InitWritesAndReadsBackTheConfiguration) {
  Ads1115Rig r;
  r.bus.set_recording(true);
  Ads1115PowerSense d(r.bus, r.clock, r.cfg);
  ASSERT_EQ(d.init(), Status::kOk);
  ASSERT_GE(r.bus.log().size(), 3u);
  EXPECT_EQ(r.bus.log()[0].tx.size(), 3u);
  EXPECT_EQ(r.bus.log()[0].tx[0], 0x01);  // pointer: config
  EXPECT_EQ(r.bus.log()[1].rx_len, 2u);
  // Converting AIN2 now: OS reads 0.
  EXPECT_EQ(r.chip.config() & 0x8000, 0);
}

TEST(Ads1115, ScalesThePowerSenseModuleOutputs) {
  Ads1115Rig r;
  Ads1115PowerSense d(r.bus, r.clock, r.cfg);
  ASSERT_EQ(d.init(), Status::kOk);
  r.feed(15.2, 12.5);
  hal::PowerSample s;
  ASSERT_EQ(r.sample(d, s), Status::kOk);
  EXPECT_TRUE(s.valid);
  // One LSB at ±4.096 V is 125 µV: 1.4 mV of battery voltage, 4.7 mA of current.
  EXPECT_NEAR(s.voltage_v, 15.2, 0.002);
  EXPECT_NEAR(s.current_a, 12.5, 0.005);
  EXPECT_EQ(r.chip.conversions(), 2);
  // The next sample follows the inputs.
  r.feed(13.1, 40.0);
  ASSERT_EQ(r.sample(d, s), Status::kOk);
  EXPECT_NEAR(s.voltage_v, 13.1, 0.002);
  EXPECT_NEAR(s.current_a, 40.0, 0.005);
}

TEST(Ads1115, NeverReadsBeforeTheConversionTime) {
  Ads1115Rig r;
  Ads1115PowerSense d(r.bus, r.clock, r.cfg);
  ASSERT_EQ(d.init(), Status::kOk);
  r.feed(15.0, 5.0);
  hal::PowerSample s;
  // Two conversions at 128 SPS (7.8 ms each, +10 % margin): nothing before ~17 ms.
  int ms = 0;
  Status st = Status::kNotReady;
  while (st == Status::kNotReady && ms < 100) {
    r.clock.advance_ns(1'000'000);
    ++ms;
    st = d.read(s);
  }
  ASSERT_EQ(st, Status::kOk);
  EXPECT_GE(ms, 17);
  EXPECT_LE(ms, 19);
}

TEST(Ads1115, BusErrorsAreReportedAndTheDriverRecovers) {
  Ads1115Rig r;
  Ads1115PowerSense d(r.bus, r.clock, r.cfg);
  ASSERT_EQ(d.init(), Status::kOk);
  r.feed(14.0, 3.0);
  hal::PowerSample s;
  r.clock.advance_ns(9'000'000);
  r.bus.fail_next(1, Status::kNack);
  EXPECT_EQ(d.read(s), Status::kNack);
  EXPECT_EQ(d.bus_errors(), 1u);
  ASSERT_EQ(r.sample(d, s), Status::kOk);
  EXPECT_NEAR(s.voltage_v, 14.0, 0.002);
}

TEST(Ads1115, MissingOrForeignChipIsRefusedAtStart) {
  ManualClock clock;
  FakeI2cBus empty;
  Ads1115PowerSense none(empty, clock, PowerSenseConfig{});
  EXPECT_EQ(none.init(), Status::kNack);
  // A device that does not hold the config word (reads back zeros).
  struct Deaf final : host_sim::chips::FakeI2cDevice {
    hal::Status transact(std::span<const uint8_t>, std::span<uint8_t> rx) noexcept override {
      for (auto& b : rx) b = 0;
      return hal::Status::kOk;
    }
  } deaf;
  FakeI2cBus bus;
  bus.attach(0x48, &deaf);
  Ads1115PowerSense foreign(bus, clock, PowerSenseConfig{});
  EXPECT_EQ(foreign.init(), Status::kBadData);
  hal::PowerSample s;
  EXPECT_EQ(foreign.read(s), Status::kNotReady);
}

TEST(Ads1115, ValidateNamesTheField) {
  PowerSenseConfig c;
  EXPECT_EQ(drivers::validate(c), nullptr);
  c.current_channel = c.voltage_channel;
  EXPECT_STREQ(drivers::validate(c), "voltage_channel and current_channel must differ");
  c = {};
  c.address = 0x40;
  EXPECT_STREQ(drivers::validate(c), "address must be 0x48..0x4B");
  c = {};
  c.volts_per_volt = 0.0;
  EXPECT_STREQ(drivers::validate(c), "volts_per_volt must be > 0");
}

}  // namespace
