#pragma once
/// Freshness and stuck-data bookkeeping shared by the magnetometer drivers: a sample is stale when no new
/// conversion arrived for `stale_timeout_ns`, stuck when the raw frame repeats `stuck_frames` times (real
/// sensors always show a few LSB of noise).
#include <algorithm>
#include <array>
#include <cstdint>

namespace drivers {

class MagHealth {
 public:
  MagHealth(uint32_t stuck_frames, int64_t stale_timeout_ns) noexcept
      : stuck_frames_(stuck_frames), stale_timeout_ns_(stale_timeout_ns) {}

  void restart(int64_t now_ns) noexcept {
    last_new_ns_ = now_ns;
    same_ = 0;
  }
  /// A new raw frame (any size up to 12 bytes). Returns true when it is stuck.
  template <std::size_t N>
  [[nodiscard]] bool new_frame(const std::array<uint8_t, N>& raw, int64_t now_ns) noexcept {
    static_assert(N <= 12);
    last_new_ns_ = now_ns;
    const bool same = std::equal(raw.begin(), raw.end(), last_.begin());
    std::copy(raw.begin(), raw.end(), last_.begin());
    same_ = same ? same_ + 1 : 0;
    return same_ + 1 >= stuck_frames_;
  }
  [[nodiscard]] bool stale(int64_t now_ns) const noexcept {
    return now_ns - last_new_ns_ > stale_timeout_ns_;
  }

 private:
  uint32_t stuck_frames_;
  int64_t stale_timeout_ns_;
  std::array<uint8_t, 12> last_{};
  uint32_t same_ = 0;
  int64_t last_new_ns_ = 0;
};

/// Chip axes → body axes: body[i] = sign[i] · chip[axis[i]].
struct MagAxes {
  std::array<uint8_t, 3> axis{0, 1, 2};
  std::array<int8_t, 3> sign{1, 1, 1};
  [[nodiscard]] bool valid() const noexcept {
    for (std::size_t i = 0; i < 3; ++i)
      if (axis[i] > 2 || (sign[i] != 1 && sign[i] != -1)) return false;
    return axis[0] != axis[1] && axis[1] != axis[2] && axis[0] != axis[2];
  }
  [[nodiscard]] std::array<double, 3> to_body(const std::array<double, 3>& chip) const noexcept {
    std::array<double, 3> b{};
    for (std::size_t i = 0; i < 3; ++i) b[i] = sign[i] * chip[axis[i]];
    return b;
  }
};

}  // namespace drivers
