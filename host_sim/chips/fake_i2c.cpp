#include "host_sim/chips/fake_i2c.hpp"

namespace host_sim::chips {

hal::Status FakeI2cBus::write_read(uint8_t address, std::span<const uint8_t> tx,
                                   std::span<uint8_t> rx) noexcept {
  hal::Status s = hal::Status::kOk;
  if (address > 0x7F) {
    s = hal::Status::kInvalidArgument;
  } else if (fail_count_ > 0) {
    --fail_count_;
    s = fail_status_;
  } else if (devices_[address] == nullptr) {
    s = hal::Status::kNack;
  } else {
    s = devices_[address]->transact(tx, rx);
  }
  if (recording_) {
    try {
      log_.push_back(I2cTransaction{address, std::vector<uint8_t>(tx.begin(), tx.end()), rx.size(), s});
    } catch (...) {
    }
  }
  return s;
}

}  // namespace host_sim::chips
