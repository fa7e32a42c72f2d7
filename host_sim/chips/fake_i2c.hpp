#pragma once
/// A fake I²C adapter: routes each transaction to the fake chip at its address (kNack when nobody answers)
/// and injects faults (the next N transactions NACK or time out). Records every transaction for
/// register-level tests.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "hal/buses.hpp"

namespace host_sim::chips {

/// A chip behind FakeI2cBus: one transaction = optional write phase then optional read phase (repeated
/// start).
class FakeI2cDevice {
 public:
  virtual ~FakeI2cDevice() = default;
  [[nodiscard]] virtual hal::Status transact(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept = 0;
};

struct I2cTransaction {
  uint8_t address = 0;
  std::vector<uint8_t> tx;
  std::size_t rx_len = 0;
  hal::Status status = hal::Status::kOk;
};

class FakeI2cBus final : public hal::I2cBus {
 public:
  void attach(uint8_t address, FakeI2cDevice* device) noexcept { devices_[address & 0x7F] = device; }
  [[nodiscard]] hal::Status write_read(uint8_t address, std::span<const uint8_t> tx,
                                       std::span<uint8_t> rx) noexcept override;

  /// Fault injection: the next `n` transactions fail with `status` (kNack, kTimeout, kBusError).
  void fail_next(int n, hal::Status status) noexcept {
    fail_count_ = n;
    fail_status_ = status;
  }
  /// Recording is off by default (it allocates); tests switch it on.
  void set_recording(bool on) { recording_ = on; }
  [[nodiscard]] const std::vector<I2cTransaction>& log() const noexcept { return log_; }
  void clear_log() { log_.clear(); }

 private:
  std::array<FakeI2cDevice*, 128> devices_{};
  int fail_count_ = 0;
  hal::Status fail_status_ = hal::Status::kNack;
  bool recording_ = false;
  std::vector<I2cTransaction> log_;
};

}  // namespace host_sim::chips
