#pragma once
/// Records the raw magnetometer samples the loop reads (rov-sim `--record-mag`, scenario
/// `sensors.record_mag`, rov-fw `--record-mag`): a pass-through hal::Magnetometer that copies each valid
/// sample into a buffer reserved before the loop starts (no allocation on the loop path; samples past the
/// capacity are counted, not stored). The CSV (t_s,mx_ut,my_ut,mz_ut) is what `rov-design magcal` reads.
#include <string>
#include <vector>

#include "hal/devices.hpp"

namespace firmware {

struct MagRecord {
  int64_t timestamp_ns = 0;
  std::array<double, 3> field_ut{};
};

class RecordingMagnetometer final : public hal::Magnetometer {
 public:
  RecordingMagnetometer(hal::Magnetometer& inner, std::size_t capacity) : inner_(inner) {
    records_.reserve(capacity);
  }
  [[nodiscard]] hal::Status read(hal::MagSample& out) noexcept override;
  [[nodiscard]] const std::vector<MagRecord>& records() const noexcept { return records_; }
  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_; }

 private:
  hal::Magnetometer& inner_;
  std::vector<MagRecord> records_;
  uint64_t dropped_ = 0;
};

/// Writes the CSV; throws std::runtime_error naming the file when it cannot.
void write_mag_csv(const std::string& path, const std::vector<MagRecord>& records);

}  // namespace firmware
