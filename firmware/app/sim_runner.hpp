#pragma once
/// Host-in-the-loop runs: the firmware loop (the same Loop, Scheduler, estimator, controllers and allocation as on
/// the vehicle) against the nonlinear plant behind the host HAL backend.
#include <cstdint>
#include <csignal>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/estimation/ins.hpp"
#include "control/trajectory/trajectory.hpp"
#include "firmware/app/device_backends.hpp"
#include "firmware/app/metrics.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/flightlog/flight_log.hpp"
#include "firmware/link/mavlink_link.hpp"
#include "firmware/link/pilot.hpp"
#include "firmware/loop/events.hpp"
#include "firmware/loop/log_ring.hpp"
#include "firmware/loop/timing_stats.hpp"

namespace firmware {

struct SimOptions {
  bool realtime = false;  ///< pace to the wall clock through the same scheduler as on the vehicle
  double duration_s = -1.0;  ///< < 0: the scenario's
  /// The plant's vehicle file before the scenario's [truth] ("": the scenario's vehicle file, which is also
  /// the controller's model). Given, the controller flies its model of the scenario's file on another
  /// vehicle's plant (the scoreboard's identified vehicle on the file it was identified from).
  std::string plant_vehicle_file;
  SimDevices devices = SimDevices::kIdeal;  ///< device implementations behind the loop (device_backends.hpp)
  std::string record_mag;  ///< raw magnetometer samples CSV (overrides the scenario's sensors.record_mag)
  SimCanIfaces can_ifaces;  ///< --devices can over SocketCAN instead of in memory (sim_can_segment.hpp)
  /// Topside command channel (docs/command-channel.md): < 0 off (a simulated topside heartbeats instead, for
  /// link_loss faults); 0 an ephemeral port; needs realtime (the channel stamps heartbeats on the wall clock).
  int command_port = -1;
  std::string command_bind = "127.0.0.1";
  /// Called once the channel is bound, with its port (rov-sim prints it).
  std::function<void(uint16_t port)> on_command_port;
  /// MAVLink ground-station link (docs/pilot.md): < 0 off; 0 ephemeral; needs realtime. Pilot modes drive
  /// the loop; the scenario's set-points and arm_at_s are not used.
  int mavlink_port = -1;
  link::MavlinkConfig mavlink{};  ///< port is taken from mavlink_port
  std::function<void(uint16_t port)> on_mavlink_port;
  std::string params_file;  ///< --params (docs/pilot.md, "Parameters"); "" = none
  /// Tests: a scripted ground station that writes the pilot inbox each step on the loop thread (no UDP,
  /// simulated time). Enables the pilot modes like mavlink_port; it must stamp in.heartbeat_ns itself.
  std::function<void(double t_s, int64_t t_ns, link::PilotInbox& in)> pilot_script;
  link::PilotConfig pilot{};  ///< dvl_present and fluid density come from the scenario
  /// Stream every log record to this CSV while flying (rov-sim: OUT/log.csv); "": keep them in SimRun::records
  /// and let write_outputs write them.
  std::string log_csv;
  /// SimRun::records keeps at most this many records, evenly spaced, for the metrics (all of them for a
  /// mission of up to this many steps); the streamed log.csv has every one.
  uint64_t max_records_in_memory = 200000;
  /// The binary flight log (docs/flight-log.md; dir "" = none), as rov-fw writes it, plus the plant's truth and
  /// the scenario's moves. In simulated time the loop waits for a full queue instead of dropping.
  flightlog::FlightLogOptions flight_log{};
  /// Non-zero (a signal handler's flag): end the run at the next step, as rov-fw does; status "interrupted".
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct SimRun {
  /// "complete"; "interrupted" (SimOptions::stop); "failed" (the plant's state stopped being finite: `failure`
  /// says when and what). The records up to the end are kept either way.
  std::string status = "complete";
  std::string failure;
  std::string scenario, controller_type, controller_file, vehicle_file, estimator;
  /// LQR/LQI designed at start (no gains file): an experiment; the vehicle flies only gains files.
  bool gains_designed_at_start = false;
  double rate_hz = 100.0, plant_rate_hz = 1000.0, duration_s = 0.0;
  std::vector<LogRecord> records;  ///< eta_true filled from the plant; every metrics_every_nth_step-th record
  /// The scenario's set-points as moves with their time-optimal bounds (none in pilot modes, which ignore them).
  std::vector<Move> moves;
  uint64_t metrics_every_nth_step = 1;
  std::string log_file;  ///< the streamed log.csv ("" when none was streamed)
  uint64_t log_records_written = 0, log_records_dropped = 0;
  std::vector<std::string> flight_log_files;  ///< this run's flight log files (none without --log)
  flightlog::FlightLog::Stats flight_log_stats{};
  std::vector<control::Vec6> nu_true;
  std::vector<Event> events;
  TimingStats step_time, jitter;
  std::vector<std::pair<std::string, TimingStats>> task_times;
  std::vector<uint64_t> task_overruns;
  uint64_t deadline_misses = 0, steps = 0, log_dropped = 0;
  uint64_t heap_allocations_after_start = 0;
  double wall_time_s = 0.0;
  /// pilot_script runs (no MAVLink thread): the STATUSTEXTs and acks the pilot sent, in order.
  std::vector<std::string> pilot_messages;
  std::string final_flight_mode;  ///< pilot modes only
  bool realtime = false;
  uint64_t mag_accepted = 0, mag_rejections = 0;  ///< magnetometer samples fused / rejected by the estimator
  control::Vec3 gyro_bias_final = control::Vec3::Zero();
  /// Sensors mode with the inertial navigation filter: its gate counters and final horizontal 1σ.
  bool ins = false;
  control::InsSourceCounters ins_dvl{}, ins_depth{}, ins_heading{};
  double xy_std_m = 0.0;
  /// False in a summary made from a flight log (rov-log): the filter's counters and 1σ are not logged, and
  /// summary.json gives them as null rather than zeros.
  bool nav_counted = true;
  /// A vehicle with a [battery] (the plant's pack, truth, every step): terminal voltage at the first and the
  /// last step and the lowest, charge drawn.
  bool has_pack = false;
  double pack_v_first = 0.0, pack_v_last = 0.0, pack_v_min = 0.0, pack_used_mah = 0.0;
  /// [setpoints] trajectory = true: each move as planned (the step its target was taken and the limits it was
  /// planned with; on a T200 vehicle they follow the capacity at the measured voltage).
  struct PlannedMove {
    double t_s = 0.0;
    control::Vec6 target = control::Vec6::Zero();
    control::TrajectoryLimits limits{};
  };
  std::vector<PlannedMove> planned_moves;
};

/// The scenario's set-points against the vehicle's envelope (each step from the previous set-point, the first
/// from the initial pose): a ConfigError naming setpoint[i] and the reason.
void check_scenario_envelope(const config::Scenario& sc, const Envelope& e);

/// Run one scenario with one controller file. Throws config::ConfigError for bad input.
[[nodiscard]] SimRun run_scenario(const config::Scenario& sc, const std::string& controller_file,
                                  const SimOptions& opt);

/// Before flying: dir exists or is created, is a directory and is writable, and holds no summary.json of an
/// earlier run. Throws config::ConfigError naming `what` (the option) and the path.
void prepare_output_dir(const std::string& dir, const std::string& what);
/// Write log.csv and summary.json (via a temporary file and a rename) into dir. Every write is checked: a
/// failed one throws OutputError naming the path and the reason. Returns the summary JSON text.
std::string write_outputs(const SimRun& run, const std::string& dir);
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The summary JSON (dof metrics, thrusters, loop, wall time, events).
[[nodiscard]] std::string summary_json(const SimRun& run);
/// A human-readable table of the summary.
[[nodiscard]] std::string summary_table(const SimRun& run);

}  // namespace firmware
