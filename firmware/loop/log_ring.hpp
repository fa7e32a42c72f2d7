#pragma once
/// Preallocated single-producer/single-consumer ring of loop records: the loop pushes (never blocks, never
/// allocates; a full ring drops the newest record and counts it), a consumer outside the loop drains it.
#include <array>
#include <atomic>
#include <cstdint>

#include "control/types.hpp"

namespace firmware {

struct LogRecord {
  double t_s = 0.0;
  control::Vec6 eta = control::Vec6::Zero();
  control::Vec6 nu = control::Vec6::Zero();
  control::Vec6 eta_d = control::Vec6::Zero();
  control::Wrench tau = control::Wrench::Zero();
  control::ThrusterCommands u = control::ThrusterCommands::Zero();
  control::Vec6 eta_true = control::Vec6::Zero();  ///< host only: the plant's truth (NaN on a vehicle)
  uint8_t mode = 0;
  bool saturated = false;
  float step_us = 0.0f;
};

template <std::size_t N>
class LogRing {
  static_assert((N & (N - 1)) == 0, "capacity must be a power of two");

 public:
  bool push(const LogRecord& r) noexcept {
    const uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    buf_[h & (N - 1)] = r;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool pop(LogRecord& r) noexcept {
    const uint64_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    r = buf_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }

 private:
  std::array<LogRecord, N> buf_{};
  std::atomic<uint64_t> head_{0}, tail_{0}, dropped_{0};
};

}  // namespace firmware
