#include "host_sim/chips/fake_ms5837.hpp"

#include <cmath>

namespace host_sim::chips {

FakeMs5837::FakeMs5837(hal::Clock& clock) noexcept : clock_(clock) {
  set_prom({0x0000, 34982, 36352, 20328, 22354, 26646, 26146}, true);
  set_raw(4958179, 6815414);
}

void FakeMs5837::set_prom(const drivers::Ms5837Prom& prom, bool fix_crc) noexcept {
  prom_ = prom;
  if (fix_crc) {
    prom_[0] = static_cast<uint16_t>((prom_[0] & 0x0FFF) | (drivers::ms5837_crc4(prom_) << 12));
  }
}

void FakeMs5837::set_environment(double pressure_pa, double temperature_c) noexcept {
  if (!std::isfinite(pressure_pa) || !std::isfinite(temperature_c)) return;
  const int64_t c1 = prom_[1], c5 = prom_[5], c6 = prom_[6];
  if (c6 == 0 || c1 == 0) return;
  // Temperature: TEMP = 2000 + dT·C6/2^23 → dT; D2 = C5·2^8 + dT.
  const double temp = temperature_c * 100.0;
  int64_t dt = static_cast<int64_t>(std::llround((temp - 2000.0) * 8388608.0 / static_cast<double>(c6)));
  int64_t d2 = 0;
  // The second-order term Ti depends on dT itself: a few fixed-point steps make the driver's TEMP2 hit the
  // target.
  for (int k = 0; k < 4; ++k) {
    d2 = (c5 << 8) + dt;
    d2 = d2 < 1 ? 1 : (d2 > 0xFFFFFF ? 0xFFFFFF : d2);
    const drivers::Ms5837Result r = drivers::ms5837_compensate(prom_, 1u << 23, static_cast<uint32_t>(d2));
    dt += static_cast<int64_t>(std::llround((temp - r.temp) * 8388608.0 / static_cast<double>(c6)));
  }
  // Pressure: P = (D1·SENS2/2^21 − OFF2)/2^13 with the second-order terms of this temperature is affine in
  // D1; find slope and offset from two evaluations of the driver's own formula and solve for D1.
  const uint32_t d2u = static_cast<uint32_t>(d2);
  const drivers::Ms5837Result probe = drivers::ms5837_compensate(prom_, 1u << 23, d2u);
  const double target = pressure_pa / 10.0;  // 0.1 mbar units
  const drivers::Ms5837Result probe2 = drivers::ms5837_compensate(prom_, 1u << 22, d2u);
  const double a = static_cast<double>(probe.p - probe2.p) / static_cast<double>((1u << 23) - (1u << 22));
  const double b = static_cast<double>(probe.p) - a * static_cast<double>(1u << 23);
  if (!(a > 0.0)) return;
  int64_t d1 = static_cast<int64_t>(std::llround((target - b) / a));
  d1 = d1 < 1 ? 1 : (d1 > 0xFFFFFF ? 0xFFFFFF : d1);
  d1_ = static_cast<uint32_t>(d1);
  d2_ = d2u;
}

hal::Status FakeMs5837::transact(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  const int64_t now = clock_.now_ns();
  if (!tx.empty()) {
    const uint8_t cmd = tx[0];
    pointer_cmd_ = cmd;
    if (cmd == static_cast<uint8_t>(drivers::Ms5837Command::kReset)) {
      converting_ = false;
      result_valid_ = false;
    } else if ((cmd & 0xF0) == 0x40 || (cmd & 0xF0) == 0x50) {
      const uint8_t osr = static_cast<uint8_t>((cmd & 0x0F) / 2);
      if ((cmd & 0x01) || osr > 5) return hal::Status::kNack;  // not a command
      converting_ = true;
      pending_d1_ = (cmd & 0xF0) == 0x40;
      ready_at_ns_ = now + drivers::ms5837_conversion_ns(static_cast<drivers::Ms5837Osr>(osr));
      result_valid_ = false;
      ++conversions_;
    } else if (cmd != 0x00 && !(cmd >= 0xA0 && cmd <= 0xAE && (cmd & 1) == 0)) {
      return hal::Status::kNack;
    }
  }
  if (rx.empty()) return hal::Status::kOk;
  if (pointer_cmd_ >= 0xA0 && pointer_cmd_ <= 0xAE) {
    const uint16_t w = pointer_cmd_ == 0xAE ? 0 : prom_[static_cast<std::size_t>((pointer_cmd_ - 0xA0) / 2)];
    for (std::size_t i = 0; i < rx.size(); ++i)
      rx[i] = i == 0 ? static_cast<uint8_t>(w >> 8) : i == 1 ? static_cast<uint8_t>(w & 0xFF) : 0;
    return hal::Status::kOk;
  }
  if (pointer_cmd_ == 0x00) {
    uint32_t value = 0;
    if (converting_ && now >= ready_at_ns_) {
      value = pending_d1_ ? d1_ : d2_;
      converting_ = false;
    } else if (converting_) {
      ++early_reads_;
      converting_ = false;  // the datasheet: a read during conversion returns 0 and spoils it
    }
    if (zero_reads_ > 0) {
      --zero_reads_;
      value = 0;
    }
    for (std::size_t i = 0; i < rx.size(); ++i) {
      rx[i] = i < 3 ? static_cast<uint8_t>((value >> (8 * (2 - i))) & 0xFF) : 0;
    }
    return hal::Status::kOk;
  }
  for (auto& b : rx) b = 0;
  return hal::Status::kOk;
}

}  // namespace host_sim::chips
