#include "drivers/leak/leak_probe.hpp"

namespace drivers {

hal::Status LeakProbe::read(bool& leak) noexcept {
  bool level = false;
  const hal::Status s = line_.read(level);
  const int64_t now = clock_.now_ns();
  if (s != hal::Status::kOk) {
    ++read_errors_;
    leak = stable_;
    return s;
  }
  const bool wet = level == config_.active_high;
  if (wet == stable_) {
    candidate_ = stable_;
  } else if (wet != candidate_) {
    candidate_ = wet;
    candidate_since_ns_ = now;
  }
  if (candidate_ != stable_ && now - candidate_since_ns_ >= config_.debounce_ns) stable_ = candidate_;
  leak = stable_;
  return hal::Status::kOk;
}

}  // namespace drivers
