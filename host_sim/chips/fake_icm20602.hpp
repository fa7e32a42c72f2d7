#pragma once
/// Register-level ICM-20602 (and siblings by WHO_AM_I) behind a hal::SpiBus: 128 registers, SPI read bit 0x80
/// with auto-increment, DEVICE_RESET restoring reset values (PWR_MGMT_1 0x41, WHO_AM_I), data registers
/// encoded from physical values with the configured full scale, DATA_RDY_INT set by each new sample and
/// cleared by reading INT_STATUS. Faults: stuck data, MISO stuck high, saturation, bus errors, a spontaneous
/// YA_OFFSET_H change.
#include <array>
#include <cstdint>

#include "hal/buses.hpp"

namespace host_sim::chips {

class FakeIcm20602 final : public hal::SpiBus {
 public:
  explicit FakeIcm20602(uint8_t who_am_i = 0x12) noexcept;
  [[nodiscard]] hal::Status transfer(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept override;

  /// New sample in the chip's axes (rad/s, specific force m/s², °C). Sets DATA_RDY unless data is stuck.
  void set_sample(const std::array<double, 3>& gyro_radps, const std::array<double, 3>& accel_mps2,
                  double temperature_c) noexcept;
  [[nodiscard]] uint8_t reg(uint8_t address) const noexcept { return regs_[address & 0x7F]; }
  void poke(uint8_t address, uint8_t value) noexcept { regs_[address & 0x7F] = value; }

  void set_stuck(bool on) noexcept { stuck_ = on; }
  void set_miso_stuck_high(bool on) noexcept { miso_high_ = on; }
  void fail_next(int n, hal::Status s) noexcept {
    fail_count_ = n;
    fail_status_ = s;
  }
  [[nodiscard]] int resets() const noexcept { return resets_; }

 private:
  void reset_registers() noexcept;
  std::array<uint8_t, 128> regs_{};
  uint8_t who_am_i_;
  uint8_t factory_ya_offset_h_ = 0x1C;
  bool stuck_ = false;
  bool miso_high_ = false;
  int fail_count_ = 0;
  hal::Status fail_status_ = hal::Status::kBusError;
  int resets_ = 0;
};

}  // namespace host_sim::chips
