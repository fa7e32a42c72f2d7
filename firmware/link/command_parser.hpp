#pragma once
/// Topside command channel: strict parser of one datagram (one newline-terminated JSON object, at most
/// kMaxDatagramBytes) into a plain Command. Pure, bounded and allocation-free: a hand-written tokenizer walks
/// the bytes once, numbers go through std::from_chars. Schema and reasons: docs/command-channel.md.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "firmware/loop/flight_mode.hpp"

namespace firmware::link {

inline constexpr std::size_t kMaxDatagramBytes = 1024;

enum class CommandType : uint8_t { kHeartbeat, kArm, kDisarm, kSetpoint, kMode };

/// Why a datagram was rejected. kCount is the number of reasons (array size), not a reason.
enum class RejectReason : uint8_t {
  kNone = 0,
  kOversized,        ///< more than kMaxDatagramBytes
  kSyntax,           ///< not JSON (bad token, unterminated string, empty datagram, ...)
  kNotObject,        ///< the top-level value is not an object
  kTrailingGarbage,  ///< bytes after the object other than whitespace / one newline
  kNesting,          ///< an object or array where the schema has none
  kDuplicateKey,
  kUnknownType,   ///< `type` is not one of the message types
  kUnknownField,  ///< a key the message type does not have
  kMissingField,
  kWrongType,    ///< e.g. a string where a number is expected, a fraction as `seq`
  kWrongLength,  ///< an array with other than 6 elements
  kNonFinite,    ///< NaN / Infinity literals or a number that overflows a double (1e999)
  kBadValue,     ///< a value outside its set (unknown mode, negative or huge seq)
  kEnvelope,     ///< a set-point outside the vehicle's envelope (the channel's check, not the parser's)
  kCount
};

[[nodiscard]] const char* reason_name(RejectReason r) noexcept;
[[nodiscard]] const char* type_name(CommandType t) noexcept;

struct Command {
  CommandType type = CommandType::kHeartbeat;
  bool has_seq = false;
  int64_t seq = 0;
  std::array<double, 6> eta_d{};  ///< setpoint: [x y z φ θ ψ] (m, rad), NED
  bool has_nu_d = false;
  std::array<double, 6> nu_d{};           ///< setpoint: [u v w p q r] (m/s, rad/s), body; zero when absent
  FlightMode mode = FlightMode::kGuided;  ///< mode: a name of kFlightModes (flight_mode.hpp)
};

struct ParseResult {
  RejectReason reason = RejectReason::kNone;
  /// The field the reason refers to ("" when none). Points to a literal or to the parser's own buffer (an
  /// unknown key, truncated to 32 bytes): valid until the next parse().
  const char* field = "";
  [[nodiscard]] bool ok() const noexcept { return reason == RejectReason::kNone; }
};

/// Parses datagrams and counts the outcomes. Not thread-safe: one parser per receiving thread.
class CommandParser {
 public:
  /// `out` is written only on success.
  ParseResult parse(std::string_view datagram, Command& out) noexcept;

  [[nodiscard]] uint64_t accepted() const noexcept { return accepted_; }
  [[nodiscard]] uint64_t rejected(RejectReason r) const noexcept {
    return rejected_[static_cast<std::size_t>(r)];
  }
  [[nodiscard]] uint64_t rejected_total() const noexcept;

 private:
  ParseResult parse_impl(std::string_view datagram, Command& out) noexcept;
  uint64_t accepted_ = 0;
  std::array<uint64_t, static_cast<std::size_t>(RejectReason::kCount)> rejected_{};
  char unknown_key_[33]{};
};

}  // namespace firmware::link
