#pragma once
/// Water Linked DVL A50 JSON protocol json_v3 (Water Linked "DVL protocol" documentation, "JSON protocol over
/// TCP", port 16171): one JSON object per line, `type` = "velocity" (velocity-and-transducer report),
/// "position_local" (dead-reckoning report) or "response" (answer to a command). Unknown fields are skipped;
/// a line that is not a well-formed object, or whose known fields have the wrong type or non-finite values,
/// is rejected as a whole (kBadData) so a corrupted line never reaches the estimator.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hal/status.hpp"

namespace drivers::a50 {

inline constexpr uint16_t kTcpPort = 16171;
inline constexpr std::size_t kMaxLine = 4096;

enum class ReportType : uint8_t { kUnknown, kVelocity, kPositionLocal, kResponse };

/// "velocity" report: body (DVL frame) velocity m/s, figure of merit m/s, 3×3 covariance, altitude m,
/// velocity_valid, status (0 normal, 1 high temperature), time_of_validity / time_of_transmission µs (Unix).
struct VelocityReport {
  double time_ms = 0.0;  ///< "time": ms since the previous report
  std::array<double, 3> velocity_mps{};
  double fom_mps = 0.0;
  std::array<double, 9> covariance{};  ///< row major
  double altitude_m = -1.0;
  bool velocity_valid = false;
  int32_t status = 0;
  int64_t time_of_validity_us = 0;
  int64_t time_of_transmission_us = 0;
};

/// "position_local" report: dead reckoning since the last reset; x/y/z m, std m, roll/pitch/yaw degrees.
struct PositionLocalReport {
  double ts_s = 0.0;
  std::array<double, 3> position_m{};
  double std_m = 0.0;
  std::array<double, 3> attitude_deg{};  ///< roll, pitch, yaw
  int32_t status = 0;
};

/// "response": answer to a command.
struct Response {
  std::array<char, 32> response_to{};  ///< NUL-terminated, truncated
  bool success = false;
};

struct Report {
  ReportType type = ReportType::kUnknown;
  std::array<char, 16> format{};  ///< e.g. "json_v3.1"
  VelocityReport velocity;
  PositionLocalReport position;
  Response response;
};

/// Parses one line (without its newline). kOk with `out.type` set (kUnknown for a valid object of another
/// type), kBadData for anything malformed. Never allocates; nesting deeper than 16 levels is rejected.
[[nodiscard]] hal::Status parse_line(std::string_view line, Report& out) noexcept;

/// Command lines (json_v3 "Commands"): {"command":"reset_dead_reckoning"} and {"command":"calibrate_gyro"}.
inline constexpr std::string_view kResetDeadReckoning = R"({"command":"reset_dead_reckoning"})";
inline constexpr std::string_view kCalibrateGyro = R"({"command":"calibrate_gyro"})";

}  // namespace drivers::a50
