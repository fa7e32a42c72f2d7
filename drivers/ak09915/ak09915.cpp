#include "drivers/ak09915/ak09915.hpp"

#include <cstring>
#include <limits>

namespace drivers {

using hal::Status;

namespace {
constexpr uint8_t kDrdy = 0x01;                // ST1 bit 0
constexpr uint8_t kDor = 0x02;                 // ST1 bit 1
constexpr uint8_t kHofl = 0x08;                // ST2 bit 3
constexpr uint8_t kSrst = 0x01;                // CNTL3 bit 0
constexpr int64_t kAkResetWaitNs = 2'000'000;  // power-on/reset time is well under 1 ms
constexpr int16_t le16(uint8_t lo, uint8_t hi) noexcept {
  return static_cast<int16_t>(static_cast<uint16_t>(lo | (hi << 8)));
}
}  // namespace

std::array<int16_t, 3> ak09915_counts(const Ak09915DataBlock& b) noexcept {
  return {le16(b.hxl, b.hxh), le16(b.hyl, b.hyh), le16(b.hzl, b.hzh)};
}

Ak09915::Ak09915(hal::I2cBus& i2c, hal::Clock& clock, const Ak09915Config& config) noexcept
    : i2c_(i2c), clock_(clock), config_(config), health_(config.stuck_frames, config.stale_timeout_ns) {}

Status Ak09915::write_reg(Ak09915Register reg, uint8_t value) noexcept {
  const uint8_t tx[2] = {static_cast<uint8_t>(reg), value};
  const Status s = i2c_.write(config_.address, tx);
  if (s != Status::kOk) ++bus_errors_;
  return s;
}

Status Ak09915::read_regs(Ak09915Register first, uint8_t* out, std::size_t n) noexcept {
  const uint8_t tx[1] = {static_cast<uint8_t>(first)};
  const Status s = i2c_.write_read(config_.address, tx, std::span<uint8_t>(out, n));
  if (s != Status::kOk) ++bus_errors_;
  return s;
}

Status Ak09915::identify() noexcept {
  uint8_t wia[2] = {};
  const Status s = read_regs(Ak09915Register::kWia1, wia, 2);
  if (s != Status::kOk) return s;
  return wia[0] == kAk09915CompanyId && wia[1] == kAk09915DeviceId ? Status::kOk : Status::kNoDevice;
}

Status Ak09915::init() noexcept {
  ready_ = false;
  if (!config_.axes.valid() || config_.stuck_frames < 2 || config_.mode == Ak09915Mode::kPowerDown ||
      config_.mode == Ak09915Mode::kSingle)
    return Status::kInvalidArgument;
  Status s = write_reg(Ak09915Register::kCntl3, kSrst);
  if (s != Status::kOk) return s;
  clock_.sleep_until_ns(clock_.now_ns() + kAkResetWaitNs);
  s = identify();
  if (s != Status::kOk) return s;
  // Mode changes go through power-down first (datasheet "Operation mode": wait ≥ 100 µs in between).
  s = write_reg(Ak09915Register::kCntl2, static_cast<uint8_t>(Ak09915Mode::kPowerDown));
  if (s != Status::kOk) return s;
  clock_.sleep_until_ns(clock_.now_ns() + 200'000);
  s = write_reg(Ak09915Register::kCntl2, static_cast<uint8_t>(config_.mode));
  if (s != Status::kOk) return s;
  uint8_t mode = 0xFF;
  s = read_regs(Ak09915Register::kCntl2, &mode, 1);
  if (s != Status::kOk) return s;
  if ((mode & 0x1F) != static_cast<uint8_t>(config_.mode)) return Status::kBadData;
  health_.restart(clock_.now_ns());
  ready_ = true;
  return Status::kOk;
}

Status Ak09915::read(hal::MagSample& out) noexcept {
  if (!ready_) return Status::kNoDevice;
  const int64_t now = clock_.now_ns();
  std::array<uint8_t, sizeof(Ak09915DataBlock)> raw{};
  const Status s = read_regs(Ak09915Register::kSt1, raw.data(), raw.size());
  if (s != Status::kOk) return s;
  Ak09915DataBlock b{};
  std::memcpy(&b, raw.data(), sizeof b);
  if ((b.st1 & kDrdy) == 0) {
    if (health_.stale(now)) {
      out.valid = false;
      return Status::kTimeout;
    }
    return Status::kNotReady;
  }
  if (b.st1 & kDor) ++overruns_;  // the loop read slower than the chip converts: harmless, counted
  const std::array<int16_t, 3> c = ak09915_counts(b);
  std::array<double, 3> chip{};
  for (std::size_t i = 0; i < 3; ++i) chip[i] = c[i] * kAk09915UtPerLsb;
  std::array<uint8_t, 6> fr{};
  std::memcpy(fr.data(), raw.data() + 1, 6);
  const bool stuck = health_.new_frame(fr, now);
  out.field_ut = config_.axes.to_body(chip);
  out.temperature_c = std::numeric_limits<double>::quiet_NaN();
  out.timestamp_ns = now;
  if (b.st2 & kHofl) {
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
