#pragma once
/// The MAVLink command-line options of rov-fw and rov-sim, defined once: --mavlink-port, --mavlink-bind,
/// --mavlink-gcs, --mavlink-rate, --params (docs/pilot.md). Start-up only (the executables' main()).
#include <string>
#include <vector>

#include "firmware/configio/ipv4.hpp"
#include "firmware/link/mavlink_link.hpp"
#include "firmware/util/cli.hpp"

namespace firmware::link {

struct MavlinkCli {
  int port = -1;  ///< < 0: no MAVLink link
  MavlinkConfig config{};
  std::string gcs;
  std::vector<std::string> rates;
  std::string params_file;  ///< --params: the parameters file ("" = none)
};

/// `port_help` says what the port does for this program (e.g. that rov-sim needs --realtime).
inline void add_mavlink_options(cli::App& app, MavlinkCli& m, const std::string& port_help) {
  app.add_option("--mavlink-port", m.port, port_help)->check(cli::range(0, 65535));
  app.add_option("--mavlink-bind", m.config.bind_address, "MAVLink bind address (default 127.0.0.1)");
  app.add_option("--mavlink-gcs", m.gcs,
                 "send telemetry to this ground station (IPv4:PORT, e.g. 127.0.0.1:14550 for QGroundControl) "
                 "before it speaks");
  app.add_option("--mavlink-rate", m.rates,
                 "telemetry rate NAME=HZ (heartbeat, sys_status, attitude, local_position, scaled_pressure, "
                 "servo_output, vfr_hud, global_position, scaled_imu, system_time, named_values; 0 = off), "
                 "repeatable");
  app.add_option("--params", m.params_file,
                 "parameters file: read at start over the configuration, written when a ground station changes a "
                 "parameter (NAME VALUE lines; created on the first change; docs/pilot.md)");
}

/// After parsing: the rates and the ground-station address into m.config. False with the option and the rule
/// in `why` for bad values.
[[nodiscard]] inline bool finish_mavlink_options(MavlinkCli& m, std::string& why) {
  for (const auto& r : m.rates) {
    std::string w;
    if (!parse_rate(r, m.config.rates, w)) {
      why = "--mavlink-rate " + w;
      return false;
    }
  }
  if (!m.gcs.empty()) {
    std::string w;
    if (!config::parse_ipv4_port(m.gcs, -1, m.config.gcs_address, m.config.gcs_port, w)) {
      why = "--mavlink-gcs " + m.gcs + ": " + w;
      return false;
    }
  }
  return true;
}

}  // namespace firmware::link
