#pragma once
/// Topside command channel: a UDP endpoint on its own thread that parses datagrams (command_parser.hpp),
/// replies to each sender and publishes into a CommandMailbox the control loop reads without locks or
/// allocation.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>

#include "firmware/link/command_parser.hpp"
#include "hal/clock.hpp"

namespace firmware::link {

/// Single writer (the channel thread), any number of lock-free readers (the loop). Nothing here allocates.
class CommandMailbox {
 public:
  struct SetpointMsg {
    std::array<double, 6> eta_d{};
    std::array<double, 6> nu_d{};
  };

  // --- writer side (channel thread) ---
  void publish_setpoint(const SetpointMsg& sp) noexcept;
  void post_arm() noexcept { arm_.store(true, std::memory_order_release); }
  void post_disarm() noexcept { disarm_.store(true, std::memory_order_release); }
  void post_mode(FlightMode m) noexcept {
    mode_.store(static_cast<uint8_t>(m), std::memory_order_relaxed);
    mode_pending_.store(true, std::memory_order_release);
  }

  // --- reader side (loop) ---
  /// Latest set-point (seqlock read). False until one arrived, or when the writer kept it busy for every
  /// retry (the caller keeps its previous copy then).
  [[nodiscard]] bool latest_setpoint(SetpointMsg& out) const noexcept;
  /// Number of set-points published so far.
  [[nodiscard]] uint64_t setpoint_count() const noexcept { return sp_count_.load(std::memory_order_acquire); }
  /// Each request is returned once (exchange): true when an arm/disarm arrived since the last take.
  bool take_arm() noexcept { return arm_.exchange(false, std::memory_order_acq_rel); }
  bool take_disarm() noexcept { return disarm_.exchange(false, std::memory_order_acq_rel); }
  /// True (once) when a mode message arrived since the last take; `out` is the latest requested mode.
  bool take_mode(FlightMode& out) noexcept {
    if (!mode_pending_.exchange(false, std::memory_order_acq_rel)) return false;
    out = static_cast<FlightMode>(mode_.load(std::memory_order_relaxed));
    return true;
  }

  /// Time of the last accepted datagram on the channel's clock (ns). Give its address to
  /// firmware::LoopDevices::heartbeat_ns; the clock must be the loop's.
  std::atomic<int64_t> heartbeat_ns{0};

 private:
  static constexpr int kReadRetries = 8;
  std::atomic<uint32_t> seq_{0};              // odd while the writer is inside publish_setpoint()
  std::array<std::atomic<double>, 12> sp_{};  // eta_d then nu_d; atomics so a torn read is no data race
  std::atomic<uint64_t> sp_count_{0};
  std::atomic<bool> arm_{false}, disarm_{false}, mode_pending_{false};
  std::atomic<uint8_t> mode_{0};
};

struct CommandChannelConfig {
  std::string bind_address = "127.0.0.1";  ///< IPv4 dotted quad; loopback unless the owner opens it up
  uint16_t port = 14660;                   ///< 0 = an ephemeral port (tests); see CommandChannel::port()
  int poll_timeout_ms = 20;                ///< stop() latency bound
};

class CommandChannel {
 public:
  /// Writes the owner's state line (no newline needed) into buf[0, cap) and returns its length (0 = none).
  /// Called from the channel thread after each accepted datagram, and once by stop() for the last state sent
  /// to the last topside that spoke; must be thread-safe against the loop.
  using StateHook = std::function<std::size_t(char* buf, std::size_t cap)>;

  CommandChannel(CommandChannelConfig cfg, hal::Clock& clock, CommandMailbox& mailbox);
  ~CommandChannel();
  CommandChannel(const CommandChannel&) = delete;
  CommandChannel& operator=(const CommandChannel&) = delete;

  /// Set before start().
  void set_state_hook(StateHook hook) { hook_ = std::move(hook); }
  /// Judges each parsed set-point before it is published (the vehicle's envelope): false refuses it, with
  /// `why` (NUL-terminated, at most cap bytes) in the reply's "detail". Called from the channel thread.
  using SetpointCheck = std::function<bool(const Command& c, char* why, std::size_t cap)>;
  void set_setpoint_check(SetpointCheck check) { check_ = std::move(check); }

  /// Start-up: binds the socket and starts the thread; stamps heartbeat_ns with now so link-loss counts from
  /// here. Throws std::runtime_error naming the address, port and errno text on a bad address or a failed
  /// bind.
  void start();
  /// Joins the thread (within about poll_timeout_ms) and closes the socket. Idempotent.
  void stop() noexcept;

  [[nodiscard]] uint16_t port() const noexcept { return bound_port_; }
  [[nodiscard]] uint64_t accepted() const noexcept { return accepted_.load(std::memory_order_relaxed); }
  [[nodiscard]] uint64_t rejected(RejectReason r) const noexcept {
    return rejected_[static_cast<std::size_t>(r)].load(std::memory_order_relaxed);
  }

 private:
  void run() noexcept;
  void handle(const char* data, std::size_t n, std::size_t wire_n, const void* from,
              unsigned from_len) noexcept;

  CommandChannelConfig cfg_;
  hal::Clock& clock_;
  CommandMailbox& mailbox_;
  StateHook hook_;
  SetpointCheck check_;
  std::array<uint8_t, 128> peer_{};  ///< sockaddr bytes of the last topside that sent a valid datagram
  unsigned peer_len_ = 0;
  CommandParser parser_;
  int fd_ = -1;
  uint16_t bound_port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::atomic<uint64_t> accepted_{0};
  std::array<std::atomic<uint64_t>, static_cast<std::size_t>(RejectReason::kCount)> rejected_{};
};

}  // namespace firmware::link
