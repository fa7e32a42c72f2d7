#pragma once
/// Asahi Kasei AK09915 3-axis Hall-effect magnetometer over hal::I2cBus (AK09915 datasheet: "Register map",
/// "Register description", "Operation mode"). Identified by WIA1 = 0x48 (AKM) and WIA2 = 0x10 (AK09915);
/// 16-bit two's-complement little-endian data, 0.15 µT/LSB, ±4912 µT. Continuous measurement modes 1–6 chosen
/// by CNTL2; a read of ST1..ST2 in one burst releases the data protection (reading ST2 ends the read cycle).
#include <array>
#include <cstdint>

#include "drivers/magnetometer/mag_health.hpp"
#include "hal/buses.hpp"
#include "hal/clock.hpp"
#include "hal/devices.hpp"

namespace drivers {

/// Register map (datasheet "Register map"; addresses 0x10–0x18 auto-increment and wrap).
enum class Ak09915Register : uint8_t {
  kWia1 = 0x00,  ///< company ID 0x48
  kWia2 = 0x01,  ///< device ID 0x10
  kSt1 = 0x10,   ///< bit 0 DRDY, bit 1 DOR (a sample was skipped)
  kHxl = 0x11,   ///< HXL, HXH, HYL, HYH, HZL, HZH: little-endian int16
  kTmps = 0x17,  ///< dummy/temperature slot of the burst (not used)
  kSt2 = 0x18,   ///< bit 3 HOFL (magnetic sensor overflow); reading it ends the read cycle
  kCntl1 = 0x30,
  kCntl2 = 0x31,  ///< MODE[4:0]
  kCntl3 = 0x32,  ///< bit 0 SRST (soft reset)
};

inline constexpr uint8_t kAk09915CompanyId = 0x48;
inline constexpr uint8_t kAk09915DeviceId = 0x10;
inline constexpr uint8_t kAk09915Address = 0x0C;  ///< CAD1 = CAD0 = 0
inline constexpr double kAk09915UtPerLsb = 0.15;

/// CNTL2 MODE values (datasheet "Operation mode" / CNTL2).
enum class Ak09915Mode : uint8_t {
  kPowerDown = 0x00,
  kSingle = 0x01,
  kContinuous10Hz = 0x02,
  kContinuous20Hz = 0x04,
  kContinuous50Hz = 0x06,
  kContinuous100Hz = 0x08,
  kContinuous200Hz = 0x0A,
  kContinuous1Hz = 0x0C,
};

/// ST1..ST2 as one burst (9 bytes).
struct Ak09915DataBlock {
  uint8_t st1;
  uint8_t hxl, hxh, hyl, hyh, hzl, hzh;
  uint8_t tmps;
  uint8_t st2;
};
static_assert(sizeof(Ak09915DataBlock) == 9, "ST1..ST2 is 9 registers");

/// Field counts from a burst.
[[nodiscard]] std::array<int16_t, 3> ak09915_counts(const Ak09915DataBlock& b) noexcept;

struct Ak09915Config {
  uint8_t address = kAk09915Address;
  Ak09915Mode mode = Ak09915Mode::kContinuous100Hz;
  MagAxes axes{};
  uint32_t stuck_frames = 50;
  int64_t stale_timeout_ns = 250'000'000;
};

class Ak09915 final : public hal::Magnetometer {
 public:
  Ak09915(hal::I2cBus& i2c, hal::Clock& clock, const Ak09915Config& config) noexcept;

  /// Reads WIA1/WIA2 only: kOk when both match, kNoDevice otherwise (kNack when nobody answers).
  [[nodiscard]] hal::Status identify() noexcept;
  /// Start-up: soft reset (SRST), identification, continuous mode, CNTL2 read back (kBadData on mismatch).
  [[nodiscard]] hal::Status init() noexcept;
  /// One burst ST1..ST2. kNotReady: DRDY clear; kBadData: HOFL set (overflow) or stuck data (`valid` false);
  /// kTimeout: no DRDY for stale_timeout_ns.
  [[nodiscard]] hal::Status read(hal::MagSample& out) noexcept override;

  [[nodiscard]] uint32_t overflow_count() const noexcept { return overflows_; }
  [[nodiscard]] uint32_t overrun_count() const noexcept { return overruns_; }
  [[nodiscard]] uint32_t stuck_count() const noexcept { return stuck_; }
  [[nodiscard]] uint32_t bus_errors() const noexcept { return bus_errors_; }

 private:
  [[nodiscard]] hal::Status write_reg(Ak09915Register reg, uint8_t value) noexcept;
  [[nodiscard]] hal::Status read_regs(Ak09915Register first, uint8_t* out, std::size_t n) noexcept;

  hal::I2cBus& i2c_;
  hal::Clock& clock_;
  Ak09915Config config_;
  MagHealth health_;
  bool ready_ = false;
  uint32_t overflows_ = 0, overruns_ = 0, stuck_ = 0, bus_errors_ = 0;
};

}  // namespace drivers
