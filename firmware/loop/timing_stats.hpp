#pragma once
/// Step-time statistics without allocation: a fixed histogram (0.05 µs bins up to 2 ms, then an overflow bin) plus
/// exact min/max/count. Percentiles are read from the histogram (resolution one bin) outside the loop.
#include <array>
#include <cstdint>
#include <limits>

namespace firmware {

class TimingStats {
 public:
  static constexpr double kBinUs = 0.05;
  static constexpr int kBins = 40000;  // 0 … 2000 µs

  void add(double us) noexcept {
    ++count_;
    if (us < min_us_) min_us_ = us;
    if (us > max_us_) max_us_ = us;
    sum_us_ += us;
    int b = static_cast<int>(us / kBinUs);
    if (b < 0) b = 0;
    if (b >= kBins) b = kBins;  // overflow bin
    ++bins_[static_cast<std::size_t>(b)];
  }
  void reset() noexcept { *this = TimingStats{}; }

  [[nodiscard]] uint64_t count() const noexcept { return count_; }
  [[nodiscard]] double min_us() const noexcept { return count_ ? min_us_ : 0.0; }
  [[nodiscard]] double max_us() const noexcept { return count_ ? max_us_ : 0.0; }
  [[nodiscard]] double mean_us() const noexcept { return count_ ? sum_us_ / static_cast<double>(count_) : 0.0; }
  /// q in [0, 1]; upper edge of the bin that holds the q-quantile (capped by max).
  [[nodiscard]] double quantile_us(double q) const noexcept {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    uint64_t seen = 0;
    for (int b = 0; b <= kBins; ++b) {
      seen += bins_[static_cast<std::size_t>(b)];
      if (seen >= rank) {
        if (b == kBins) return max_us_;  // overflow bin: only the exact max is known
        const double edge = (b + 1) * kBinUs;
        return edge < max_us_ ? edge : max_us_;
      }
    }
    return max_us_;
  }

 private:
  std::array<uint32_t, kBins + 1> bins_{};
  uint64_t count_ = 0;
  double min_us_ = std::numeric_limits<double>::infinity();
  double max_us_ = 0.0;
  double sum_us_ = 0.0;
};

}  // namespace firmware
