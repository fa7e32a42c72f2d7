#include "drivers/pca9685/pca9685.hpp"

#include <cmath>

namespace drivers {

using hal::Status;
namespace m1 = pca9685_mode1;

Pca9685::Pca9685(hal::I2cBus& bus, hal::Clock& clock, const Pca9685Config& config) noexcept
    : bus_(bus),
      clock_(clock),
      config_(config),
      prescale_(pca9685_prescale(config.oscillator_hz, config.pwm_hz)),
      mode1_base_(static_cast<uint8_t>(m1::kAutoIncrement | (config.external_clock ? m1::kExtClk : 0))) {}

Status Pca9685::write_reg(Pca9685Register reg, uint8_t value) noexcept {
  const uint8_t tx[2] = {static_cast<uint8_t>(reg), value};
  return bus_.write(config_.address, tx);
}

Status Pca9685::read_reg(Pca9685Register reg, uint8_t& value) noexcept {
  const uint8_t tx[1] = {static_cast<uint8_t>(reg)};
  uint8_t rx[1] = {0};
  const Status s = bus_.write_read(config_.address, tx, rx);
  value = rx[0];
  return s;
}

void Pca9685::wait_us(int64_t us) noexcept {
  clock_.sleep_until_ns(clock_.now_ns() + us * 1000);
}

Status Pca9685::init(uint16_t initial_ticks) noexcept {
  if (!(config_.oscillator_hz > 0.0) || !(config_.pwm_hz > 0.0)) return Status::kInvalidArgument;
  // §7.3.1: EXTCLK may only be set while SLEEP is set; set SLEEP first, then SLEEP|EXTCLK. PRE_SCALE writes
  // are blocked unless SLEEP is set (§7.3.5).
  Status s = write_reg(Pca9685Register::kMode1, m1::kSleep | m1::kAutoIncrement);
  if (s != Status::kOk) return s;
  if (config_.external_clock) {
    s = write_reg(Pca9685Register::kMode1, m1::kSleep | mode1_base_);
    if (s != Status::kOk) return s;
  }
  s = write_reg(Pca9685Register::kPreScale, prescale_);
  if (s != Status::kOk) return s;
  s = write_reg(Pca9685Register::kMode2, config_.totem_pole ? pca9685_mode2::kOutDrvTotemPole : 0);
  if (s != Status::kOk) return s;
  // Load every channel with the safe pulse before the oscillator runs, so the first period is already
  // neutral.
  s = set_all_ticks(initial_ticks);
  if (s != Status::kOk) return s;
  uint8_t mode1 = 0;
  s = read_reg(Pca9685Register::kMode1, mode1);
  if (s != Status::kOk) return s;
  const bool restart_pending = (mode1 & m1::kRestart) != 0;
  s = write_reg(Pca9685Register::kMode1, mode1_base_);  // clear SLEEP
  if (s != Status::kOk) return s;
  wait_us(500);  // §7.3.1.1: oscillator needs ≤ 500 µs after SLEEP is cleared
  if (restart_pending) {
    s = write_reg(Pca9685Register::kMode1, static_cast<uint8_t>(mode1_base_ | m1::kRestart));
    if (s != Status::kOk) return s;
  }
  uint8_t check_prescale = 0;
  s = read_reg(Pca9685Register::kPreScale, check_prescale);
  if (s != Status::kOk) return s;
  s = read_reg(Pca9685Register::kMode1, mode1);
  if (s != Status::kOk) return s;
  const uint8_t kMask = m1::kExtClk | m1::kAutoIncrement | m1::kSleep;
  if (check_prescale != prescale_ || (mode1 & kMask) != (mode1_base_ & kMask)) return Status::kBadData;
  return Status::kOk;
}

double Pca9685::actual_pwm_hz() const noexcept {
  return config_.oscillator_hz / (4096.0 * (static_cast<double>(prescale_) + 1.0));
}

uint16_t Pca9685::us_to_ticks(double pulse_us) const noexcept {
  if (!std::isfinite(pulse_us) || pulse_us <= 0.0) return 0;
  // One count lasts (prescale + 1) / f_osc (§7.3.5).
  const double ticks = pulse_us * 1e-6 * config_.oscillator_hz / (static_cast<double>(prescale_) + 1.0);
  const double r = std::floor(ticks + 0.5);
  if (r >= kPca9685Counts - 1) return kPca9685Counts - 1;
  return static_cast<uint16_t>(r);
}

double Pca9685::ticks_to_us(uint16_t ticks) const noexcept {
  return static_cast<double>(ticks) * (static_cast<double>(prescale_) + 1.0) / config_.oscillator_hz * 1e6;
}

namespace {
/// LEDn_ON = 0, LEDn_OFF = ticks; ticks ≥ 4096 sets full ON (§7.3.3 Table 7).
void encode_channel(uint16_t ticks, uint8_t* out) noexcept {
  if (ticks >= kPca9685Counts) {
    out[0] = 0;
    out[1] = kPca9685FullBit;
    out[2] = 0;
    out[3] = 0;
  } else {
    out[0] = 0;
    out[1] = 0;
    out[2] = static_cast<uint8_t>(ticks & 0xFF);
    out[3] = static_cast<uint8_t>((ticks >> 8) & 0x0F);
  }
}
}  // namespace

Status Pca9685::set_ticks(int channel, uint16_t ticks) noexcept {
  const uint16_t one[1] = {ticks};
  return set_ticks_block(channel, one);
}

Status Pca9685::set_ticks_block(int first_channel, std::span<const uint16_t> ticks) noexcept {
  if (first_channel < 0 || ticks.empty() ||
      first_channel + static_cast<int>(ticks.size()) > kPca9685Channels) {
    return Status::kInvalidArgument;
  }
  std::array<uint8_t, 1 + 4 * kPca9685Channels> tx{};
  tx[0] = static_cast<uint8_t>(static_cast<uint8_t>(Pca9685Register::kLed0OnL) + 4 * first_channel);
  for (std::size_t i = 0; i < ticks.size(); ++i) encode_channel(ticks[i], &tx[1 + 4 * i]);
  return bus_.write(config_.address, std::span<const uint8_t>(tx.data(), 1 + 4 * ticks.size()));
}

Status Pca9685::set_all_ticks(uint16_t ticks) noexcept {
  std::array<uint8_t, 5> tx{};
  tx[0] = static_cast<uint8_t>(Pca9685Register::kAllLedOnL);
  encode_channel(ticks, &tx[1]);
  return bus_.write(config_.address, tx);
}

Status Pca9685::all_off() noexcept {
  // ALL_LED_OFF_H bit 4: full OFF on every channel; it overrides any ON setting (§7.3.3).
  const uint8_t tx[3] = {static_cast<uint8_t>(Pca9685Register::kAllLedOffL), 0, kPca9685FullBit};
  return bus_.write(config_.address, tx);
}

Status Pca9685::sleep() noexcept {
  return write_reg(Pca9685Register::kMode1, static_cast<uint8_t>(mode1_base_ | m1::kSleep));
}

}  // namespace drivers
