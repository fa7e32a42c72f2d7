#include "drivers/pca9685/pca9685.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstring>

#include "drivers/esc_pwm/esc_pwm.hpp"
#include "host_sim/chips/fake_gpio.hpp"
#include "host_sim/chips/fake_i2c.hpp"
#include "host_sim/chips/fake_pca9685.hpp"
#include "host_sim/chips/manual_clock.hpp"

namespace {

using drivers::EscPwm;
using drivers::Pca9685;
using drivers::Pca9685Config;
using hal::Status;
using host_sim::chips::FakeI2cBus;
using host_sim::chips::FakePca9685;
using host_sim::chips::ManualClock;

TEST(Pca9685Prescale, DatasheetFormulaBothOscillators) {
  EXPECT_EQ(drivers::pca9685_prescale(24.576e6, 50.0), 119);
  EXPECT_EQ(drivers::pca9685_prescale(24.576e6, 400.0), 14);
  EXPECT_EQ(drivers::pca9685_prescale(25.0e6, 50.0), 121);  // round(122.07) − 1
  EXPECT_EQ(drivers::pca9685_prescale(25.0e6, 400.0), 14);  // round(15.26) − 1
  EXPECT_EQ(drivers::pca9685_prescale(25.0e6, 200.0), 30);  // datasheet §7.3.5 example: 200 Hz → 30 (0x1E)
  EXPECT_EQ(drivers::pca9685_prescale(25.0e6, 5000.0), 3);  // hardware minimum
  EXPECT_EQ(drivers::pca9685_prescale(25.0e6, 10.0), 255);
}

struct Pca9685Rig {
  ManualClock clock;
  FakeI2cBus bus;
  FakePca9685 chip;
  Pca9685Rig() { bus.attach(0x40, &chip); }
};

struct Case {
  double osc_hz;
  bool external;
  double pwm_hz;
  uint8_t prescale;
  uint16_t t1100, t1500, t1900;
};

class Pca9685Init : public ::testing::TestWithParam<Case> {};

TEST_P(Pca9685Init, RegisterWritesAndTicks) {
  const Case c = GetParam();
  Pca9685Rig r;
  r.bus.set_recording(true);
  Pca9685Config cfg;
  cfg.oscillator_hz = c.osc_hz;
  cfg.external_clock = c.external;
  cfg.pwm_hz = c.pwm_hz;
  Pca9685 pca(r.bus, r.clock, cfg);
  EXPECT_EQ(pca.prescale(), c.prescale);
  const int64_t t0 = r.clock.now_ns();
  ASSERT_EQ(pca.init(pca.us_to_ticks(1500.0)), Status::kOk);
  EXPECT_GE(r.clock.now_ns() - t0, 500'000);  // oscillator settle wait
  // Register-level effects: prescale took (SLEEP was set when written), chip awake, AI on, EXTCLK as
  // configured.
  EXPECT_EQ(r.chip.reg(0xFE), c.prescale);
  EXPECT_EQ(r.chip.ignored_prescale_writes(), 0);
  EXPECT_FALSE(r.chip.sleeping());
  EXPECT_EQ((r.chip.reg(0x00) & 0x40) != 0, c.external);
  EXPECT_EQ(r.chip.reg(0x00) & 0x20, 0x20);
  EXPECT_EQ(r.chip.reg(0x01), 0x04);
  // First transaction: MODE1 = SLEEP|AI before anything else.
  ASSERT_FALSE(r.bus.log().empty());
  EXPECT_EQ(r.bus.log()[0].tx, (std::vector<uint8_t>{0x00, 0x30}));
  if (c.external) {
    EXPECT_EQ(r.bus.log()[1].tx, (std::vector<uint8_t>{0x00, 0x70}));
  }
  EXPECT_EQ(pca.us_to_ticks(1100.0), c.t1100);
  EXPECT_EQ(pca.us_to_ticks(1500.0), c.t1500);
  EXPECT_EQ(pca.us_to_ticks(1900.0), c.t1900);
  for (int ch = 0; ch < 16; ++ch) EXPECT_EQ(r.chip.off_ticks(ch), c.t1500) << ch;
  // µs → ticks → µs within half a tick.
  const double tick_us = (c.prescale + 1.0) / c.osc_hz * 1e6;
  EXPECT_NEAR(r.chip.pulse_us(3), 1500.0, tick_us / 2 + 1e-9);
}

// Ticks: us · f_osc / (prescale + 1), rounded. 24.576 MHz/119: 4.8828 µs per count; /14: 0.6104 µs.
INSTANTIATE_TEST_SUITE_P(BothOscillators, Pca9685Init,
                         ::testing::Values(Case{24.576e6, true, 50.0, 119, 225, 307, 389},
                                           Case{24.576e6, true, 400.0, 14, 1802, 2458, 3113},
                                           Case{25.0e6, false, 50.0, 121, 225, 307, 389},
                                           Case{25.0e6, false, 400.0, 14, 1833, 2500, 3167}));

TEST(Pca9685, ExactFrequencyWithNavigatorClock) {
  Pca9685Rig r;
  Pca9685 pca(r.bus, r.clock, {0x40, 24.576e6, true, 400.0, true});
  ASSERT_EQ(pca.init(0), Status::kOk);
  EXPECT_DOUBLE_EQ(pca.actual_pwm_hz(), 400.0);
  EXPECT_DOUBLE_EQ(r.chip.pwm_hz(), 400.0);
}

TEST(Pca9685, NackAtInitIsReported) {
  Pca9685Rig r;
  Pca9685 pca(r.bus, r.clock, {});
  r.bus.fail_next(1, Status::kNack);
  EXPECT_EQ(pca.init(300), Status::kNack);
  FakeI2cBus empty;
  Pca9685 missing(empty, r.clock, {});
  EXPECT_EQ(missing.init(300), Status::kNack);
}

TEST(Pca9685, AllOffSetsFullOffEverywhere) {
  Pca9685Rig r;
  Pca9685 pca(r.bus, r.clock, {});
  ASSERT_EQ(pca.init(300), Status::kOk);
  ASSERT_EQ(pca.all_off(), Status::kOk);
  for (int ch = 0; ch < 16; ++ch) EXPECT_EQ(r.chip.pulse_us(ch), 0.0);
}

TEST(Pca9685, BlockWriteUsesAutoIncrement) {
  Pca9685Rig r;
  Pca9685 pca(r.bus, r.clock, {});
  ASSERT_EQ(pca.init(300), Status::kOk);
  const uint16_t t[3] = {100, 200, 4096};
  ASSERT_EQ(pca.set_ticks_block(13, t), Status::kOk);
  EXPECT_EQ(r.chip.off_ticks(13), 100);
  EXPECT_EQ(r.chip.off_ticks(14), 200);
  EXPECT_EQ(r.chip.reg(0x06 + 4 * 15 + 1), 0x10);  // full ON bit
  EXPECT_EQ(pca.set_ticks_block(14, t), Status::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------------- ESC mapping

struct EscRig {
  Pca9685Rig r;
  host_sim::chips::FakeGpioLine oe;
  Pca9685 pca{r.bus, r.clock, {0x40, 24.576e6, true, 400.0, true}};
};

TEST(EscPwm, MappingEndpointsDeadbandReversed) {
  drivers::EscChannelConfig c;
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, 0.0), 1500.0);
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, 1.0), 1900.0);
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, -1.0), 1100.0);
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, 0.5), 1700.0);
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, 2.0), 1900.0);
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, std::nan("")), 1500.0);
  c.deadband_us = 25.0;
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, 1e-9), 1525.0 + 1e-9 * 375.0);
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, -1.0), 1100.0);
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, 0.0), 1500.0);
  c.reversed = true;
  EXPECT_DOUBLE_EQ(EscPwm::command_to_us(c, 1.0), 1100.0);
}

