#pragma once
/// A GPIO line for tests: level set by the test (or the plant's leak model), optional read errors.
#include "hal/buses.hpp"

namespace host_sim::chips {

class FakeGpioLine final : public hal::GpioLine {
 public:
  [[nodiscard]] hal::Status read(bool& level) noexcept override {
    if (fail_) return hal::Status::kBusError;
    level = level_;
    return hal::Status::kOk;
  }
  [[nodiscard]] hal::Status write(bool level) noexcept override {
    if (fail_) return hal::Status::kBusError;
    level_ = level;
    ++writes_;
    return hal::Status::kOk;
  }
  void set_level(bool level) noexcept { level_ = level; }
  [[nodiscard]] bool level() const noexcept { return level_; }
  void set_fail(bool fail) noexcept { fail_ = fail; }
  [[nodiscard]] int writes() const noexcept { return writes_; }

 private:
  bool level_ = false;
  bool fail_ = false;
  int writes_ = 0;
};

}  // namespace host_sim::chips
