#include "drivers/mmc5983ma/mmc5983ma.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace drivers {

using hal::Status;

namespace {
constexpr uint8_t kMmcReadBit = 0x80;  // SPI: bit 7 of the first byte set = read
constexpr uint8_t kMeasMDone = 0x01;   // Status bit 0
constexpr uint8_t kMeasTDone = 0x02;   // Status bit 1
constexpr uint8_t kTmM = 0x01;         // Control0 bit 0: start a field measurement
constexpr uint8_t kTmT = 0x02;         // Control0 bit 1: start a temperature measurement
constexpr uint8_t kSet = 0x08;         // Control0 bit 3: SET coil pulse
constexpr uint8_t kReset = 0x10;       // Control0 bit 4: RESET coil pulse
constexpr uint8_t kSwRst = 0x80;       // Control1 bit 7: software reset (≈10 ms power-on time)
constexpr uint8_t kCmmEn = 0x08;       // Control2 bit 3: continuous measurement
constexpr int64_t kMmcResetWaitNs = 15'000'000;
constexpr int64_t kPulseWaitNs = 1'000'000;  // SET/RESET pulse settles well within 1 ms (500 ns pulse)
}  // namespace

std::array<int32_t, 3> mmc5983ma_counts(const Mmc5983maDataRegisters& r) noexcept {
  // 18 bits: [17:10] in Xout0, [9:2] in Xout1, [1:0] in XYZout2 (X bits 7:6, Y 5:4, Z 3:2).
  const auto axis = [&](uint8_t hi, uint8_t mid, int shift) {
    return static_cast<int32_t>((static_cast<uint32_t>(hi) << 10) | (static_cast<uint32_t>(mid) << 2) |
                                ((static_cast<uint32_t>(r.xyzout2) >> shift) & 0x3u));
  };
  return {axis(r.xout0, r.xout1, 6), axis(r.yout0, r.yout1, 4), axis(r.zout0, r.zout1, 2)};
}

int64_t mmc5983ma_measurement_ns(uint8_t bandwidth) noexcept {
  switch (bandwidth & 0x3) {
    case 0:
      return 8'000'000;
    case 1:
      return 4'000'000;
    case 2:
      return 2'000'000;
    default:
      return 500'000;
  }
}

Mmc5983ma::Mmc5983ma(hal::SpiBus& spi, hal::Clock& clock, const Mmc5983maConfig& config) noexcept
    : spi_(spi),
      clock_(clock),
      config_(config),
      health_(config.stuck_frames, config.stale_timeout_ns),
      temperature_c_(std::numeric_limits<double>::quiet_NaN()) {}

Status Mmc5983ma::write_reg(Mmc5983maRegister reg, uint8_t value) noexcept {
  const uint8_t tx[2] = {static_cast<uint8_t>(static_cast<uint8_t>(reg) & 0x3F), value};
  uint8_t rx[2] = {};
  const Status s = spi_.transfer(tx, rx);
  if (s != Status::kOk) ++bus_errors_;
  return s;
}

Status Mmc5983ma::read_regs(Mmc5983maRegister first, uint8_t* out, std::size_t n) noexcept {
  std::array<uint8_t, 9> tx{}, rx{};
  if (n + 1 > tx.size()) return Status::kInvalidArgument;
  tx[0] = static_cast<uint8_t>(static_cast<uint8_t>(first) | kMmcReadBit);
  const Status s =
      spi_.transfer(std::span<const uint8_t>(tx.data(), n + 1), std::span<uint8_t>(rx.data(), n + 1));
  if (s != Status::kOk) {
    ++bus_errors_;
    return s;
  }
  std::memcpy(out, rx.data() + 1, n);
  return Status::kOk;
}

Status Mmc5983ma::identify() noexcept {
  uint8_t id = 0;
  const Status s = read_regs(Mmc5983maRegister::kProductId, &id, 1);
  if (s != Status::kOk) return s;
  return id == kMmc5983maProductId ? Status::kOk : Status::kNoDevice;
}

