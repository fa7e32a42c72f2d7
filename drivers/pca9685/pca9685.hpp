#pragma once
/// NXP PCA9685 16-channel 12-bit PWM controller (datasheet Rev. 4, 16 April 2015), driven over hal::I2cBus.
/// Used here as the ESC signal generator: each channel's pulse starts at count 0 and ends at LEDn_OFF.
#include <array>
#include <cstdint>
#include <span>

#include "hal/buses.hpp"
#include "hal/clock.hpp"
#include "hal/status.hpp"

namespace drivers {

/// Register addresses, datasheet §7.3 Table 4 "Register summary".
enum class Pca9685Register : uint8_t {
  kMode1 = 0x00,
  kMode2 = 0x01,
  kSubAdr1 = 0x02,
  kSubAdr2 = 0x03,
  kSubAdr3 = 0x04,
  kAllCallAdr = 0x05,
  kLed0OnL = 0x06,  ///< LEDn_ON_L = 0x06 + 4n, then ON_H, OFF_L, OFF_H
  kAllLedOnL = 0xFA,
  kAllLedOnH = 0xFB,
  kAllLedOffL = 0xFC,
  kAllLedOffH = 0xFD,
  kPreScale = 0xFE,
  kTestMode = 0xFF,
};

/// MODE1 bits, datasheet §7.3.1 Table 5.
namespace pca9685_mode1 {
inline constexpr uint8_t kRestart = 0x80;
inline constexpr uint8_t kExtClk = 0x40;
inline constexpr uint8_t kAutoIncrement = 0x20;
inline constexpr uint8_t kSleep = 0x10;
inline constexpr uint8_t kAllCall = 0x01;
}  // namespace pca9685_mode1
/// MODE2 bits, datasheet §7.3.2 Table 6.
namespace pca9685_mode2 {
inline constexpr uint8_t kInvert = 0x10;
inline constexpr uint8_t kOutputChangeOnAck = 0x08;
inline constexpr uint8_t kOutDrvTotemPole = 0x04;
}  // namespace pca9685_mode2
/// Bit 4 of LEDn_ON_H / LEDn_OFF_H: full ON / full OFF (datasheet §7.3.3); OFF wins over ON.
inline constexpr uint8_t kPca9685FullBit = 0x10;
inline constexpr int kPca9685Channels = 16;
inline constexpr int kPca9685Counts = 4096;

struct Pca9685Config {
  uint8_t address = 0x40;
  /// Internal oscillator 25 MHz (datasheet §7.3.5); the Navigator board feeds EXTCLK with 24.576 MHz.
  double oscillator_hz = 25.0e6;
  bool external_clock = false;
  double pwm_hz = 50.0;
  bool totem_pole = true;  ///< MODE2 OUTDRV (ESC inputs are logic inputs: totem pole)
};

/// PRE_SCALE = round(f_osc / (4096 · f_pwm)) − 1 (datasheet §7.3.5 equation 1), clamped to the hardware range
/// 3..255 (writes below 3 are forced to 3 by the chip). 24.576 MHz: 50 Hz → 119, 400 Hz → 14.
[[nodiscard]] constexpr uint8_t pca9685_prescale(double oscillator_hz, double pwm_hz) noexcept {
  if (!(oscillator_hz > 0.0) || !(pwm_hz > 0.0)) return 255;
  const double exact = oscillator_hz / (4096.0 * pwm_hz);
  const double rounded = static_cast<double>(static_cast<int64_t>(exact + 0.5)) - 1.0;
  if (rounded < 3.0) return 3;
  if (rounded > 255.0) return 255;
  return static_cast<uint8_t>(rounded);
}

class Pca9685 {
 public:
  Pca9685(hal::I2cBus& bus, hal::Clock& clock, const Pca9685Config& config) noexcept;

  /// Start-up sequence (may wait 500 µs for the oscillator, datasheet §7.3.1.1): SLEEP, EXTCLK (set while
  /// sleeping, §7.3.1 note on EXTCLK), PRE_SCALE (only writable while SLEEP, §7.3.5), MODE2, every channel to
  /// `initial_ticks` via ALL_LED, wake, 500 µs, RESTART if it was set. Reads MODE1/PRE_SCALE back and returns
  /// kBadData when they do not hold what was written.
  [[nodiscard]] hal::Status init(uint16_t initial_ticks) noexcept;

  /// Pulse length in counts for a pulse of `pulse_us` (rounded to the nearest count, clamped 0..4095).
  [[nodiscard]] uint16_t us_to_ticks(double pulse_us) const noexcept;
  [[nodiscard]] double ticks_to_us(uint16_t ticks) const noexcept;
  [[nodiscard]] uint8_t prescale() const noexcept { return prescale_; }
  /// PWM frequency the chip really produces with this prescale: f_osc / (4096 · (prescale + 1)).
  [[nodiscard]] double actual_pwm_hz() const noexcept;

  /// One channel: ON = 0, OFF = ticks (ticks ≥ 4096 → full ON).
  [[nodiscard]] hal::Status set_ticks(int channel, uint16_t ticks) noexcept;
  /// Consecutive channels first..first+n−1 in one auto-increment transaction (MODE1 AI, §7.3.1).
  [[nodiscard]] hal::Status set_ticks_block(int first_channel, std::span<const uint16_t> ticks) noexcept;
  /// Every channel at once through ALL_LED_ON/OFF (§7.3.4).
  [[nodiscard]] hal::Status set_all_ticks(uint16_t ticks) noexcept;
  /// Orderly stop: ALL_LED_OFF_H full-OFF bit, every output low (§7.3.4, §7.3.3 full OFF).
  [[nodiscard]] hal::Status all_off() noexcept;
  /// Oscillator off (MODE1 SLEEP); outputs stop.
  [[nodiscard]] hal::Status sleep() noexcept;

  [[nodiscard]] const Pca9685Config& config() const noexcept { return config_; }

 private:
  [[nodiscard]] hal::Status write_reg(Pca9685Register reg, uint8_t value) noexcept;
  [[nodiscard]] hal::Status read_reg(Pca9685Register reg, uint8_t& value) noexcept;
  void wait_us(int64_t us) noexcept;

  hal::I2cBus& bus_;
  hal::Clock& clock_;
  Pca9685Config config_;
  uint8_t prescale_;
  uint8_t mode1_base_;
};

}  // namespace drivers
