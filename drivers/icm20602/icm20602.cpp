#include "drivers/icm20602/icm20602.hpp"

#include <algorithm>
#include <cstring>
#include <numbers>

namespace drivers {

using hal::Status;

namespace {
constexpr uint8_t kIcmReadBit = 0x80;
constexpr uint8_t kDeviceReset = 0x80;   // PWR_MGMT_1 bit 7
constexpr uint8_t kClkSelAuto = 0x01;    // PWR_MGMT_1 CLKSEL = 1: PLL when ready
constexpr uint8_t kIcmI2cIfDis = 0x40;   // ICM-20602 I2C_IF bit 6
constexpr uint8_t kMpuI2cIfDis = 0x10;   // MPU-6000 / ICM-20689 USER_CTRL bit 4
constexpr uint8_t kFs2000 = 0x18;        // GYRO_CONFIG FS_SEL = 3; ACCEL_CONFIG ACCEL_FS_SEL = 3
constexpr uint8_t kDataRdyIntEn = 0x01;  // INT_ENABLE / INT_STATUS bit 0
constexpr int16_t be16(const uint8_t* p) noexcept {
  return static_cast<int16_t>(static_cast<uint16_t>((p[0] << 8) | p[1]));
}
}  // namespace

ImuRawFrame decode_imu_burst(const uint8_t* b) noexcept {
  ImuRawFrame f;
  f.int_status = b[0];
  for (int i = 0; i < 3; ++i) f.accel[static_cast<std::size_t>(i)] = be16(b + 1 + 2 * i);
  f.temp = be16(b + 7);
  for (int i = 0; i < 3; ++i) f.gyro[static_cast<std::size_t>(i)] = be16(b + 9 + 2 * i);
  return f;
}

double imu_temperature_c(ImuModel model, int16_t raw) noexcept {
  if (model == ImuModel::kMpu6000) return static_cast<double>(raw) / 340.0 + 36.53;
  return static_cast<double>(raw) / 326.8 + 25.0;
}

Icm20602::Icm20602(hal::SpiBus& spi, hal::Clock& clock, const Icm20602Config& config) noexcept
    : spi_(spi), clock_(clock), config_(config) {}

Status Icm20602::write_reg(Icm20602Register reg, uint8_t value) noexcept {
  const uint8_t tx[2] = {static_cast<uint8_t>(static_cast<uint8_t>(reg) & 0x7F), value};
  uint8_t rx[2] = {};
  const Status s = spi_.transfer(tx, rx);
  if (s != Status::kOk) ++bus_errors_;
  return s;
}

Status Icm20602::read_reg(Icm20602Register reg, uint8_t& value) noexcept {
  const uint8_t tx[2] = {static_cast<uint8_t>(static_cast<uint8_t>(reg) | kIcmReadBit), 0};
  uint8_t rx[2] = {};
  const Status s = spi_.transfer(tx, rx);
  if (s != Status::kOk) ++bus_errors_;
  value = rx[1];
  return s;
}

Status Icm20602::init() noexcept {
  ready_ = false;
  for (std::size_t i = 0; i < 3; ++i) {
    if (config_.axis[i] > 2 || (config_.sign[i] != 1 && config_.sign[i] != -1))
      return Status::kInvalidArgument;
  }
  if (config_.dlpf_cfg > 7 || config_.accel_dlpf_cfg > 7) return Status::kInvalidArgument;
  Status s = write_reg(Icm20602Register::kPwrMgmt1, kDeviceReset);
  if (s != Status::kOk) return s;
  clock_.sleep_until_ns(clock_.now_ns() +
                        100'000'000);  // reset + start-up time (gyro start-up time is tens of ms)
  uint8_t who = 0;
  s = read_reg(Icm20602Register::kWhoAmI, who);
  if (s != Status::kOk) return s;
  model_ = imu_model_from_whoami(who);
  if (model_ == ImuModel::kUnknown) return Status::kNoDevice;
  s = write_reg(Icm20602Register::kPwrMgmt1, kClkSelAuto);
  if (s != Status::kOk) return s;
  clock_.sleep_until_ns(clock_.now_ns() + 10'000'000);
  // SPI only: stop the chip from interpreting SPI traffic as I²C (ICM-20602 I2C_IF register; MPU-6000
  // USER_CTRL).
  if (model_ == ImuModel::kIcm20602) {
    s = write_reg(Icm20602Register::kI2cIf, kIcmI2cIfDis);
  } else {
    s = write_reg(Icm20602Register::kUserCtrl, kMpuI2cIfDis);
  }
  if (s != Status::kOk) return s;
  struct RegValue {
    Icm20602Register reg;
    uint8_t value;
  };
  const RegValue setup[] = {
      {Icm20602Register::kPwrMgmt2, 0x00},  // all axes on
      {Icm20602Register::kConfig, config_.dlpf_cfg},
      {Icm20602Register::kSmplrtDiv, config_.smplrt_div},
      {Icm20602Register::kGyroConfig, kFs2000},  // FCHOICE_B = 0: DLPF in use
      {Icm20602Register::kAccelConfig, kFs2000},
      {Icm20602Register::kAccelConfig2, config_.accel_dlpf_cfg},
      {Icm20602Register::kIntEnable, kDataRdyIntEn},
  };
  for (const RegValue& rv : setup) {
    s = write_reg(rv.reg, rv.value);
    if (s != Status::kOk) return s;
  }
  for (const RegValue& rv : setup) {
    uint8_t back = 0;
    s = read_reg(rv.reg, back);
    if (s != Status::kOk) return s;
    if (back != rv.value) return Status::kBadData;
  }
  if (model_ == ImuModel::kIcm20602) {
    s = read_reg(Icm20602Register::kYaOffsetH, saved_ya_offset_h_);
    if (s != Status::kOk) return s;
  }
  same_count_ = 0;
  reads_ = 0;
  ready_ = true;
  return Status::kOk;
}

Status Icm20602::check_y_offset() noexcept {
  // ICM-20602 erratum documented in ArduPilot's AP_InertialSensor_Invensense (ICM-20602 branch, saved Y
  // offset high byte): every few hours the chip may rewrite its factory Y-accel offset register YA_OFFSET_H
  // (0x7A), which shows as a sudden step in Y acceleration. Keep the value read at start-up and write it back
  // when it changes.
  uint8_t now = 0;
  const Status s = read_reg(Icm20602Register::kYaOffsetH, now);
  if (s != Status::kOk) return s;
  if (now != saved_ya_offset_h_) {
    ++y_offset_restores_;
    return write_reg(Icm20602Register::kYaOffsetH, saved_ya_offset_h_);
  }
  return Status::kOk;
}

Status Icm20602::read(hal::ImuSample& out) noexcept {
  if (!ready_) return Status::kNotReady;
  std::array<uint8_t, 16> tx{};
  std::array<uint8_t, 16> rx{};
  tx[0] = static_cast<uint8_t>(static_cast<uint8_t>(Icm20602Register::kIntStatus) | kIcmReadBit);
  Status s = spi_.transfer(tx, rx);
  if (s != Status::kOk) {
    ++bus_errors_;
    out.valid = false;
    return s;
  }
  ++reads_;
  if (model_ == ImuModel::kIcm20602 && config_.y_offset_check_period > 0 &&
      reads_ % config_.y_offset_check_period == 0) {
    if (check_y_offset() != Status::kOk) ++bus_errors_;
  }
  const uint8_t* data = rx.data() + 1;
  // MISO stuck high reads 0xFF everywhere (DATA_RDY included); stuck low reads 0 (never ready → the loop sees
  // the IMU go stale through kNotReady).
  if (std::all_of(data, data + 15, [](uint8_t b) { return b == 0xFF; })) {
    out.valid = false;
    return Status::kBadData;
  }
  const ImuRawFrame f = decode_imu_burst(data);
  if ((f.int_status & kDataRdyIntEn) == 0) return Status::kNotReady;

  if (std::memcmp(last_raw_.data(), data + 1, last_raw_.size()) == 0) {
    ++same_count_;
  } else {
    same_count_ = 0;
    std::memcpy(last_raw_.data(), data + 1, last_raw_.size());
  }
  bool saturated = false;
  for (int16_t v : f.accel) saturated = saturated || v == INT16_MAX || v == INT16_MIN;
  for (int16_t v : f.gyro) saturated = saturated || v == INT16_MAX || v == INT16_MIN;

  constexpr double kDegToRad = std::numbers::pi / 180.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t a = config_.axis[i];
    const double sg = static_cast<double>(config_.sign[i]);
    out.gyro_radps[i] = sg * static_cast<double>(f.gyro[a]) / kGyroLsbPerDps * kDegToRad;
    out.accel_mps2[i] = sg * static_cast<double>(f.accel[a]) / kAccelLsbPerG * kStandardGravity;
  }
  out.temperature_c = imu_temperature_c(model_, f.temp);
  out.timestamp_ns = clock_.now_ns();
  out.valid = true;
  if (saturated) {
    ++saturated_;
    out.valid = false;
    return Status::kBadData;
  }
  if (config_.stuck_frames > 0 && same_count_ + 1 >= config_.stuck_frames) {
    ++stuck_;
    out.valid = false;
    return Status::kBadData;
  }
  return Status::kOk;
}

}  // namespace drivers
