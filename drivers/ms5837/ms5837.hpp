#pragma once
/// TE Connectivity MS5837-30BA pressure sensor (datasheet MS5837-30BA, Rev. A5/2019 "ENG_DS_MS5837-30BA")
/// over hal::I2cBus at 0x76. A non-blocking state machine: each read() issues at most one bus transaction
/// pair and never waits for a conversion; a conversion is read on a later call once the datasheet's maximum
/// conversion time for the chosen OSR has passed on the hal::Clock.
#include <array>
#include <cstdint>

#include "control/physics.hpp"
#include "hal/buses.hpp"
#include "hal/clock.hpp"
#include "hal/devices.hpp"

namespace drivers {

/// Commands, datasheet "COMMANDS" table (p. 9): the chip has no registers, only command bytes.
enum class Ms5837Command : uint8_t {
  kReset = 0x1E,
  kConvertD1Base = 0x40,  ///< + 2·osr_index: D1 (pressure) at OSR 256…8192
  kConvertD2Base = 0x50,  ///< + 2·osr_index: D2 (temperature)
  kAdcRead = 0x00,
  kPromReadBase = 0xA0,  ///< + 2·word (0..6)
};

enum class Ms5837Osr : uint8_t { k256 = 0, k512, k1024, k2048, k4096, k8192 };

/// Maximum ADC conversion time per OSR (0.6 / 1.17 / 2.28 / 4.54 / 9.04 / 18.08 ms), in ns: the max column of
/// the "ADC conversion time" table of this MEAS sensor family. OSR 8192 (0x4A/0x5A) is in the 2015
/// datasheet's command table only; REV C2 (12/2019) lists OSR 256…4096, so k4096 is the default.
[[nodiscard]] constexpr int64_t ms5837_conversion_ns(Ms5837Osr osr) noexcept {
  constexpr int64_t kNs[6] = {600'000, 1'170'000, 2'280'000, 4'540'000, 9'040'000, 18'080'000};
  return kNs[static_cast<uint8_t>(osr) % 6];
}

using Ms5837Prom = std::array<uint16_t, 7>;  ///< words 0..6; word 0 bits 15..12 hold the CRC-4

/// CRC-4 over the PROM as in the datasheet's "CYCLIC REDUNDANCY CHECK (CRC)" section (polynomial x⁴+x+1 run
/// over the 16 bytes of words 0..7 with the CRC nibble and word 7 zeroed). Returns the 4-bit CRC.
[[nodiscard]] uint8_t ms5837_crc4(const Ms5837Prom& prom) noexcept;

struct Ms5837Result {
  int32_t d_t = 0;
  int32_t temp_first = 0;  ///< first order, 0.01 °C
  int32_t p_first = 0;     ///< first order, 0.1 mbar (30BA)
  int32_t temp = 0;        ///< second order, 0.01 °C
  int32_t p = 0;           ///< second order, 0.1 mbar
};

/// First- and second-order compensation, datasheet "PRESSURE AND TEMPERATURE CALCULATION" and "SECOND ORDER
/// TEMPERATURE COMPENSATION" (30BA coefficients), 64-bit integers; every 2ⁿ division is an arithmetic right
/// shift (floor), which the datasheet's example needs (TEMP = 1981, not 1982).
[[nodiscard]] Ms5837Result ms5837_compensate(const Ms5837Prom& prom, uint32_t d1, uint32_t d2) noexcept;

struct Ms5837Config {
  uint8_t address = 0x76;
  Ms5837Osr osr = Ms5837Osr::k4096;
  double fluid_density_kgpm3 = 997.0;  ///< fresh water; 1029 for sea water
  double surface_pressure_pa = 101325.0;
  double gravity_mps2 = control::kStandardGravityMps2;
};

class Ms5837 final : public hal::DepthSensor {
 public:
  Ms5837(hal::I2cBus& bus, hal::Clock& clock, const Ms5837Config& config) noexcept;

  /// Start-up (may wait): reset, 3 ms PROM reload, read PROM words 0..6, check CRC-4. kBadData on a CRC
  /// mismatch or an all-0/all-1 PROM (a stuck bus passes a CRC of zeros); the driver then refuses to run.
  [[nodiscard]] hal::Status init() noexcept;

  /// Advances the state machine by at most one step and returns the newest sample (kNotReady when nothing
  /// new).
  [[nodiscard]] hal::Status read(hal::DepthSample& out) noexcept override;

  /// Use the latest pressure as the surface reference (depth 0).
  [[nodiscard]] hal::Status calibrate_surface() noexcept;

  [[nodiscard]] const Ms5837Prom& prom() const noexcept { return prom_; }
  [[nodiscard]] uint32_t zero_reads() const noexcept { return zero_reads_; }
  [[nodiscard]] uint32_t bus_errors() const noexcept { return bus_errors_; }
  [[nodiscard]] const Ms5837Result& last_result() const noexcept { return result_; }

 private:
  enum class Phase : uint8_t { kIdle, kConvertingD1, kConvertingD2 };
  [[nodiscard]] hal::Status command(uint8_t cmd) noexcept;
  [[nodiscard]] hal::Status read_adc(uint32_t& value) noexcept;

  hal::I2cBus& bus_;
  hal::Clock& clock_;
  Ms5837Config config_;
  Ms5837Prom prom_{};
  bool ready_ = false;
  Phase phase_ = Phase::kIdle;
  int64_t conversion_started_ns_ = 0;
  uint32_t d1_ = 0;
  Ms5837Result result_{};
  hal::DepthSample sample_{};
  bool fresh_ = false;
  uint32_t zero_reads_ = 0;
  uint32_t bus_errors_ = 0;
};

}  // namespace drivers
