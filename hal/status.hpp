#pragma once
/// Status values returned by every HAL call. No exceptions cross the HAL.
#include <cstdint>

namespace hal {

enum class Status : uint8_t {
  kOk = 0,
  kTimeout,      ///< the operation did not complete within its timeout
  kNack,         ///< I²C: the device did not acknowledge
  kBusError,     ///< the bus reported an error (arbitration loss, bus-off, EIO)
  kNotReady,     ///< no new data / conversion not finished; not an error
  kBadData,      ///< data arrived but failed a check (CRC, range, identity)
  kInvalidArgument,
  kNotSupported, ///< the backend cannot do this (e.g. I²C_RDWR on an SMBus-only adapter)
  kNoDevice,     ///< the device or interface does not exist
  kWouldBlock,   ///< a non-blocking queue is full (CAN TX): the caller drops or retries later
  kClosed,       ///< connection closed by the peer
};

[[nodiscard]] constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kTimeout: return "timeout";
    case Status::kNack: return "nack";
    case Status::kBusError: return "bus error";
    case Status::kNotReady: return "not ready";
    case Status::kBadData: return "bad data";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kNotSupported: return "not supported";
    case Status::kNoDevice: return "no device";
    case Status::kWouldBlock: return "would block";
    case Status::kClosed: return "closed";
  }
  return "unknown";
}

}  // namespace hal
