#include "drivers/ms5837/ms5837.hpp"

namespace drivers {

using hal::Status;

uint8_t ms5837_crc4(const Ms5837Prom& prom) noexcept {
  // Datasheet CRC section: 8 words with the CRC nibble of word 0 and the whole word 7 cleared, processed MSB
  // byte first, each byte shifted through a 16-bit remainder with polynomial 0x3000 (x⁴ + x + 1 aligned at
  // bit 15).
  std::array<uint16_t, 8> w{};
  for (std::size_t i = 0; i < prom.size(); ++i) w[i] = prom[i];
  w[0] = static_cast<uint16_t>(w[0] & 0x0FFF);
  w[7] = 0;
  uint16_t rem = 0;
  for (std::size_t byte = 0; byte < 16; ++byte) {
    const uint16_t word = w[byte / 2];
    rem = static_cast<uint16_t>(rem ^ ((byte % 2 == 1) ? (word & 0x00FF) : (word >> 8)));
    for (int bit = 0; bit < 8; ++bit) {
      rem = (rem & 0x8000) ? static_cast<uint16_t>((rem << 1) ^ 0x3000) : static_cast<uint16_t>(rem << 1);
    }
  }
  return static_cast<uint8_t>((rem >> 12) & 0x0F);
}

Ms5837Result ms5837_compensate(const Ms5837Prom& prom, uint32_t d1, uint32_t d2) noexcept {
  const int64_t c1 = prom[1], c2 = prom[2], c3 = prom[3], c4 = prom[4], c5 = prom[5], c6 = prom[6];
  const int64_t dt = static_cast<int64_t>(d2) - (c5 << 8);
  // `>>` on negative int64 is an arithmetic (flooring) shift in C++20.
  const int64_t temp = 2000 + ((dt * c6) >> 23);
  const int64_t off = (c2 << 16) + ((c4 * dt) >> 7);
  const int64_t sens = (c1 << 15) + ((c3 * dt) >> 8);
  const int64_t p1 = (((static_cast<int64_t>(d1) * sens) >> 21) - off) >> 13;

  int64_t ti = 0, offi = 0, sensi = 0;
  const int64_t t20 = temp - 2000;
  if (temp < 2000) {  // low temperature branch
    ti = (3 * dt * dt) >> 33;
    offi = (3 * t20 * t20) >> 1;
    sensi = (5 * t20 * t20) >> 3;
    if (temp < -1500) {  // very low temperature
      const int64_t t15 = temp + 1500;
      offi += 7 * t15 * t15;
      sensi += 4 * t15 * t15;
    }
  } else {  // high temperature branch
    ti = (2 * dt * dt) >> 37;
    offi = (t20 * t20) >> 4;
    sensi = 0;
  }
  const int64_t off2 = off - offi;
  const int64_t sens2 = sens - sensi;
  Ms5837Result r;
  r.d_t = static_cast<int32_t>(dt);
  r.temp_first = static_cast<int32_t>(temp);
  r.p_first = static_cast<int32_t>(p1);
  r.temp = static_cast<int32_t>(temp - ti);
  r.p = static_cast<int32_t>((((static_cast<int64_t>(d1) * sens2) >> 21) - off2) >> 13);
  return r;
}

Ms5837::Ms5837(hal::I2cBus& bus, hal::Clock& clock, const Ms5837Config& config) noexcept
    : bus_(bus), clock_(clock), config_(config) {}

Status Ms5837::command(uint8_t cmd) noexcept {
  const uint8_t tx[1] = {cmd};
  const Status s = bus_.write(config_.address, tx);
  if (s != Status::kOk) ++bus_errors_;
  return s;
}

Status Ms5837::read_adc(uint32_t& value) noexcept {
  const uint8_t tx[1] = {static_cast<uint8_t>(Ms5837Command::kAdcRead)};
  uint8_t rx[3] = {};
  const Status s = bus_.write_read(config_.address, tx, rx);
  if (s != Status::kOk) {
    ++bus_errors_;
    return s;
  }
  value = (static_cast<uint32_t>(rx[0]) << 16) | (static_cast<uint32_t>(rx[1]) << 8) | rx[2];
  return Status::kOk;
}

Status Ms5837::init() noexcept {
  ready_ = false;
  phase_ = Phase::kIdle;
  Status s = command(static_cast<uint8_t>(Ms5837Command::kReset));
  if (s != Status::kOk) return s;
  // Reset reloads the PROM (datasheet RESET SEQUENCE); 2.8 ms max, wait 3 ms (start-up only).
  clock_.sleep_until_ns(clock_.now_ns() + 3'000'000);
  for (std::size_t i = 0; i < prom_.size(); ++i) {
    const uint8_t tx[1] = {static_cast<uint8_t>(static_cast<uint8_t>(Ms5837Command::kPromReadBase) + 2 * i)};
    uint8_t rx[2] = {};
    s = bus_.write_read(config_.address, tx, rx);
    if (s != Status::kOk) {
      ++bus_errors_;
      return s;
    }
    prom_[i] = static_cast<uint16_t>((rx[0] << 8) | rx[1]);
  }
  bool all_zero = true, all_ones = true;
  for (uint16_t w : prom_) {
    all_zero = all_zero && w == 0;
    all_ones = all_ones && w == 0xFFFF;
  }
  if (all_zero || all_ones) return Status::kBadData;
  if (ms5837_crc4(prom_) != (prom_[0] >> 12)) return Status::kBadData;
  ready_ = true;
  return Status::kOk;
}

Status Ms5837::read(hal::DepthSample& out) noexcept {
  if (!ready_) return Status::kNotReady;
  const int64_t now = clock_.now_ns();
  const uint8_t osr2 = static_cast<uint8_t>(2 * static_cast<uint8_t>(config_.osr));
  Status s = Status::kNotReady;
  switch (phase_) {
    case Phase::kIdle:
      s = command(static_cast<uint8_t>(static_cast<uint8_t>(Ms5837Command::kConvertD1Base) + osr2));
      if (s != Status::kOk) return s;
      conversion_started_ns_ = now;
      phase_ = Phase::kConvertingD1;
      break;
    case Phase::kConvertingD1:
    case Phase::kConvertingD2: {
      if (now - conversion_started_ns_ < ms5837_conversion_ns(config_.osr)) break;
      uint32_t value = 0;
      s = read_adc(value);
      if (s != Status::kOk) {
        phase_ = Phase::kIdle;
        return s;
      }
      if (value == 0) {
        // Datasheet: an ADC read before the conversion finished returns 0 and spoils that conversion. Count
        // it, discard it and start the pair again.
        ++zero_reads_;
        phase_ = Phase::kIdle;
        return Status::kNotReady;
      }
      if (phase_ == Phase::kConvertingD1) {
        d1_ = value;
        s = command(static_cast<uint8_t>(static_cast<uint8_t>(Ms5837Command::kConvertD2Base) + osr2));
        if (s != Status::kOk) {
          phase_ = Phase::kIdle;
          return s;
        }
        conversion_started_ns_ = now;
        phase_ = Phase::kConvertingD2;
      } else {
        result_ = ms5837_compensate(prom_, d1_, value);
        sample_.pressure_pa = static_cast<double>(result_.p) * 10.0;  // 0.1 mbar = 10 Pa
        sample_.temperature_c = static_cast<double>(result_.temp) * 0.01;
        sample_.depth_m = (sample_.pressure_pa - config_.surface_pressure_pa) /
                          (config_.fluid_density_kgpm3 * config_.gravity_mps2);
        sample_.timestamp_ns = now;
        // Datasheet operating range 0…30 bar, −20…85 °C; outside it the numbers are not a measurement.
        sample_.valid =
            result_.p >= 0 && result_.p <= 400000 && result_.temp >= -4000 && result_.temp <= 8500;
        fresh_ = true;
        phase_ = Phase::kIdle;
      }
      break;
    }
  }
  if (!fresh_) return Status::kNotReady;
  fresh_ = false;
  out = sample_;
  return sample_.valid ? Status::kOk : Status::kBadData;
}

Status Ms5837::calibrate_surface() noexcept {
  if (sample_.timestamp_ns == 0 || !sample_.valid) return Status::kNotReady;
  config_.surface_pressure_pa = sample_.pressure_pa;
  sample_.depth_m = 0.0;
  return Status::kOk;
}

}  // namespace drivers
