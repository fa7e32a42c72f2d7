#pragma once
/// Register-level PCA9685 (NXP datasheet Rev. 4): 256-byte register file with the chip's reset values (§7.3
/// Table 4: MODE1 0x11, MODE2 0x04, PRE_SCALE 0x1E), auto-increment when MODE1.AI, PRE_SCALE writes ignored
/// unless SLEEP (§7.3.5), EXTCLK sticky until power cycle (§7.3.1), RESTART cleared by writing 1 (§7.3.1.1),
/// ALL_LED writes load every channel (§7.3.4). Reports each channel's pulse width as an ESC would see it.
#include <array>
#include <cstdint>

#include "host_sim/chips/fake_i2c.hpp"

namespace host_sim::chips {

class FakePca9685 final : public FakeI2cDevice {
 public:
  /// `oscillator_hz`: what the board's clock really is (internal 25 MHz or the external 24.576 MHz); the chip
  /// uses the external one only after EXTCLK is set.
  explicit FakePca9685(double internal_hz = 25.0e6, double external_hz = 24.576e6) noexcept;
  [[nodiscard]] hal::Status transact(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept override;

  void power_on_reset() noexcept;
  [[nodiscard]] uint8_t reg(uint8_t address) const noexcept { return regs_[address]; }
  /// Pulse width the output produces (0 when off, sleeping, or full OFF); full ON returns the period.
  [[nodiscard]] double pulse_us(int channel) const noexcept;
  [[nodiscard]] uint16_t off_ticks(int channel) const noexcept;
  [[nodiscard]] double pwm_hz() const noexcept;
  [[nodiscard]] bool sleeping() const noexcept { return (regs_[0] & 0x10) != 0; }
  /// Count of PRE_SCALE writes the chip ignored because SLEEP was clear.
  [[nodiscard]] int ignored_prescale_writes() const noexcept { return ignored_prescale_writes_; }

 private:
  void write_register(uint8_t address, uint8_t value) noexcept;

  std::array<uint8_t, 256> regs_{};
  double internal_hz_;
  double external_hz_;
  uint8_t pointer_ = 0;
  int ignored_prescale_writes_ = 0;
};

}  // namespace host_sim::chips
