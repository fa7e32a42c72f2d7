#pragma once
/// hal::CanBus on a Linux SocketCAN raw socket (Documentation/networking/can.rst in the kernel sources: "RAW
/// Protocol Sockets with can_filters", CAN_RAW_FILTER, CAN_RAW_ERR_FILTER, "Network Problem Notifications"
/// and include/uapi/linux/can/error.h for the error-frame classes). Non-blocking: send() uses MSG_DONTWAIT
/// and maps ENOBUFS/EAGAIN (full TX queue) to kWouldBlock; receive() waits with poll() at most timeout_ns.
/// Error frames (bus-off, error-passive/warning, restarted) update state() and are returned as frames with
/// `error` set.
#include <array>
#include <cstdint>
#include <span>

#include "hal/buses.hpp"

namespace platform::linux_os {

struct CanFilter {
  uint32_t id = 0;    ///< 29-bit (extended) identifier bits to match
  uint32_t mask = 0;  ///< bits of `id` that must match; 0 accepts every extended frame
};

struct SocketCanCounters {
  uint64_t tx_frames = 0;
  uint64_t tx_would_block = 0;  ///< ENOBUFS/EAGAIN: frame dropped by the caller (newest command wins)
  uint64_t tx_errors = 0;
  uint64_t rx_frames = 0;
  uint64_t rx_error_frames = 0;
  uint64_t rx_errors = 0;
  uint64_t bus_off_events = 0;
  uint64_t restarts = 0;
};

class SocketCan final : public hal::CanBus {
 public:
  static constexpr size_t kMaxFilters = 8;
  SocketCan() = default;
  ~SocketCan() override;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  /// Opens a raw socket bound to `iface` (e.g. "can0", "vcan0") with the given extended-frame filters (empty:
  /// all extended frames) and error frames for bus-off, controller problems and restarts. Start-up only.
  /// kNotSupported when the kernel has no CAN (socket(AF_CAN) fails), kNoDevice for an unknown interface,
  /// kInvalidArgument for a bad name or too many filters. error() then describes the failure.
  [[nodiscard]] hal::Status open(const char* iface, std::span<const CanFilter> filters = {}) noexcept;
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] const char* error() const noexcept { return error_.data(); }

  [[nodiscard]] hal::Status send(const hal::CanFrame& frame) noexcept override;
  [[nodiscard]] hal::Status receive(hal::CanFrame& frame, int64_t timeout_ns) noexcept override;
  /// Waits at most timeout_ns for a frame to be readable, without reading it (for a reader that drains the
  /// socket itself, e.g. host_sim::CanEscNode). False on timeout or when closed.
  [[nodiscard]] bool wait_readable(int64_t timeout_ns) noexcept;
  [[nodiscard]] hal::CanBusState state() const noexcept override { return state_; }
  [[nodiscard]] const SocketCanCounters& counters() const noexcept { return counters_; }

 private:
  void on_error_frame(uint32_t can_id, const uint8_t* data) noexcept;
  void set_error(const char* what, const char* iface, int err) noexcept;
  int fd_ = -1;
  hal::CanBusState state_ = hal::CanBusState::kActive;
  SocketCanCounters counters_{};
  std::array<char, 160> error_{};
};

}  // namespace platform::linux_os
