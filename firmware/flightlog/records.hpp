#pragma once
/// The flight log's records as they are written (docs/flight-log.md): packed, little-endian, every record
/// starting with t_s (the loop's time of the step it belongs to). The schema (schema.cpp) names each field
/// with its type and unit, in this order; the reader decodes by the schema in the file's header, not by these
/// structs, so a tool reads a log written by an older or newer program.
#include <bit>
#include <cstddef>
#include <cstdint>

namespace firmware::flightlog {

static_assert(std::endian::native == std::endian::little, "the flight log is written little-endian");

/// Record type ids (one byte on the wire). Never reuse a number: add at the end.
enum class RecordType : uint8_t {
  kState = 1,  ///< per step: estimate, set-point, τ, thruster commands, mode, feedback flags
  kTiming,     ///< per step: step and task durations, release jitter, deadline misses
  kTruth,      ///< per step, rov-sim only: the simulated plant's pose and velocity
  kImu,        ///< each new IMU sample
  kDepth,      ///< each new pressure sample
  kDvl,        ///< each new DVL sample
  kMag,        ///< each new magnetometer sample
  kNav,        ///< each new navigation-source sample (truth-feedback mode)
  kBattery,    ///< each new power sample the battery monitor used, else 1 Hz (valid = 0)
  kEvent,      ///< each loop event (failsafes, arming, sensors lost/back, …)
  kMode,       ///< each change of the supervisor state or the flight mode
  kLogStats,   ///< written by the writer thread at each flush: pushed, dropped, bytes, files
  kMove,       ///< rov-sim only, at start: the scenario's commanded moves and their time-optimal bounds
  kEsc,        ///< each new ESC report (DroneCAN esc.Status) of a thruster
};

inline constexpr std::size_t kMaxRecordBytes = 192;  ///< the largest record's payload

#pragma pack(push, 1)
struct StateRecord {
  double t_s;
  float eta[6];    ///< estimate x y z (m, NED) φ θ ψ (rad)
  float nu[6];     ///< estimate u v w (m/s) p q r (rad/s), body
  float eta_d[6];  ///< set-point flown (after the envelope and failsafes)
  float nu_d[6];
  float tau[6];             ///< controller wrench X Y Z (N) K M N (N·m), body
  float cmd[8];             ///< thruster commands −1…1 as written
  uint8_t mode;             ///< firmware::Mode
  uint8_t supervisor;       ///< firmware::SupervisorState
  uint8_t saturated;        ///< allocation saturated
  uint8_t failed_mask;      ///< thrusters reported failed by their feedback (bit i = thruster i + 1)
  uint8_t thrusters_armed;  ///< the output's own armed state (feedback)
};
struct TimingRecord {
  double t_s;
  float step_us;     ///< the scheduler's step duration
  float jitter_us;   ///< release lateness of this step
  float task_us[7];  ///< firmware::Task order
  uint32_t consecutive_misses;
  uint32_t deadline_misses;  ///< since start
};
struct TruthRecord {
  double t_s;
  float eta[6];
  float nu[6];
};
struct ImuRecord {
  double t_s;
  int64_t timestamp_ns;
  float gyro_radps[3];
  float accel_mps2[3];
  float temperature_c;
  uint8_t valid;
};
struct DepthRecord {
  double t_s;
  int64_t timestamp_ns;
  float pressure_pa;
  float temperature_c;
  uint8_t valid;
};
struct DvlRecord {
  double t_s;
  int64_t timestamp_ns;
  float velocity_mps[3];
  float figure_of_merit;
  float altitude_m;
  uint8_t velocity_valid;
};
struct MagRecord {
  double t_s;
  int64_t timestamp_ns;
  float field_ut[3];
  float temperature_c;
  uint8_t valid;
};
struct NavRecord {
  double t_s;
  int64_t timestamp_ns;
  float eta[6];
  float nu[6];
  uint8_t valid;
};
/// The loop's battery monitor (firmware::BatteryState) as the step that used a new power sample left it.
struct BatteryRecord {
  double t_s;
  float voltage_v;  ///< measured pack voltage: what the output stage and the allocator use
  float current_a;
  float consumed_mah;   ///< charge drawn since start
  float remaining_pct;  ///< of the configured capacity; −1 unknown (no capacity)
  uint8_t valid;        ///< 1: a valid sample within the sensor timeout; 0: none (no monitor: every field 0)
};
struct EventRecord {
  double t_s;
  uint8_t code;  ///< firmware::EventCode (names in the header's "enum event")
  int32_t detail;
  double value;
};
struct ModeRecord {
  double t_s;
  uint8_t mode;         ///< firmware::Mode
  uint8_t supervisor;   ///< firmware::SupervisorState
  uint8_t flight_mode;  ///< firmware::FlightMode
};
struct LogStatsRecord {
  double t_s;  ///< of the last record before it
  uint64_t records_pushed;
  uint64_t records_dropped;  ///< the queue was full (the loop never waits)
  uint64_t bytes_written;    ///< this file
  uint32_t file_index;       ///< rotation part of this session, 0…
  float writer_cpu_s;        ///< the writer thread's CPU time so far
};
struct MoveRecord {
  double t_s;
  float from[6];
  float to[6];
  float bound_s;
};
/// One ESC report as the thruster output received it (hal::EscTelemetry, SI units).
struct EscRecord {
  double t_s;
  uint8_t thruster;  ///< 1…8
  uint8_t node_id;   ///< the ESC's bus address (DroneCAN node ID)
  float voltage_v;
  float current_a;
  float temperature_c;  ///< NaN when the ESC does not report it
  int32_t rpm;
  uint8_t power_rating_pct;
  uint32_t error_count;
  uint32_t reports;  ///< reports received from this ESC (wraps)
};
#pragma pack(pop)

/// The type id of each record struct.
template <class R>
struct RecordTypeOf;
#define ROV_FLIGHTLOG_RECORD(S, T)                     \
  template <>                                          \
  struct RecordTypeOf<S> {                             \
    static constexpr RecordType value = RecordType::T; \
  };
ROV_FLIGHTLOG_RECORD(StateRecord, kState)
ROV_FLIGHTLOG_RECORD(TimingRecord, kTiming)
ROV_FLIGHTLOG_RECORD(TruthRecord, kTruth)
ROV_FLIGHTLOG_RECORD(ImuRecord, kImu)
ROV_FLIGHTLOG_RECORD(DepthRecord, kDepth)
ROV_FLIGHTLOG_RECORD(DvlRecord, kDvl)
ROV_FLIGHTLOG_RECORD(MagRecord, kMag)
ROV_FLIGHTLOG_RECORD(NavRecord, kNav)
ROV_FLIGHTLOG_RECORD(BatteryRecord, kBattery)
ROV_FLIGHTLOG_RECORD(EventRecord, kEvent)
ROV_FLIGHTLOG_RECORD(ModeRecord, kMode)
ROV_FLIGHTLOG_RECORD(LogStatsRecord, kLogStats)
ROV_FLIGHTLOG_RECORD(MoveRecord, kMove)
ROV_FLIGHTLOG_RECORD(EscRecord, kEsc)
#undef ROV_FLIGHTLOG_RECORD

static_assert(sizeof(StateRecord) == 8 + 4 * 38 + 5);
static_assert(sizeof(TimingRecord) == 8 + 4 * 9 + 8);
static_assert(sizeof(EscRecord) == 8 + 2 + 4 * 4 + 1 + 4 * 2);
static_assert(sizeof(StateRecord) <= kMaxRecordBytes && sizeof(NavRecord) <= kMaxRecordBytes);

}  // namespace firmware::flightlog
