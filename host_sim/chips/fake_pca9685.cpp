#include "host_sim/chips/fake_pca9685.hpp"

namespace host_sim::chips {

FakePca9685::FakePca9685(double internal_hz, double external_hz) noexcept
    : internal_hz_(internal_hz), external_hz_(external_hz) {
  power_on_reset();
}

void FakePca9685::power_on_reset() noexcept {
  regs_.fill(0);
  regs_[0x00] = 0x11;  // SLEEP | ALLCALL
  regs_[0x01] = 0x04;  // OUTDRV
  regs_[0x02] = 0xE2;
  regs_[0x03] = 0xE4;
  regs_[0x04] = 0xE8;
  regs_[0x05] = 0xE0;
  for (int ch = 0; ch < 16; ++ch) regs_[static_cast<std::size_t>(0x06 + 4 * ch + 3)] = 0x10;  // LEDn full OFF
  regs_[0xFE] = 0x1E;
  pointer_ = 0;
}

void FakePca9685::write_register(uint8_t address, uint8_t value) noexcept {
  switch (address) {
    case 0x00: {
      uint8_t v = value;
      const uint8_t old = regs_[0];
      if (old & 0x40) v |= 0x40;  // EXTCLK is sticky
      // RESTART: writing 1 clears it; it reads 1 after SLEEP was set while PWM ran.
      if (value & 0x80) {
        v &= static_cast<uint8_t>(~0x80);
      } else {
        v = static_cast<uint8_t>((v & ~0x80) | (old & 0x80));
      }
      if ((v & 0x10) && !(old & 0x10)) v |= 0x80;  // going to sleep with outputs configured
      regs_[0] = v;
      break;
    }
    case 0xFE:
      if (regs_[0] & 0x10) {
        regs_[0xFE] = value < 3 ? 3 : value;
      } else {
        ++ignored_prescale_writes_;
      }
      break;
    case 0xFA:
    case 0xFB:
    case 0xFC:
    case 0xFD:
      for (int ch = 0; ch < 16; ++ch)
        regs_[static_cast<std::size_t>(0x06 + 4 * ch + (address - 0xFA))] = value;
      break;
    default:
      regs_[address] = value;
  }
}

hal::Status FakePca9685::transact(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  const bool ai = (regs_[0] & 0x20) != 0;
  if (!tx.empty()) {
    pointer_ = tx[0];
    for (std::size_t i = 1; i < tx.size(); ++i) {
      write_register(pointer_, tx[i]);
      if (ai) pointer_ = static_cast<uint8_t>(pointer_ + 1);
    }
  }
  for (auto& b : rx) {
    // ALL_LED registers read back as 0 (§7.3.4).
    b = (pointer_ >= 0xFA && pointer_ <= 0xFD) ? 0 : regs_[pointer_];
    if (ai) pointer_ = static_cast<uint8_t>(pointer_ + 1);
  }
  return hal::Status::kOk;
}

double FakePca9685::pwm_hz() const noexcept {
  const double osc = (regs_[0] & 0x40) ? external_hz_ : internal_hz_;
  return osc / (4096.0 * (regs_[0xFE] + 1.0));
}

uint16_t FakePca9685::off_ticks(int channel) const noexcept {
  const std::size_t b = static_cast<std::size_t>(0x06 + 4 * channel);
  return static_cast<uint16_t>(regs_[b + 2] | ((regs_[b + 3] & 0x0F) << 8));
}

double FakePca9685::pulse_us(int channel) const noexcept {
  if (channel < 0 || channel > 15 || sleeping()) return 0.0;
  const std::size_t b = static_cast<std::size_t>(0x06 + 4 * channel);
  const double period_us = 1e6 / pwm_hz();
  if (regs_[b + 3] & 0x10) return 0.0;        // full OFF wins over full ON
  if (regs_[b + 1] & 0x10) return period_us;  // full ON
  const int on = regs_[b] | ((regs_[b + 1] & 0x0F) << 8);
  const int off = off_ticks(channel);
  const int high = off >= on ? off - on : 4096 - on + off;
  return period_us * high / 4096.0;
}

}  // namespace host_sim::chips