Status Mmc5983ma::read_counts(std::array<int32_t, 3>& counts, std::array<uint8_t, 7>& raw) noexcept {
  const Status s = read_regs(Mmc5983maRegister::kXout0, raw.data(), raw.size());
  if (s != Status::kOk) return s;
  Mmc5983maDataRegisters regs{};
  static_assert(sizeof regs == std::tuple_size_v<std::array<uint8_t, 7>>);
  std::memcpy(&regs, raw.data(), sizeof regs);
  counts = mmc5983ma_counts(regs);
  // Meas_M_Done is cleared by writing 1 to it (Status register description).
  return write_reg(Mmc5983maRegister::kStatus, kMeasMDone);
}

Status Mmc5983ma::measure_blocking(uint8_t pulse_bit, std::array<int32_t, 3>& counts) noexcept {
  Status s = write_reg(Mmc5983maRegister::kControl0, pulse_bit);
  if (s != Status::kOk) return s;
  clock_.sleep_until_ns(clock_.now_ns() + kPulseWaitNs);
  s = write_reg(Mmc5983maRegister::kControl0, kTmM);
  if (s != Status::kOk) return s;
  clock_.sleep_until_ns(clock_.now_ns() + mmc5983ma_measurement_ns(config_.bandwidth) + 1'000'000);
  uint8_t st = 0;
  s = read_regs(Mmc5983maRegister::kStatus, &st, 1);
  if (s != Status::kOk) return s;
  if ((st & kMeasMDone) == 0) return Status::kBadData;
  std::array<uint8_t, 7> raw{};
  return read_counts(counts, raw);
}

Status Mmc5983ma::init() noexcept {
  ready_ = false;
  phase_ = Phase::kIdle;
  if (!config_.axes.valid() || config_.bandwidth > 3 || config_.continuous_freq < 1 ||
      config_.continuous_freq > 7 || config_.stuck_frames < 2)
    return Status::kInvalidArgument;
  Status s = write_reg(Mmc5983maRegister::kControl1, kSwRst);
  if (s != Status::kOk) return s;
  clock_.sleep_until_ns(clock_.now_ns() + kMmcResetWaitNs);
  s = identify();
  if (s != Status::kOk) return s;
  s = write_reg(Mmc5983maRegister::kControl1, config_.bandwidth);
  if (s != Status::kOk) return s;
  uint8_t c1 = 0xFF;
  s = read_regs(Mmc5983maRegister::kControl1, &c1, 1);
  if (s != Status::kOk) return s;
  if (c1 != config_.bandwidth) return Status::kBadData;
  std::array<int32_t, 3> cs{}, cr{};
  s = measure_blocking(kSet, cs);
  if (s != Status::kOk) return s;
  s = measure_blocking(kReset, cr);
  if (s != Status::kOk) return s;
  for (std::size_t i = 0; i < 3; ++i)
    offset_ut_[i] = (0.5 * (cs[i] + cr[i]) - kMmc5983maNullCount) / kMmc5983maCountsPerUt;
  if (config_.mode == Mmc5983maMode::kContinuous) {
    // Leave the sensor SET (the polarity its offset was measured against), then let the chip convert on its
    // own.
    s = write_reg(Mmc5983maRegister::kControl0, kSet);
    if (s != Status::kOk) return s;
    clock_.sleep_until_ns(clock_.now_ns() + kPulseWaitNs);
    s = write_reg(Mmc5983maRegister::kControl2, static_cast<uint8_t>(kCmmEn | config_.continuous_freq));
    if (s != Status::kOk) return s;
    phase_ = Phase::kContinuous;
  }
  health_.restart(clock_.now_ns());
  ready_ = true;
  return Status::kOk;
}

Status Mmc5983ma::start(Phase p) noexcept {
  phase_ = p;
  if (p == Phase::kTemperature) return write_reg(Mmc5983maRegister::kControl0, kTmT);
  // The coil pulse first, then the conversion; the pulse is over long before the next register write lands.
  const Status s = write_reg(Mmc5983maRegister::kControl0, p == Phase::kSetMeasure ? kSet : kReset);
  if (s != Status::kOk) return s;
  return write_reg(Mmc5983maRegister::kControl0, kTmM);
}

