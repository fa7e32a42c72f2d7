#pragma once
/// InvenSense ICM-20602 6-axis IMU (ICM-20602 datasheet) and siblings told apart
/// by WHO_AM_I (ICM-20602 0x12, ICM-20689 0x98, MPU-6000 0x68), over hal::SpiBus (register address with bit 7
/// set = read, datasheet SPI interface section). Reads one burst INT_STATUS..GYRO_ZOUT_L (0x3A–0x48) per
/// call: DATA_RDY_INT tells whether the sample is new, then accel, temperature and gyro, big-endian.
#include <array>
#include <cstdint>

#include "control/physics.hpp"
#include "hal/buses.hpp"
#include "hal/clock.hpp"
#include "hal/devices.hpp"

namespace drivers {

/// Register addresses (ICM-20602 datasheet register map; MPU-6000 and ICM-20689 share these).
enum class Icm20602Register : uint8_t {
  kSmplrtDiv = 0x19,
  kConfig = 0x1A,
  kGyroConfig = 0x1B,
  kAccelConfig = 0x1C,
  kAccelConfig2 = 0x1D,
  kFifoEn = 0x23,
  kIntPinCfg = 0x37,
  kIntEnable = 0x38,
  kIntStatus = 0x3A,
  kAccelXoutH = 0x3B,
  kTempOutH = 0x41,
  kGyroXoutH = 0x43,
  kGyroZoutL = 0x48,
  kSignalPathReset = 0x68,
  kUserCtrl = 0x6A,
  kPwrMgmt1 = 0x6B,
  kPwrMgmt2 = 0x6C,
  kI2cIf = 0x70,  ///< ICM-20602 only: bit 6 I2C_IF_DIS
  kWhoAmI = 0x75,
  kYaOffsetH = 0x7A,
};

enum class ImuModel : uint8_t { kUnknown, kIcm20602, kIcm20689, kMpu6000 };
[[nodiscard]] constexpr ImuModel imu_model_from_whoami(uint8_t id) noexcept {
  switch (id) {
    case 0x12:
      return ImuModel::kIcm20602;
    case 0x98:
      return ImuModel::kIcm20689;
    case 0x68:
      return ImuModel::kMpu6000;
    default:
      return ImuModel::kUnknown;
  }
}

inline constexpr double kGyroLsbPerDps =
    16.4;  ///< FS_SEL = 3, ±2000 dps (datasheet gyroscope specifications)
inline constexpr double kAccelLsbPerG =
    2048.0;  ///< ACCEL_FS_SEL = 3, ±16 g (datasheet accelerometer specifications)
inline constexpr double kStandardGravity = control::kStandardGravityMps2;

/// Raw burst as it comes off the wire (after the address byte).
struct ImuRawFrame {
  uint8_t int_status = 0;
  std::array<int16_t, 3> accel{};
  int16_t temp = 0;
  std::array<int16_t, 3> gyro{};
};
/// Decodes the 15 bytes INT_STATUS..GYRO_ZOUT_L (big-endian int16 pairs).
[[nodiscard]] ImuRawFrame decode_imu_burst(const uint8_t* bytes15) noexcept;
/// Temperature per model: ICM-20602/20689 °C = raw/326.8 + 25 (TEMP_OUT description), MPU-6000 °C = raw/340
/// + 36.53.
[[nodiscard]] double imu_temperature_c(ImuModel model, int16_t raw) noexcept;

struct Icm20602Config {
  uint8_t dlpf_cfg = 3;        ///< CONFIG DLPF_CFG (gyro 41 Hz at 1 kHz internal rate)
  uint8_t accel_dlpf_cfg = 3;  ///< ACCEL_CONFIG2 A_DLPF_CFG (44.8 Hz)
  uint8_t smplrt_div = 0;      ///< output rate = 1 kHz / (1 + div)
  /// Chip axes → body axes: body[i] = sign[i] · chip[axis[i]]. Default: chip x forward, y left, z up.
  std::array<uint8_t, 3> axis{0, 1, 2};
  std::array<int8_t, 3> sign{1, -1, -1};
  /// Identical raw frames in a row before the data is declared stuck.
  uint32_t stuck_frames = 20;
  /// ICM-20602 only: re-check YA_OFFSET_H every this many reads (see Icm20602::read()).
  uint32_t y_offset_check_period = 200;
};

class Icm20602 final : public hal::Imu {
 public:
  Icm20602(hal::SpiBus& spi, hal::Clock& clock, const Icm20602Config& config) noexcept;

  /// Start-up (may wait ~100 ms): DEVICE_RESET, wake on the PLL clock, disable the I²C interface, identify by
  /// WHO_AM_I (kNoDevice when unknown), configure DLPF / sample rate / ±2000 dps / ±16 g / data-ready flag
  /// and read every configuration register back (kBadData on mismatch).
  [[nodiscard]] hal::Status init() noexcept;

  /// One burst read. kNotReady: DATA_RDY not set (nothing new). kBadData: the sample is saturated (any axis
  /// at the int16 rails), stuck (the same raw frame `stuck_frames` times in a row), or the bus returns
  /// all-0xFF (MISO stuck high; stuck low never shows DATA_RDY and reads as kNotReady); `out.valid` is false
  /// then.
  [[nodiscard]] hal::Status read(hal::ImuSample& out) noexcept override;

  [[nodiscard]] ImuModel model() const noexcept { return model_; }
  [[nodiscard]] uint32_t saturated_count() const noexcept { return saturated_; }
  [[nodiscard]] uint32_t stuck_count() const noexcept { return stuck_; }
  [[nodiscard]] uint32_t y_offset_restores() const noexcept { return y_offset_restores_; }
  [[nodiscard]] uint32_t bus_errors() const noexcept { return bus_errors_; }

 private:
  [[nodiscard]] hal::Status write_reg(Icm20602Register reg, uint8_t value) noexcept;
  [[nodiscard]] hal::Status read_reg(Icm20602Register reg, uint8_t& value) noexcept;
  [[nodiscard]] hal::Status check_y_offset() noexcept;

  hal::SpiBus& spi_;
  hal::Clock& clock_;
  Icm20602Config config_;
  ImuModel model_ = ImuModel::kUnknown;
  bool ready_ = false;
  uint8_t saved_ya_offset_h_ = 0;
  std::array<uint8_t, 14> last_raw_{};
  uint32_t same_count_ = 0;
  uint32_t reads_ = 0;
  uint32_t saturated_ = 0;
  uint32_t stuck_ = 0;
  uint32_t y_offset_restores_ = 0;
  uint32_t bus_errors_ = 0;
};

}  // namespace drivers
