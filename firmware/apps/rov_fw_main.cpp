// rov-fw: the on-vehicle firmware executable (devices from a [hardware] file, Loop + Scheduler on the Linux
// clock).
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "firmware/link/mavlink_cli.hpp"
#include "firmware/link/params.hpp"
#include "firmware/util/cli.hpp"
#include "firmware/vehicle/fw_app.hpp"

namespace cli = firmware::cli;

int main(int argc, char** argv) {
  cli::App app{
      "rov-fw: run the rovctl firmware on the vehicle's hardware (thrusters neutral on every exit path)"};
  firmware::vehicle::FwOptions opt;
  app.add_option("--config", opt.hardware_file,
                 "hardware TOML ([hardware]: firmware/config/hardware_*.toml); required unless --list-params");
  bool list_params = false;
  app.add_flag("--list-params", list_params,
               "print the MAVLink parameters (name, type, range, default, when a change applies, meaning) and exit");
  app.add_option("--vehicle", opt.vehicle_file, "vehicle TOML (required unless --check-rt)");
  app.add_option("--controller", opt.controller_file, "controller TOML (required unless --check-rt)");
  app.add_flag(
      "--check-rt", opt.check_rt,
      "apply the [hardware.rt] settings, print what was granted and a jitter histogram of the scheduler "
      "alone (no devices)");
  app.add_option("--check-rt-seconds", opt.check_rt_s, "length of the --check-rt measurement (default 10 s)");
  app.add_flag("--json", opt.json, "--check-rt: print JSON");
  app.add_flag("--check-config", opt.check_config,
               "load and check the hardware, vehicle, controller (with its gains) and parameters files as a start "
               "would, print a summary and exit (0 ok, 2 with the file, key and value): no device is opened, "
               "nothing is connected to");
  app.add_option("--record-mag", opt.record_mag,
                 "write the raw magnetometer samples to this CSV at exit (rov-design magcal input; first 10 min "
                 "without --duration)");
  app.add_option("--log", opt.log_dir,
                 "write the flight log into this folder (binary, docs/flight-log.md; read it with rov-log)");
  app.add_option("--log-file-mb", opt.log_file_mib, "flight log: start a new file at this size (MiB, default 64)");
  app.add_option("--log-total-mb", opt.log_total_mib,
                 "flight log: delete the oldest logs in the folder beyond this total (MiB, default 1024)");
  app.add_flag("--arm", opt.arm, "bench use: arm once the estimator is calibrated (disarms on exit)");
  app.add_option("--duration", opt.duration_s, "stop after this many seconds (default: until SIGINT/SIGTERM)")
      ->check(cli::range(0.001, 1e9));
  app.add_option("--rate-hz", opt.rate_hz, "control rate (default 100 Hz)");
  app.add_option("--command-port", opt.command_port,
                 "serve the topside UDP command channel on this port (heartbeat/arm/disarm/setpoint/mode, "
                 "docs/command-channel.md; default off)");
  app.add_option("--command-bind", opt.command_bind, "command channel bind address (default 127.0.0.1)");
  firmware::link::MavlinkCli mavlink;
  firmware::link::add_mavlink_options(
      app, mavlink,
      "MAVLink v2 ground-station link on this UDP port (pilot modes, arming, telemetry; docs/pilot.md; default off)");
  try {
    app.parse(argc, argv);
  } catch (const cli::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  std::string why;
  if (!firmware::link::finish_mavlink_options(mavlink, why)) {
    std::cerr << "rov-fw: " << why << "\n";
    return 2;
  }
  if (list_params) {
    firmware::link::print_param_table(std::cout);
    return 0;
  }
  if (opt.hardware_file.empty()) {
    std::cerr << "rov-fw: --config = <missing>: required (the hardware file)\n";
    return 2;
  }
  opt.mavlink_port = mavlink.port;
  opt.mavlink = mavlink.config;
  opt.params_file = mavlink.params_file;
  try {
    return firmware::vehicle::run_fw(opt, std::cout, std::cerr);
  } catch (const std::exception& e) {
    // Device and loop objects are destroyed during unwinding: the ESC drivers' destructors send neutral.
    std::cerr << "rov-fw: error: " << e.what() << "\n";
    return 1;
  }
}
