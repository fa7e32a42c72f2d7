#pragma once
/// Register-level (command-level) MS5837-30BA: reset, PROM read, D1/D2 conversions that take the datasheet's
/// conversion time on a hal::Clock, ADC read returning 0 when no finished conversion is pending (and spoiling
/// a running one, as the datasheet warns). D1/D2 are produced by inverting the datasheet's compensation for
/// the pressure and temperature the plant sets. Faults: CRC corruption, forced zero reads, a stuck ADC.
#include <cstdint>

#include "drivers/ms5837/ms5837.hpp"
#include "hal/clock.hpp"
#include "host_sim/chips/fake_i2c.hpp"

namespace host_sim::chips {

class FakeMs5837 final : public FakeI2cDevice {
 public:
  /// Default PROM: the datasheet example C1…C6 with a valid CRC in word 0.
  explicit FakeMs5837(hal::Clock& clock) noexcept;
  [[nodiscard]] hal::Status transact(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept override;

  void set_prom(const drivers::Ms5837Prom& prom, bool fix_crc) noexcept;
  [[nodiscard]] const drivers::Ms5837Prom& prom() const noexcept { return prom_; }
  /// Raw ADC values returned for D1 and D2 (overrides set_environment until it is called again).
  void set_raw(uint32_t d1, uint32_t d2) noexcept {
    d1_ = d1;
    d2_ = d2;
  }
  /// Physical input: absolute pressure (Pa) and temperature (°C); D1/D2 follow from the inverse compensation.
  void set_environment(double pressure_pa, double temperature_c) noexcept;
  /// Faults.
  void corrupt_prom_bit(int word, int bit) noexcept { prom_[static_cast<std::size_t>(word)] ^= 1u << bit; }
  void force_zero_reads(int n) noexcept { zero_reads_ = n; }
  [[nodiscard]] int conversions() const noexcept { return conversions_; }
  [[nodiscard]] int early_reads() const noexcept { return early_reads_; }

 private:
  hal::Clock& clock_;
  drivers::Ms5837Prom prom_{};
  uint32_t d1_ = 0;
  uint32_t d2_ = 0;
  uint8_t pointer_cmd_ = 0;
  bool converting_ = false;
  bool pending_d1_ = false;
  int64_t ready_at_ns_ = 0;
  bool result_valid_ = false;
  int zero_reads_ = 0;
  int conversions_ = 0;
  int early_reads_ = 0;
};

}  // namespace host_sim::chips
