#include "host_sim/chips/fake_ak09915.hpp"

#include <algorithm>
#include <cmath>

namespace host_sim::chips {

namespace {
double mode_hz(uint8_t mode) noexcept {
  switch (mode) {
    case 0x02:
      return 10;
    case 0x04:
      return 20;
    case 0x06:
      return 50;
    case 0x08:
      return 100;
    case 0x0A:
      return 200;
    case 0x0C:
      return 1;
    default:
      return 0;
  }
}
}  // namespace

FakeAk09915::FakeAk09915(hal::Clock& clock, uint8_t device_id, uint64_t seed) noexcept
    : clock_(clock), device_id_(device_id), rng_(seed) {
  reset_registers();
}

void FakeAk09915::reset_registers() noexcept {
  regs_.fill(0);
  regs_[0x00] = 0x48;
  regs_[0x01] = device_id_;
  next_sample_ns_ = -1;
}

uint8_t FakeAk09915::next_address(uint8_t a) noexcept {
  if (a == 0x03) return 0x10;
  if (a == 0x18) return 0x00;
  if (a == 0x32) return 0x30;
  return static_cast<uint8_t>(a + 1);
}

void FakeAk09915::update(int64_t now) noexcept {
  const double hz = mode_hz(regs_[0x31] & 0x1F);
  if (hz <= 0 || frozen_) {
    if (hz <= 0) next_sample_ns_ = -1;
    return;
  }
  const auto period = static_cast<int64_t>(1e9 / hz);
  if (next_sample_ns_ < 0) next_sample_ns_ = now + period;
  while (now >= next_sample_ns_) {
    next_sample_ns_ += period;
    if (regs_[0x10] & 0x01) regs_[0x10] |= 0x02;  // previous sample unread: data overrun
    bool overflow = false;
    for (std::size_t i = 0; i < 3; ++i) {
      const double ut = field_ut_[i] + noise_std_ut_ * n01_(rng_);
      overflow = overflow || std::abs(ut) > 4912.0;
      const double c = std::clamp(std::nearbyint(ut / 0.15), -32752.0, 32752.0);
      const auto v = static_cast<uint16_t>(static_cast<int16_t>(c));
      regs_[0x11 + 2 * i] = static_cast<uint8_t>(v & 0xFF);
      regs_[0x12 + 2 * i] = static_cast<uint8_t>(v >> 8);
    }
    regs_[0x18] = overflow ? 0x08 : 0x00;
    regs_[0x10] |= 0x01;
  }
}

hal::Status FakeAk09915::transact(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  if (tx.empty()) return hal::Status::kInvalidArgument;
  update(clock_.now_ns());
  uint8_t addr = tx[0];
  for (std::size_t i = 1; i < tx.size(); ++i) {
    if (addr == 0x32) {
      if (tx[i] & 0x01) reset_registers();
    } else if (addr == 0x30 || addr == 0x31) {
      regs_[addr] = tx[i];
      if (addr == 0x31) next_sample_ns_ = -1;
    }
    addr = next_address(addr);
  }
  for (std::size_t i = 0; i < rx.size(); ++i) {
    rx[i] = regs_[addr];
    if (addr == 0x18) regs_[0x10] = 0x00;  // ST2 read: end of the read cycle, DRDY and DOR clear
    addr = next_address(addr);
  }
  return hal::Status::kOk;
}

}  // namespace host_sim::chips
