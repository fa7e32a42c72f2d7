#pragma once
/// Buses the drivers use. Every call has a bounded duration (the backend applies its timeout) and returns a Status;
/// none throws or allocates. Buffers belong to the caller.
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/status.hpp"

namespace hal {

/// I²C master on one adapter. 7-bit addresses.
class I2cBus {
 public:
  virtual ~I2cBus() = default;
  /// Write `tx` then read `rx` in one transaction with a repeated start (either may be empty).
  /// Backends without combined transfers (SMBus-only adapters) may emulate register reads as SMBus transfers.
  [[nodiscard]] virtual Status write_read(uint8_t address, std::span<const uint8_t> tx,
                                          std::span<uint8_t> rx) noexcept = 0;
  [[nodiscard]] Status write(uint8_t address, std::span<const uint8_t> tx) noexcept {
    return write_read(address, tx, {});
  }
  [[nodiscard]] Status read(uint8_t address, std::span<uint8_t> rx) noexcept { return write_read(address, {}, rx); }
};

/// SPI master bound to one chip select. Full duplex: tx and rx are the same length (rx may alias nothing).
class SpiBus {
 public:
  virtual ~SpiBus() = default;
  [[nodiscard]] virtual Status transfer(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept = 0;
};

/// One GPIO line. Levels are physical (true = high); active-low handling belongs to the driver.
class GpioLine {
 public:
  virtual ~GpioLine() = default;
  [[nodiscard]] virtual Status read(bool& level) noexcept = 0;
  [[nodiscard]] virtual Status write(bool level) noexcept = 0;
};

/// A classic CAN frame (8 data bytes max). `id` holds 29 bits when `extended`.
struct CanFrame {
  uint32_t id = 0;
  bool extended = true;
  bool rtr = false;
  bool error = false;  ///< an error frame from the controller (bus-off, error-passive, ...); `id` has the class bits
  uint8_t len = 0;
  uint8_t data[8] = {};
  int64_t timestamp_ns = 0;  ///< receive time (monotonic clock of the backend) when known, else 0
};

enum class CanBusState : uint8_t { kActive, kWarning, kPassive, kBusOff };

/// CAN controller. send() never blocks: a full TX queue returns kWouldBlock (the caller drops stale commands).
/// receive() waits at most timeout_ns (0 = poll) and returns kNotReady when nothing arrived.
class CanBus {
 public:
  virtual ~CanBus() = default;
  [[nodiscard]] virtual Status send(const CanFrame& frame) noexcept = 0;
  [[nodiscard]] virtual Status receive(CanFrame& frame, int64_t timeout_ns) noexcept = 0;
  [[nodiscard]] virtual CanBusState state() const noexcept = 0;
};

/// A newline-framed text stream (TCP to a DVL). Non-blocking: read_line() returns one complete line without its
/// terminator (kNotReady when no full line is buffered, kClosed/kTimeout while the backend reconnects, kBadData
/// once for a line longer than the buffer, which is dropped up to its newline). write_line() appends '\n' and
/// either queues the whole line or returns an error; it never sends part of a line.
class LineStream {
 public:
  virtual ~LineStream() = default;
  [[nodiscard]] virtual Status read_line(std::span<char> buf, std::size_t& len) noexcept = 0;
  [[nodiscard]] virtual Status write_line(std::span<const char> line) noexcept = 0;
  [[nodiscard]] virtual bool connected() const noexcept = 0;
};

}  // namespace hal
