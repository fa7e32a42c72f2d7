#pragma once
/// hal::Dvl for the Water Linked DVL A50 over a hal::LineStream (the TCP client in platform/linux). read()
/// drains the lines buffered so far (bounded per call), keeps the newest velocity and dead-reckoning reports
/// and counts the lines it had to drop. Commands go out as single JSON lines; their responses are matched by
/// name.
#include <array>
#include <cstdint>

#include "drivers/dvl_a50/a50_protocol.hpp"
#include "hal/buses.hpp"
#include "hal/clock.hpp"
#include "hal/devices.hpp"

namespace drivers {

struct DvlA50Config {
  int max_lines_per_read = 16;
  /// A velocity older than this is reported as not valid (the A50 reports at 2–15 Hz).
  int64_t stale_after_ns = 1'000'000'000;
};

struct DvlA50Counters {
  uint32_t lines = 0;
  uint32_t bad_lines = 0;
  uint32_t unknown_lines = 0;
  uint32_t velocity_reports = 0;
  uint32_t position_reports = 0;
  uint32_t responses = 0;
};

class DvlA50 final : public hal::Dvl {
 public:
  DvlA50(hal::LineStream& stream, hal::Clock& clock, const DvlA50Config& config) noexcept
      : stream_(stream), clock_(clock), config_(config) {}

  /// kOk when a new velocity or dead-reckoning report arrived since the last call, kNotReady otherwise
  /// (stream errors such as kClosed while reconnecting are returned as is). `out` keeps the latest values
  /// either way.
  [[nodiscard]] hal::Status read(hal::DvlSample& out) noexcept override;

  [[nodiscard]] hal::Status reset_dead_reckoning() noexcept;
  [[nodiscard]] hal::Status calibrate_gyro() noexcept;
  /// Result of the last response to `name` seen: kOk success, kBadData refused, kNotReady none yet.
  [[nodiscard]] hal::Status last_response(std::string_view name) const noexcept;

  [[nodiscard]] const DvlA50Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] const a50::VelocityReport& last_velocity() const noexcept { return last_velocity_; }
  [[nodiscard]] const a50::PositionLocalReport& last_position() const noexcept { return last_position_; }

 private:
  hal::LineStream& stream_;
  hal::Clock& clock_;
  DvlA50Config config_;
  std::array<char, a50::kMaxLine> line_{};
  hal::DvlSample sample_{};
  a50::VelocityReport last_velocity_{};
  a50::PositionLocalReport last_position_{};
  int64_t velocity_rx_ns_ = 0;
  DvlA50Counters counters_{};
  int8_t reset_result_ = -1;  // -1 none, 0 refused, 1 success
  int8_t calibrate_result_ = -1;
};

}  // namespace drivers