TEST(EscPwm, NeutralOnInitDisarmAndDestructor) {
  EscRig e;
  {
    EscPwm esc(e.pca, e.r.clock, drivers::default_esc_pwm_config(), &e.oe);
    ASSERT_EQ(esc.init(), Status::kOk);
    EXPECT_FALSE(e.oe.level());  // /OE active low: driven low = outputs on
    for (int ch = 0; ch < 16; ++ch) EXPECT_EQ(e.r.chip.off_ticks(ch), 2458) << ch;
    std::array<double, 8> u{};
    u.fill(0.75);
    // Disarmed: write() gives neutral whatever it is asked.
    ASSERT_EQ(esc.write(u), Status::kOk);
    EXPECT_EQ(e.r.chip.off_ticks(0), 2458);
    ASSERT_EQ(esc.arm(), Status::kOk);
    ASSERT_EQ(esc.write(u), Status::kOk);
    EXPECT_EQ(e.r.chip.off_ticks(0), e.pca.us_to_ticks(1800.0));
    EXPECT_NEAR(e.r.chip.pulse_us(7), 1800.0, 0.31);
    esc.disarm();
    for (int ch = 0; ch < 16; ++ch) EXPECT_EQ(e.r.chip.off_ticks(ch), 2458) << ch;
    ASSERT_EQ(esc.arm(), Status::kOk);
    ASSERT_EQ(esc.write(u), Status::kOk);
    EXPECT_EQ(e.r.chip.off_ticks(5), e.pca.us_to_ticks(1800.0));
  }
  // Destructor: every channel back to 1500 µs.
  for (int ch = 0; ch < 16; ++ch) EXPECT_NEAR(e.r.chip.pulse_us(ch), 1500.0, 0.31) << ch;
}

