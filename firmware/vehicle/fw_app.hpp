#pragma once
/// rov-fw: the on-vehicle executable. Opens the devices the [hardware] file names, reports each by name,
/// applies the real-time settings, and runs the same Loop + Scheduler as rov-sim on the Linux monotonic clock
/// in estimator mode "sensors". Thrusters are neutral on every exit path.
#include <iosfwd>
#include <string>

#include "firmware/link/mavlink_link.hpp"

namespace firmware::vehicle {

struct FwOptions {
  std::string hardware_file, vehicle_file, controller_file;
  bool check_rt = false;     ///< only the RT report and a scheduler jitter histogram, no devices
  bool json = false;         ///< --check-rt output as JSON
  bool arm = false;          ///< bench use: arm once the estimator is ready (topside arming comes later)
  double duration_s = -1.0;  ///< < 0: until SIGINT/SIGTERM
  std::string record_mag;    ///< raw magnetometer samples CSV for rov-design magcal ("" = none)
  double check_rt_s = 10.0;  ///< length of the --check-rt measurement
  double rate_hz = 100.0;
  /// Topside UDP command channel (docs/command-channel.md): < 0 off; heartbeat (link-loss failsafe),
  /// arm/disarm, set-points and modes come from it.
  int command_port = -1;
  std::string command_bind = "127.0.0.1";
  /// MAVLink ground-station link (docs/pilot.md): < 0 off; pilot modes, arming and telemetry.
  int mavlink_port = -1;
  link::MavlinkConfig mavlink{};  ///< port is taken from mavlink_port
};

/// Exit status: 0 clean stop, 1 runtime failure (no thrusters; --arm with a required device missing),
/// 2 bad input/config (ConfigError).
[[nodiscard]] int run_fw(const FwOptions& opt, std::ostream& out, std::ostream& err);

/// --check-rt: apply_rt(), then the scheduler alone at rate_hz for duration_s; returns the report text or
/// JSON.
[[nodiscard]] std::string check_rt(const std::string& hardware_file, double rate_hz, double duration_s,
                                   bool json);

}  // namespace firmware::vehicle
