#pragma once
/// Register-level MMC5983MA behind a hal::SpiBus: read bit 0x80 with auto-increment, product ID 0x30, SW_RST,
/// SET/RESET coil pulses flipping the sensitive direction, TM_M / TM_T conversions that complete after the
/// BW's measurement time on the simulation clock (Meas_M_Done / Meas_T_Done, cleared by writing 1),
/// continuous mode (Cmm_en at Cm_freq), 18-bit output clamped at the rails. The field (chip axes, µT) comes
/// from set_field_ut(); the bridge offset (the error SET/RESET removes) and Gaussian noise are properties of
/// the fake chip.
#include <array>
#include <cstdint>
#include <random>

#include "hal/buses.hpp"
#include "hal/clock.hpp"

namespace host_sim::chips {

class FakeMmc5983ma final : public hal::SpiBus {
 public:
  explicit FakeMmc5983ma(hal::Clock& clock, uint8_t product_id = 0x30, uint64_t seed = 7) noexcept;
  [[nodiscard]] hal::Status transfer(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept override;

  void set_field_ut(const std::array<double, 3>& field_chip_ut) noexcept { field_ut_ = field_chip_ut; }
  void set_bridge_offset_ut(const std::array<double, 3>& o) noexcept { offset_ut_ = o; }
  void set_noise_ut(double std_ut) noexcept { noise_std_ut_ = std_ut; }
  void set_temperature_c(double t) noexcept { temperature_c_ = t; }
  /// Conversions never complete (a dead chip that still answers the bus).
  void set_frozen(bool on) noexcept { frozen_ = on; }
  void fail_next(int n, hal::Status s) noexcept {
    fail_count_ = n;
    fail_status_ = s;
  }
  [[nodiscard]] uint8_t reg(uint8_t a) const noexcept { return regs_[a & 0x3F]; }
  [[nodiscard]] int set_pulses() const noexcept { return set_pulses_; }
  [[nodiscard]] int reset_pulses() const noexcept { return reset_pulses_; }

 private:
  void reset_registers() noexcept;
  void update(int64_t now_ns) noexcept;  ///< completes conversions whose time has come
  void latch_field() noexcept;
  hal::Clock& clock_;
  std::array<uint8_t, 64> regs_{};
  uint8_t product_id_;
  std::array<double, 3> field_ut_{};
  std::array<double, 3> offset_ut_{};
  double noise_std_ut_ = 0.0;
  double temperature_c_ = 20.0;
  int polarity_ = 1;  ///< +1 after SET, −1 after RESET
  int64_t field_done_ns_ = -1, temp_done_ns_ = -1, next_continuous_ns_ = -1;
  bool frozen_ = false;
  int fail_count_ = 0;
  hal::Status fail_status_ = hal::Status::kBusError;
  int set_pulses_ = 0, reset_pulses_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

}  // namespace host_sim::chips
