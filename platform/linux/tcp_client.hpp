#pragma once
/// TCP client for line-oriented devices (the DVL A50's JSON stream), as a hal::LineStream. Every call is
/// non-blocking and bounded: the socket is O_NONBLOCK, connect() runs in the background (EINPROGRESS,
/// completion checked with poll(…, 0) and SO_ERROR), a failed or timed-out attempt or a silent link is closed
/// and retried after an exponential back-off. The peer address is a numeric IPv4 (no DNS: resolution can
/// block).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "hal/buses.hpp"
#include "hal/clock.hpp"

namespace platform {

/// Splits a byte stream into lines ('\n', a trailing '\r' is dropped) in a fixed buffer. A line longer than
/// the caller's buffer or than the framer's capacity is dropped up to its newline and reported once as
/// kBadData; the stream stays in step.
class LineFramer {
 public:
  static constexpr std::size_t kCapacity = 8192;
  /// Appends up to `n` bytes; returns how many were taken (less than n only when the buffer is full).
  std::size_t feed(const char* data, std::size_t n) noexcept;
  /// Room left for feed().
  [[nodiscard]] std::size_t space() const noexcept { return kCapacity - len_; }
  [[nodiscard]] hal::Status next_line(std::span<char> out, std::size_t& len) noexcept;
  void clear() noexcept {
    len_ = 0;
    discarding_ = false;
  }
  [[nodiscard]] uint32_t dropped_lines() const noexcept { return dropped_; }

 private:
  std::array<char, kCapacity> buf_{};
  std::size_t len_ = 0;
  bool discarding_ = false;
  uint32_t dropped_ = 0;
};

struct TcpClientConfig {
  std::string host =
      "192.168.194.95";  ///< A50 default static IP; the Navigator setups often use 192.168.2.95
  uint16_t port = 16171;
  int64_t connect_timeout_ns = 1'000'000'000;
  int64_t backoff_min_ns = 100'000'000;
  int64_t backoff_max_ns = 5'000'000'000;
  /// No byte received for this long: the link is declared dead and reconnected (the A50 reports at ≥ 2 Hz).
  /// 0 disables.
  int64_t idle_timeout_ns = 3'000'000'000;
};

class TcpClient final : public hal::LineStream {
 public:
  /// Validates the address (kInvalidArgument from status() when not a numeric IPv4); never connects here.
  TcpClient(hal::Clock& clock, const TcpClientConfig& config);
  ~TcpClient() override;
  TcpClient(const TcpClient&) = delete;
  TcpClient& operator=(const TcpClient&) = delete;

  /// Advances the connection state machine (connect, completion, back-off, idle timeout). Called by
  /// read_line() and write_line(); call it directly to connect before the first read.
  void poll() noexcept;

  [[nodiscard]] hal::Status read_line(std::span<char> buf, std::size_t& len) noexcept override;
  /// Queues "line\n" (kWouldBlock when the send queue lacks room for the whole line, kClosed when not
  /// connected).
  [[nodiscard]] hal::Status write_line(std::span<const char> line) noexcept override;
  [[nodiscard]] bool connected() const noexcept override { return state_ == State::kConnected; }

  [[nodiscard]] hal::Status config_status() const noexcept { return config_status_; }
  [[nodiscard]] uint32_t connects() const noexcept { return connects_; }
  [[nodiscard]] uint32_t failures() const noexcept { return failures_; }
  [[nodiscard]] int64_t current_backoff_ns() const noexcept { return backoff_ns_; }
  [[nodiscard]] const LineFramer& framer() const noexcept { return framer_; }

 private:
  enum class State : uint8_t { kIdle, kConnecting, kConnected, kBackoff };
  void start_connect(int64_t now) noexcept;
  void fail(int64_t now) noexcept;
  void flush() noexcept;
  void receive() noexcept;

  hal::Clock& clock_;
  TcpClientConfig config_;
  hal::Status config_status_ = hal::Status::kOk;
  uint32_t addr_be_ = 0;
  int fd_ = -1;
  State state_ = State::kIdle;
  int64_t deadline_ns_ = 0;
  int64_t last_rx_ns_ = 0;
  int64_t backoff_ns_ = 0;
  LineFramer framer_;
  std::array<char, 4096> tx_{};
  std::size_t tx_len_ = 0;
  uint32_t connects_ = 0;
  uint32_t failures_ = 0;
};

}  // namespace platform
