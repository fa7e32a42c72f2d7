#pragma once
/// The loop's side of the flight log: after each step, the step's state, timing, new sensor samples, events
/// and mode changes as records into the writer's queue (firmware/flightlog). noexcept and allocation-free
/// (this TU is in the no-allocation symbol check); a full queue drops records, the writer counts them.
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/flightlog/record_queue.hpp"
#include "firmware/loop/log_ring.hpp"
#include "hal/devices.hpp"

namespace firmware {

class Loop;

/// The scheduler's figures of the step just run.
struct StepTiming {
  double step_us = 0.0, jitter_us = 0.0;
  uint32_t consecutive_misses = 0;
  uint64_t deadline_misses = 0;
};

class StepLogger {
 public:
  explicit StepLogger(flightlog::RecordQueue& q) noexcept : q_(q) {}
  /// One step's records (r: the step's loop record); flight_mode: firmware::FlightMode. Asks the writer to
  /// sync when the vehicle has just disarmed.
  void log_step(const Loop& loop, const LogRecord& r, uint8_t flight_mode, const StepTiming& timing) noexcept;
  /// After Loop::shutdown: its events and mode, then a sync.
  void finish(const Loop& loop, uint8_t flight_mode, double t_s) noexcept;

 private:
  void events_and_mode(const Loop& loop, uint8_t flight_mode, double t_s) noexcept;

  flightlog::RecordQueue& q_;
  std::size_t events_logged_ = 0;
  bool have_mode_ = false;
  uint8_t mode_ = 0, supervisor_ = 0, flight_mode_ = 0;
  int64_t dvl_ts_ = -1, mag_ts_ = -1, nav_ts_ = -1;
  double next_battery_s_ = 0.0;
  int64_t battery_ns_ = -1;  ///< the power sample of the last battery record
  struct EscSeen {
    bool logged = false;
    uint32_t reports = 0;
  };
  std::array<EscSeen, hal::kThrusterCount> esc_reports_{};  ///< the last ESC report logged per thruster
};

}  // namespace firmware
