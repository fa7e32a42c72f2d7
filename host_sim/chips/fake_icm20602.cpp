#include "host_sim/chips/fake_icm20602.hpp"

#include <cmath>
#include <numbers>

#include "control/physics.hpp"

namespace host_sim::chips {

FakeIcm20602::FakeIcm20602(uint8_t who_am_i) noexcept : who_am_i_(who_am_i) {
  reset_registers();
}

void FakeIcm20602::reset_registers() noexcept {
  regs_.fill(0);
  regs_[0x1A] = 0x80;  // CONFIG reset value (ICM-20602 datasheet register map)
  regs_[0x6B] = 0x41;  // PWR_MGMT_1: SLEEP, CLKSEL = 1
  regs_[0x75] = who_am_i_;
  regs_[0x7A] = factory_ya_offset_h_;
}

hal::Status FakeIcm20602::transfer(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  if (tx.size() != rx.size() || tx.empty()) return hal::Status::kInvalidArgument;
  if (fail_count_ > 0) {
    --fail_count_;
    return fail_status_;
  }
  const bool read = (tx[0] & 0x80) != 0;
  uint8_t addr = tx[0] & 0x7F;
  rx[0] = miso_high_ ? 0xFF : 0x00;
  for (std::size_t i = 1; i < tx.size(); ++i) {
    if (read) {
      rx[i] = miso_high_ ? 0xFF : regs_[addr];
      if (addr == 0x3A) regs_[0x3A] = static_cast<uint8_t>(regs_[0x3A] & ~0x01);  // read clears DATA_RDY
    } else {
      rx[i] = miso_high_ ? 0xFF : 0x00;
      if (addr == 0x6B && (tx[i] & 0x80)) {
        reset_registers();
        ++resets_;
      } else if (addr != 0x75 && !(addr >= 0x3A && addr <= 0x48)) {
        regs_[addr] = tx[i];
      }
    }
    addr = static_cast<uint8_t>((addr + 1) & 0x7F);
  }
  return hal::Status::kOk;
}

namespace {
void put_be16(uint8_t* p, double raw) noexcept {
  double r = std::nearbyint(raw);
  if (!(r == r)) r = 0.0;
  if (r > 32767.0) r = 32767.0;
  if (r < -32768.0) r = -32768.0;
  const auto v = static_cast<uint16_t>(static_cast<int16_t>(r));
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v & 0xFF);
}
}  // namespace

void FakeIcm20602::set_sample(const std::array<double, 3>& gyro_radps,
                              const std::array<double, 3>& accel_mps2, double temperature_c) noexcept {
  if (regs_[0x6B] & 0x40) return;  // asleep: no conversions
  if (!stuck_) {
    const int gfs = (regs_[0x1B] >> 3) & 3;
    const int afs = (regs_[0x1C] >> 3) & 3;
    const double g_lsb_per_dps = 131.0 / static_cast<double>(1 << gfs);  // 131, 65.5, 32.8, 16.4
    const double a_lsb_per_g = 16384.0 / static_cast<double>(1 << afs);
    for (int i = 0; i < 3; ++i) {
      put_be16(&regs_[static_cast<std::size_t>(0x3B + 2 * i)],
               accel_mps2[static_cast<std::size_t>(i)] / control::kStandardGravityMps2 * a_lsb_per_g);
      put_be16(&regs_[static_cast<std::size_t>(0x43 + 2 * i)], gyro_radps[static_cast<std::size_t>(i)] *
                                                                   180.0 / std::numbers::pi *
                                                                   (gfs == 3 ? 16.4 : g_lsb_per_dps));
    }
    const bool mpu = who_am_i_ == 0x68;
    put_be16(&regs_[0x41], mpu ? (temperature_c - 36.53) * 340.0 : (temperature_c - 25.0) * 326.8);
  }
  regs_[0x3A] |= 0x01;
}

}  // namespace host_sim::chips
