#pragma once
/// An in-memory CAN segment: any number of endpoints, each a hal::CanBus; a frame sent on one endpoint is
/// received by every other endpoint (like sockets on a vcan interface, without own-message echo). Fixed-size
/// queues, no allocation after construction. For unit tests and the host simulation (firmware ↔ simulated ESC
/// node).
#include <array>
#include <cstddef>

#include "hal/buses.hpp"

namespace drivers::dronecan {

class MemoryCanSegment;

class MemoryCanEndpoint final : public hal::CanBus {
 public:
  static constexpr size_t kQueue = 256;
  [[nodiscard]] hal::Status send(const hal::CanFrame& frame) noexcept override;
  [[nodiscard]] hal::Status receive(hal::CanFrame& frame, int64_t timeout_ns) noexcept override;
  [[nodiscard]] hal::CanBusState state() const noexcept override { return state_; }

  /// Test hooks: queue a frame for this endpoint only, force a state, make send() report a full TX queue.
  bool inject(const hal::CanFrame& frame) noexcept;
  void set_state(hal::CanBusState s) noexcept { state_ = s; }
  void set_tx_full(bool full) noexcept { tx_full_ = full; }
  [[nodiscard]] size_t pending() const noexcept { return count_; }
  [[nodiscard]] size_t dropped() const noexcept { return dropped_; }

 private:
  friend class MemoryCanSegment;
  MemoryCanSegment* segment_ = nullptr;
  std::array<hal::CanFrame, kQueue> q_{};
  size_t head_ = 0;
  size_t count_ = 0;
  size_t dropped_ = 0;
  hal::CanBusState state_ = hal::CanBusState::kActive;
  bool tx_full_ = false;
};

class MemoryCanSegment {
 public:
  static constexpr size_t kMaxEndpoints = 4;
  MemoryCanSegment() noexcept {
    for (auto& e : ep_) e.segment_ = this;
  }
  MemoryCanSegment(const MemoryCanSegment&) = delete;
  MemoryCanSegment& operator=(const MemoryCanSegment&) = delete;
  [[nodiscard]] MemoryCanEndpoint& endpoint(size_t i) noexcept { return ep_[i]; }
  /// Every frame ever sent on the segment, up to kLog (for tests that compare wire traffic).
  static constexpr size_t kLog = 512;
  [[nodiscard]] size_t log_size() const noexcept { return log_count_; }
  [[nodiscard]] const hal::CanFrame& log(size_t i) const noexcept { return log_[i]; }
  void clear_log() noexcept { log_count_ = 0; }

 private:
  friend class MemoryCanEndpoint;
  void broadcast(const MemoryCanEndpoint* from, const hal::CanFrame& f) noexcept {
    if (log_count_ < kLog) log_[log_count_++] = f;
    for (auto& e : ep_) {
      if (&e != from) (void)e.inject(f);
    }
  }
  std::array<MemoryCanEndpoint, kMaxEndpoints> ep_{};
  std::array<hal::CanFrame, kLog> log_{};
  size_t log_count_ = 0;
};

inline hal::Status MemoryCanEndpoint::send(const hal::CanFrame& frame) noexcept {
  if (state_ == hal::CanBusState::kBusOff) return hal::Status::kBusError;
  if (tx_full_) return hal::Status::kWouldBlock;
  if (frame.len > 8) return hal::Status::kInvalidArgument;
  segment_->broadcast(this, frame);
  return hal::Status::kOk;
}

inline hal::Status MemoryCanEndpoint::receive(hal::CanFrame& frame, int64_t /*timeout_ns*/) noexcept {
  if (count_ == 0) return hal::Status::kNotReady;  // no waiting: nothing else can send while we block
  frame = q_[head_];
  head_ = (head_ + 1) % kQueue;
  --count_;
  return hal::Status::kOk;
}

inline bool MemoryCanEndpoint::inject(const hal::CanFrame& frame) noexcept {
  if (count_ == kQueue) {
    ++dropped_;
    return false;
  }
  q_[(head_ + count_) % kQueue] = frame;
  ++count_;
  return true;
}

}  // namespace drivers::dronecan
