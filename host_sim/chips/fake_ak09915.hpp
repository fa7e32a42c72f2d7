#pragma once
/// Register-level AK09915 behind FakeI2cBus: WIA1/WIA2 (0x48/0x10 unless told otherwise), SRST, CNTL2
/// continuous modes producing a sample every period on the simulation clock (DRDY, DOR when a sample is
/// overwritten unread), ST2 read ending the read cycle (clears DRDY), HOFL when |B| on an axis exceeds
/// 4912 µT, address auto-increment 0x00–0x03 → 0x10–0x18 → 0x00 (datasheet register map). Field in chip axes.
#include <array>
#include <cstdint>
#include <random>

#include "hal/clock.hpp"
#include "host_sim/chips/fake_i2c.hpp"

namespace host_sim::chips {

class FakeAk09915 final : public FakeI2cDevice {
 public:
  explicit FakeAk09915(hal::Clock& clock, uint8_t device_id = 0x10, uint64_t seed = 11) noexcept;
  [[nodiscard]] hal::Status transact(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept override;

  void set_field_ut(const std::array<double, 3>& field_chip_ut) noexcept { field_ut_ = field_chip_ut; }
  void set_noise_ut(double std_ut) noexcept { noise_std_ut_ = std_ut; }
  void set_frozen(bool on) noexcept { frozen_ = on; }
  [[nodiscard]] uint8_t reg(uint8_t a) const noexcept { return regs_[a]; }

 private:
  void reset_registers() noexcept;
  void update(int64_t now_ns) noexcept;
  [[nodiscard]] static uint8_t next_address(uint8_t a) noexcept;
  hal::Clock& clock_;
  std::array<uint8_t, 256> regs_{};
  uint8_t device_id_;
  std::array<double, 3> field_ut_{};
  double noise_std_ut_ = 0.0;
  int64_t next_sample_ns_ = -1;
  bool frozen_ = false;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

}  // namespace host_sim::chips
