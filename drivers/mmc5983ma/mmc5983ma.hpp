#pragma once
/// MEMSIC MMC5983MA 3-axis AMR magnetometer over hal::SpiBus (MMC5983MA datasheet Rev A, "SPI interface":
/// first byte = R/W bit 7 (1 = read) + register address, auto-incrementing multi-byte reads). 18-bit output,
/// 16384 counts/G (±8 G), null field at count 131072 ("Electrical characteristics", "Register details"
/// Xout0..XYZout2). AMR sensors carry a bridge offset that drifts with temperature; the SET and RESET coil
/// pulses flip the sensitive direction, so a measurement after SET reads +H + O and one after RESET reads −H
/// + O ("SET and RESET function"): their half difference is the field with the offset removed.
#include <array>
#include <cstdint>

#include "drivers/magnetometer/mag_health.hpp"
#include "hal/buses.hpp"
#include "hal/clock.hpp"
#include "hal/devices.hpp"

namespace drivers {

/// Register map (datasheet "Register map").
enum class Mmc5983maRegister : uint8_t {
  kXout0 = 0x00,  ///< X[17:10]
  kXout1 = 0x01,  ///< X[9:2]
  kYout0 = 0x02,
  kYout1 = 0x03,
  kZout0 = 0x04,
  kZout1 = 0x05,
  kXyzOut2 = 0x06,   ///< X[1:0] bits 7:6, Y[1:0] bits 5:4, Z[1:0] bits 3:2
  kTout = 0x07,      ///< temperature, −75 °C + 0.8 °C/LSB
  kStatus = 0x08,    ///< bit 0 Meas_M_Done, bit 1 Meas_T_Done, bit 4 OTP_Rd_Done
  kControl0 = 0x09,  ///< bit 0 TM_M, 1 TM_T, 2 INT_meas_done_en, 3 SET, 4 RESET, 5 Auto_SR_en, 6 OTP_Read
  kControl1 = 0x0A,  ///< bits 1:0 BW, bit 2 X_inhibit, bits 4:3 YZ_inhibit, bit 7 SW_RST
  kControl2 = 0x0B,  ///< bits 2:0 Cm_freq, bit 3 Cmm_en, bits 6:4 Prd_set, bit 7 En_prd_set
  kControl3 = 0x0C,
  kProductId = 0x2F,  ///< reads 0x30
};

inline constexpr uint8_t kMmc5983maProductId = 0x30;
inline constexpr double kMmc5983maCountsPerUt = 163.84;  ///< 16384 counts/G, 1 G = 100 µT (18-bit mode)
inline constexpr int32_t kMmc5983maNullCount = 131072;   ///< 2^17: zero field
inline constexpr int32_t kMmc5983maMaxCount = 262143;    ///< 2^18 − 1

/// Xout0..XYZout2 as they come off the wire (7 bytes after the address byte).
struct Mmc5983maDataRegisters {
  uint8_t xout0, xout1, yout0, yout1, zout0, zout1, xyzout2;
};
static_assert(sizeof(Mmc5983maDataRegisters) == 7, "Xout0..XYZout2 is 7 registers");

/// 18-bit unsigned counts per axis from the 7 data registers.
[[nodiscard]] std::array<int32_t, 3> mmc5983ma_counts(const Mmc5983maDataRegisters& r) noexcept;
/// Measurement time per BW setting (datasheet Control1 BW table: 8, 4, 2, 0.5 ms).
[[nodiscard]] int64_t mmc5983ma_measurement_ns(uint8_t bandwidth) noexcept;

enum class Mmc5983maMode : uint8_t {
  kTriggeredSetReset,  ///< each output sample = one SET and one RESET measurement (offset removed every
                       ///< sample)
  kContinuous,         ///< chip-timed conversions at Cm_freq; the offset measured at init() is subtracted
};

struct Mmc5983maConfig {
  Mmc5983maMode mode = Mmc5983maMode::kTriggeredSetReset;
  uint8_t bandwidth = 0;        ///< Control1 BW: 0 = 100 Hz (8 ms per measurement)
  uint8_t continuous_freq = 5;  ///< Control2 Cm_freq in continuous mode: 5 = 100 Hz
  MagAxes axes{};  ///< Navigator mounting: chip axes = body axes unless the hardware file says otherwise
  uint32_t temperature_period = 50;  ///< a temperature conversion every this many field samples (0 = never)
  uint32_t stuck_frames = 50;
  int64_t stale_timeout_ns = 250'000'000;
};

class Mmc5983ma final : public hal::Magnetometer {
 public:
  Mmc5983ma(hal::SpiBus& spi, hal::Clock& clock, const Mmc5983maConfig& config) noexcept;

  /// Reads the product ID only (no reset): what the probe uses to tell the chip is there.
  [[nodiscard]] hal::Status identify() noexcept;
  /// Start-up (waits ~30 ms): SW_RST, product ID (kNoDevice otherwise), BW, one SET and one RESET measurement
  /// to learn the bridge offset (kBadData if a measurement does not complete), then the measurement mode.
  [[nodiscard]] hal::Status init() noexcept;
  /// Never waits: checks Meas_M_Done, reads the data when done and starts the next conversion. kNotReady
  /// while a conversion runs or half of a SET/RESET pair is in; kBadData when an axis is at the 18-bit rail
  /// (overflow, |B| > 8 G) or the data is stuck; kTimeout when no conversion completed for stale_timeout_ns.
  [[nodiscard]] hal::Status read(hal::MagSample& out) noexcept override;

  /// Bridge offset from the latest SET/RESET pair, µT in chip axes.
  [[nodiscard]] const std::array<double, 3>& offset_ut() const noexcept { return offset_ut_; }
  [[nodiscard]] uint32_t overflow_count() const noexcept { return overflows_; }
  [[nodiscard]] uint32_t stuck_count() const noexcept { return stuck_; }
  [[nodiscard]] uint32_t bus_errors() const noexcept { return bus_errors_; }

 private:
  enum class Phase : uint8_t { kIdle, kSetMeasure, kResetMeasure, kTemperature, kContinuous };
  [[nodiscard]] hal::Status write_reg(Mmc5983maRegister reg, uint8_t value) noexcept;
  [[nodiscard]] hal::Status read_regs(Mmc5983maRegister first, uint8_t* out, std::size_t n) noexcept;
  [[nodiscard]] hal::Status start(Phase p) noexcept;
  [[nodiscard]] hal::Status read_counts(std::array<int32_t, 3>& counts, std::array<uint8_t, 7>& raw) noexcept;
  /// Blocking single measurement for init(): pulse (SET/RESET bit) then TM_M, wait, read.
  [[nodiscard]] hal::Status measure_blocking(uint8_t pulse_bit, std::array<int32_t, 3>& counts) noexcept;

  hal::SpiBus& spi_;
  hal::Clock& clock_;
  Mmc5983maConfig config_;
  MagHealth health_;
  bool ready_ = false;
  Phase phase_ = Phase::kIdle;
  std::array<int32_t, 3> set_counts_{};
  std::array<uint8_t, 7> set_raw_{};
  std::array<double, 3> offset_ut_{};
  double temperature_c_;
  uint32_t samples_ = 0;
  uint32_t overflows_ = 0, stuck_ = 0, bus_errors_ = 0;
};

}  // namespace drivers