Status Mmc5983ma::read(hal::MagSample& out) noexcept {
  if (!ready_) return Status::kNoDevice;
  const int64_t now = clock_.now_ns();
  if (phase_ == Phase::kIdle) {
    const Status s = start(Phase::kSetMeasure);
    return s == Status::kOk ? Status::kNotReady : s;
  }
  uint8_t st = 0;
  Status s = read_regs(Mmc5983maRegister::kStatus, &st, 1);
  if (s != Status::kOk) return s;
  const uint8_t done_bit = phase_ == Phase::kTemperature ? kMeasTDone : kMeasMDone;
  if ((st & done_bit) == 0) {
    if (health_.stale(now)) {
      out.valid = false;
      // Restart the sequence: a conversion command lost on the bus would otherwise never complete.
      if (phase_ != Phase::kContinuous) (void)start(Phase::kSetMeasure);
      return Status::kTimeout;
    }
    return Status::kNotReady;
  }
  if (phase_ == Phase::kTemperature) {
    uint8_t t = 0;
    s = read_regs(Mmc5983maRegister::kTout, &t, 1);
    if (s == Status::kOk) s = write_reg(Mmc5983maRegister::kStatus, kMeasTDone);
    if (s != Status::kOk) return s;
    temperature_c_ = -75.0 + 0.8 * t;  // Tout: −75 °C at 0, 0.8 °C/LSB
    s = start(Phase::kSetMeasure);
    return s == Status::kOk ? Status::kNotReady : s;
  }
  std::array<int32_t, 3> c{};
  std::array<uint8_t, 7> raw{};
  s = read_counts(c, raw);
  if (s != Status::kOk) return s;
  const auto railed = [](const std::array<int32_t, 3>& v) {
    for (int32_t x : v)
      if (x <= 0 || x >= kMmc5983maMaxCount) return true;
    return false;
  };
  std::array<double, 3> chip{};
  bool overflow = false, stuck = false;
  if (phase_ == Phase::kSetMeasure) {
    set_counts_ = c;
    set_raw_ = raw;
    s = start(Phase::kResetMeasure);
    return s == Status::kOk ? Status::kNotReady : s;
  }
  if (phase_ == Phase::kResetMeasure) {
    overflow = railed(set_counts_) || railed(c);
    for (std::size_t i = 0; i < 3; ++i) {
      chip[i] = 0.5 * (set_counts_[i] - c[i]) / kMmc5983maCountsPerUt;  // +H+O − (−H+O) = 2H
      if (!overflow)
        offset_ut_[i] = (0.5 * (set_counts_[i] + c[i]) - kMmc5983maNullCount) / kMmc5983maCountsPerUt;
    }
    std::array<uint8_t, 12> pair{};
    std::memcpy(pair.data(), set_raw_.data(), 6);
    std::memcpy(pair.data() + 6, raw.data(), 6);
    stuck = health_.new_frame(pair, now);
    ++samples_;
    const bool temp = config_.temperature_period > 0 && samples_ % config_.temperature_period == 0;
    s = start(temp ? Phase::kTemperature : Phase::kSetMeasure);
    if (s != Status::kOk) return s;
  } else {  // continuous
    overflow = railed(c);
    for (std::size_t i = 0; i < 3; ++i)
      chip[i] = (c[i] - kMmc5983maNullCount) / kMmc5983maCountsPerUt - offset_ut_[i];
    std::array<uint8_t, 7> r7 = raw;
    stuck = health_.new_frame(r7, now);
  }
  out.field_ut = config_.axes.to_body(chip);
  out.temperature_c = temperature_c_;
  out.timestamp_ns = now;
  if (overflow) {
    ++overflows_;
    out.valid = false;
    return Status::kBadData;
  }
  if (stuck) {
    ++stuck_;
    out.valid = false;
    return Status::kBadData;
  }
  out.valid = true;
  return Status::kOk;
}

}  // namespace drivers