TEST(EscPwm, SlewLimitAndChannelMap) {
  EscRig e;
  auto cfg = drivers::default_esc_pwm_config();
  cfg.slew_us_per_s = 1000.0;  // 1 µs per ms
  cfg.channels[0].pwm_channel = 15;
  cfg.channels[7].pwm_channel = 0;
  cfg.channels[2].reversed = true;
  EscPwm esc(e.pca, e.r.clock, cfg, nullptr);
  ASSERT_EQ(esc.init(), Status::kOk);
  ASSERT_EQ(esc.arm(), Status::kOk);
  std::array<double, 8> u{};
  u.fill(1.0);
  e.r.clock.advance_ns(10'000'000);  // 10 ms → at most 10 µs
  ASSERT_EQ(esc.write(u), Status::kOk);
  EXPECT_DOUBLE_EQ(esc.pulse_us()[0], 1510.0);
  EXPECT_DOUBLE_EQ(esc.pulse_us()[2], 1490.0);
  EXPECT_EQ(e.r.chip.off_ticks(15), e.pca.us_to_ticks(1510.0));
  e.r.clock.advance_ns(1'000'000'000);
  ASSERT_EQ(esc.write(u), Status::kOk);
  EXPECT_DOUBLE_EQ(esc.pulse_us()[0], 1900.0);
  EXPECT_EQ(e.r.chip.off_ticks(0), e.pca.us_to_ticks(1900.0));  // thruster 7 on channel 0
  // neutral() bypasses the slew limit.
  esc.neutral();
  EXPECT_DOUBLE_EQ(esc.pulse_us()[0], 1500.0);
  EXPECT_EQ(e.r.chip.off_ticks(15), 2458);
}

TEST(EscPwm, RejectsBadConfig) {
  EscRig e;
  auto cfg = drivers::default_esc_pwm_config();
  cfg.channels[1].pwm_channel = 0;  // duplicate
  EscPwm dup(e.pca, e.r.clock, cfg, nullptr);
  EXPECT_EQ(dup.init(), Status::kInvalidArgument);
  cfg = drivers::default_esc_pwm_config();
  cfg.channels[3].max_us = 2600.0;  // longer than the 2500 µs period at 400 Hz
  EscPwm longp(e.pca, e.r.clock, cfg, nullptr);
  EXPECT_EQ(longp.init(), Status::kInvalidArgument);
  std::array<double, 8> u{};
  EXPECT_EQ(longp.write(u), Status::kNotReady);
  EXPECT_EQ(longp.arm(), Status::kNotReady);
}

TEST(EscPwm, WriteErrorsAreCountedAndReturned) {
  EscRig e;
  EscPwm esc(e.pca, e.r.clock, drivers::default_esc_pwm_config(), nullptr);
  ASSERT_EQ(esc.init(), Status::kOk);
  e.r.bus.fail_next(1, Status::kTimeout);
  std::array<double, 8> u{};
  EXPECT_EQ(esc.write(u), Status::kTimeout);
  EXPECT_EQ(esc.write_errors(), 1u);
}

/// Delegates to a real EscPwm and, when neutral() runs (from the signal handler), reports on stderr whether
/// every channel of the fake chip holds the 1500 µs count.
class CheckingOutput final : public hal::ThrusterOutput {
 public:
  CheckingOutput(EscPwm& esc, FakePca9685& chip) : esc_(esc), chip_(chip) {}
  Status arm() noexcept override { return esc_.arm(); }
  void disarm() noexcept override { esc_.disarm(); }
  bool armed() const noexcept override { return esc_.armed(); }
  Status write(const std::array<double, 8>& u) noexcept override { return esc_.write(u); }
  void neutral() noexcept override {
    esc_.neutral();
    bool ok = true;
    for (int ch = 0; ch < 16; ++ch) ok = ok && chip_.off_ticks(ch) == 2458;
    const char* msg = ok ? "ALL-CHANNELS-NEUTRAL\n" : "NOT-NEUTRAL\n";
    (void)!::write(2, msg, std::strlen(msg));
  }

 private:
  EscPwm& esc_;
  FakePca9685& chip_;
};

[[noreturn]] void arm_drive_and_signal() {
  EscRig e;
  EscPwm esc(e.pca, e.r.clock, drivers::default_esc_pwm_config(), nullptr);
  if (esc.init() != Status::kOk || esc.arm() != Status::kOk) std::_Exit(3);
  std::array<double, 8> u{};
  u.fill(0.9);
  if (esc.write(u) != Status::kOk || e.r.chip.off_ticks(0) == 2458) std::_Exit(4);
  CheckingOutput out(esc, e.r.chip);
  drivers::install_neutral_on_signal(&out);
  std::raise(SIGTERM);
  std::_Exit(5);  // not reached: the handler re-raises with the default action
}

TEST(EscPwmDeathTest, SignalPutsEveryChannelToNeutralThenTerminates) {
#ifdef ROV_UNDER_EMULATION
  // qemu-user cannot re-exec a foreign binary, which the threadsafe style does.
  GTEST_FLAG_SET(death_test_style, "fast");
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");
#endif
  EXPECT_EXIT(arm_drive_and_signal(), ::testing::KilledBySignal(SIGTERM), "ALL-CHANNELS-NEUTRAL");
}

}  // namespace
