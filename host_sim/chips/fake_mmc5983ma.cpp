#include "host_sim/chips/fake_mmc5983ma.hpp"

#include <algorithm>
#include <cmath>

namespace host_sim::chips {

namespace {
constexpr double kCountsPerUt = 163.84;
constexpr int64_t kMeasNs[4] = {8'000'000, 4'000'000, 2'000'000, 500'000};
constexpr double kCmHz[8] = {0, 1, 10, 20, 50, 100, 200, 1000};
}  // namespace

FakeMmc5983ma::FakeMmc5983ma(hal::Clock& clock, uint8_t product_id, uint64_t seed) noexcept
    : clock_(clock), product_id_(product_id), rng_(seed) {
  reset_registers();
}

void FakeMmc5983ma::reset_registers() noexcept {
  regs_.fill(0);
  regs_[0x2F] = product_id_;
  field_done_ns_ = temp_done_ns_ = next_continuous_ns_ = -1;
}

void FakeMmc5983ma::latch_field() noexcept {
  uint32_t c[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const double ut = polarity_ * field_ut_[i] + offset_ut_[i] + noise_std_ut_ * n01_(rng_);
    const double counts = std::nearbyint(131072.0 + ut * kCountsPerUt);
    c[i] = static_cast<uint32_t>(std::clamp(counts, 0.0, 262143.0));
  }
  for (std::size_t i = 0; i < 3; ++i) {
    regs_[2 * i] = static_cast<uint8_t>(c[i] >> 10);
    regs_[2 * i + 1] = static_cast<uint8_t>((c[i] >> 2) & 0xFF);
  }
  regs_[6] = static_cast<uint8_t>(((c[0] & 3) << 6) | ((c[1] & 3) << 4) | ((c[2] & 3) << 2));
  regs_[0x08] |= 0x01;
}

void FakeMmc5983ma::update(int64_t now) noexcept {
  if (frozen_) return;
  if (field_done_ns_ >= 0 && now >= field_done_ns_) {
    field_done_ns_ = -1;
    latch_field();
  }
  if (temp_done_ns_ >= 0 && now >= temp_done_ns_) {
    temp_done_ns_ = -1;
    regs_[0x07] = static_cast<uint8_t>(std::clamp(std::nearbyint((temperature_c_ + 75.0) / 0.8), 0.0, 255.0));
    regs_[0x08] |= 0x02;
  }
  const uint8_t c2 = regs_[0x0B];
  if ((c2 & 0x08) && (c2 & 0x07)) {
    const auto period = static_cast<int64_t>(1e9 / kCmHz[c2 & 0x07]);
    if (next_continuous_ns_ < 0) next_continuous_ns_ = now + period;
    while (now >= next_continuous_ns_) {
      latch_field();
      next_continuous_ns_ += period;
    }
  } else {
    next_continuous_ns_ = -1;
  }
}

hal::Status FakeMmc5983ma::transfer(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  if (tx.size() != rx.size() || tx.empty()) return hal::Status::kInvalidArgument;
  if (fail_count_ > 0) {
    --fail_count_;
    return fail_status_;
  }
  const int64_t now = clock_.now_ns();
  update(now);
  const bool read = (tx[0] & 0x80) != 0;
  uint8_t addr = tx[0] & 0x3F;
  rx[0] = 0;
  for (std::size_t i = 1; i < tx.size(); ++i) {
    if (read) {
      rx[i] = regs_[addr];
    } else {
      rx[i] = 0;
      const uint8_t v = tx[i];
      if (addr == 0x08) {
        regs_[0x08] = static_cast<uint8_t>(regs_[0x08] & ~(v & 0x03));  // write 1 to clear
      } else if (addr == 0x09) {
        // Control0 bits are self-clearing commands.
        if (v & 0x08) {
          polarity_ = 1;
          ++set_pulses_;
        }
        if (v & 0x10) {
          polarity_ = -1;
          ++reset_pulses_;
        }
        if (v & 0x01) {
          regs_[0x08] = static_cast<uint8_t>(regs_[0x08] & ~0x01);
          field_done_ns_ = now + kMeasNs[regs_[0x0A] & 3];
        }
        if (v & 0x02) {
          regs_[0x08] = static_cast<uint8_t>(regs_[0x08] & ~0x02);
          temp_done_ns_ = now + 2'000'000;
        }
      } else if (addr == 0x0A && (v & 0x80)) {
        reset_registers();
      } else if (addr >= 0x0A && addr <= 0x0C) {
        regs_[addr] = v;
      }
    }
    addr = static_cast<uint8_t>((addr + 1) & 0x3F);
  }
  return hal::Status::kOk;
}

}  // namespace host_sim::chips
