// rov-sim: host-in-the-loop runs of the firmware against the nonlinear plant.
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "firmware/app/run_program.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/link/mavlink_cli.hpp"
#include "firmware/util/cli.hpp"
#include "platform/linux/rt_setup.hpp"

#ifndef ROV_SOURCE_DIR
#define ROV_SOURCE_DIR "."
#endif

namespace cli = firmware::cli;

namespace {
int plot(const std::string& dir) {
  std::string script = "host_sim/plot_run.py";
  if (!std::filesystem::exists(script)) script = std::string(ROV_SOURCE_DIR) + "/host_sim/plot_run.py";
  return firmware::run_program({"/usr/bin/python3", script, dir});
}

// SIGINT/SIGTERM end the run at the next step as on the vehicle (thrusters neutral, outputs written, summary
// status "interrupted"); the exit status is then 128 + the signal.
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) {
  if (g_signal == 0) g_signal = sig;
}
void install_stop_handlers() {
  for (int sig : {SIGINT, SIGTERM}) {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
  }
}
}  // namespace

int main(int argc, char** argv) {
  cli::App app{"rov-sim: run the rovctl firmware host-in-the-loop against the nonlinear 6-DoF plant"};
  std::string scenario_file, vehicle, controller, out_dir;
  bool realtime = false, no_plots = false, json = false, quiet = false;
  double duration = -1.0;
  std::string devices = "ideal";
  int command_port = -1;
  firmware::link::MavlinkCli mavlink;
  std::string command_bind = "127.0.0.1";
  app.add_option("--scenario", scenario_file, "scenario TOML (host_sim/scenarios/*.toml)")->required();
  app.add_option("--vehicle", vehicle, "vehicle TOML (overrides the scenario's)");
  app.add_option("--controller", controller, "controller TOML (overrides the scenario's)");
  app.add_option("--out", out_dir, "output folder: log.csv, summary.json, PNG plots")->required();
  app.add_option("--duration", duration, "simulated seconds (overrides the scenario's)")
      ->check(cli::range(0.01, 86400.0));
  app.add_option(
      "--devices", devices,
      "device implementations: ideal (sim devices), chips (real drivers on "
      "register-level fakes), can (DroneCAN ESC driver over an in-memory CAN bus, or SocketCAN with "
      "--can-iface)");
  std::string can_iface, can_esc_iface;
  app.add_option(
      "--can-iface", can_iface,
      "with --devices can: the firmware's DroneCAN ESC driver uses this SocketCAN interface (e.g. vcan0) "
      "and the simulated ESC nodes answer on it through a second socket (docs/can.md)");
  app.add_option("--can-esc-iface", can_esc_iface,
                 "interface of the simulated ESC nodes (default: --can-iface); another interface leaves the "
                 "firmware without ESCs");
  app.add_option("--command-port", command_port,
                 "serve the topside UDP command channel on this port (0 = ephemeral; needs --realtime): "
                 "heartbeat, arm/disarm, set-points and modes come from it (docs/command-channel.md)")
      ->check(cli::range(0, 65535));
  app.add_option("--command-bind", command_bind, "command channel bind address (default 127.0.0.1)");
  firmware::link::add_mavlink_options(app, mavlink,
                                      "MAVLink v2 ground-station link on this UDP port (0 = ephemeral; needs "
                                      "--realtime): pilot modes, arming and telemetry (docs/pilot.md)");
  std::string record_mag;
  app.add_option(
      "--record-mag", record_mag,
      "write the raw magnetometer samples to this CSV (input of rov-design magcal; the scenario needs "
      "sensors.magnetometer = true)");
  std::string log_dir;
  double log_file_mib = 64.0, log_total_mib = 1024.0;
  app.add_option(
      "--log", log_dir,
      "also write the binary flight log into this folder, as rov-fw does (docs/flight-log.md; read it "
      "with rov-log)");
  app.add_option("--log-file-mb", log_file_mib,
                 "flight log: start a new file at this size (MiB, default 64)");
  app.add_option("--log-total-mb", log_total_mib,
                 "flight log: delete the oldest logs in the folder beyond this total (MiB, default 1024)");
  app.add_flag("--realtime", realtime, "pace the loop to the wall clock (same scheduler as on the vehicle)");
  // The vehicle's [hardware.rt] settings (docs/hardware.md) for a real-time run on this machine.
  platform::linux_os::RtRequest rt;
  app.add_option("--rt-priority", rt.fifo_priority,
                 "with --realtime: the loop thread SCHED_FIFO at this priority")
      ->check(cli::range(1, 99));
  app.add_option("--rt-cpu", rt.cpu, "with --realtime: pin the loop thread to this CPU")
      ->check(cli::range(0, 1023));
  bool rt_lock_memory = false;
  app.add_flag("--rt-lock-memory", rt_lock_memory,
               "with --realtime: mlockall and prefault 512 KiB of the loop thread's stack");
  app.add_flag("--no-plots", no_plots, "do not write PNG plots");
  app.add_flag("--json", json, "print summary.json to stdout instead of the table");
  app.add_flag("-q,--quiet", quiet, "print nothing but errors");
  try {
    app.parse(argc, argv);
  } catch (const cli::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    firmware::config::Scenario sc = firmware::config::load_scenario(scenario_file);
    if (!vehicle.empty()) {
      if (!std::filesystem::exists(vehicle))
        throw firmware::config::ConfigError("--vehicle " + vehicle + ": file not found");
      sc.vehicle_file = vehicle;
    }
    if (!controller.empty()) {
      if (!std::filesystem::exists(controller))
        throw firmware::config::ConfigError("--controller " + controller + ": file not found");
      sc.controller_files = {controller};
    }
    if (sc.controller_files.empty())
      throw firmware::config::ConfigError(sc.file +
                                          ": scenario.controller = <missing>: name a controller file in the "
                                          "scenario or pass --controller");
    if (rt_lock_memory) {
      rt.lock_memory = true;
      rt.prefault_stack_bytes = 512 * 1024;
    }
    const bool rt_requested = rt.fifo_priority > 0 || rt.cpu >= 0 || rt.lock_memory;
    if (!realtime && rt_requested)
      throw firmware::config::ConfigError(
          std::string(rt.fifo_priority > 0 ? "--rt-priority " + std::to_string(rt.fifo_priority)
                      : rt.cpu >= 0        ? "--rt-cpu " + std::to_string(rt.cpu)
                                           : "--rt-lock-memory") +
          ": needs --realtime (in simulated time the loop is not paced)");
    firmware::SimOptions opt;
    opt.realtime = realtime;
    opt.duration_s = duration;
    opt.devices = firmware::parse_sim_devices(devices);
    opt.record_mag = record_mag;
    if (!can_iface.empty() && opt.devices != firmware::SimDevices::kCan)
      throw firmware::config::ConfigError("--can-iface = \"" + can_iface + "\": needs --devices can");
    opt.can_ifaces = {can_iface, can_esc_iface};
    if (!log_dir.empty())
      opt.flight_log = firmware::flightlog::options_from_cli(log_dir, log_file_mib, log_total_mib);
    opt.command_port = command_port;
    opt.command_bind = command_bind;
    std::string why;
    if (!firmware::link::finish_mavlink_options(mavlink, why)) throw firmware::config::ConfigError(why);
    opt.mavlink_port = mavlink.port;
    opt.mavlink = mavlink.config;
    opt.params_file = mavlink.params_file;
    opt.on_mavlink_port = [&](uint16_t port) {
      std::cerr << "rov-sim: mavlink on " << mavlink.config.bind_address << ":" << port << std::endl;
    };
    opt.on_command_port = [&](uint16_t port) {
      // One line on stderr (stdout may be --json), flushed: scripts wait for it before talking to the
      // channel.
      std::cerr << "rov-sim: command channel on " << command_bind << ":" << port << std::endl;
    };
    const bool variants = sc.controller_files.size() > 1;
    const auto dir_of = [&](const std::string& cf) {
      return variants ? out_dir + "/" + std::filesystem::path(cf).stem().string() : out_dir;
    };
    // Every output folder is checked before anything flies.
    for (const auto& cf : sc.controller_files) firmware::prepare_output_dir(dir_of(cf), "--out");
    // On this (the loop's) thread, before any helper thread starts; the helpers go back to SCHED_OTHER, off a
    // pinned loop's CPU, themselves. As on the vehicle, a refused request is reported and the run goes on with
    // more jitter.
    if (rt_requested) {
      const std::string report = platform::linux_os::apply_rt(rt).to_string();
      if (!quiet) std::cerr << report;
    }
    install_stop_handlers();
    opt.stop = &g_signal;
    int rc = 0;
    for (const auto& cf : sc.controller_files) {
      const std::string dir = dir_of(cf);
      opt.log_csv = dir + "/log.csv";
      const firmware::SimRun run = firmware::run_scenario(sc, cf, opt);
      const std::string summary = firmware::write_outputs(run, dir);
      if (json)
        std::cout << summary << "\n";
      else if (!quiet)
        std::cout << firmware::summary_table(run) << "outputs: " << dir << "/{log.csv,summary.json}\n";
      if (!run.flight_log_files.empty() && !quiet && !json) {
        const auto& st = run.flight_log_stats;
        std::cout << "flight log: " << st.records_written << " records, " << st.records_dropped
                  << " dropped, " << st.bytes_written << " bytes, writer CPU " << st.writer_cpu_s << " s:";
        for (const auto& f : run.flight_log_files) std::cout << " " << f;
        std::cout << "\n";
      }
      if (run.status == "failed") {
        std::cerr << "rov-sim: error: " << run.failure << " (outputs up to then: " << dir << ")\n";
        return 1;
      }
      if (run.status == "interrupted") {
        std::cerr << "rov-sim: interrupted by signal " << g_signal << "; thrusters neutral, outputs: " << dir
                  << "\n";
        return 128 + g_signal;
      }
      if (!no_plots && plot(dir) != 0) {
        std::cerr << "rov-sim: plotting failed for " << dir << " (is python3-matplotlib installed?)\n";
        rc = 1;
      }
    }
    return rc;
  } catch (const firmware::config::ConfigError& e) {
    std::cerr << "rov-sim: " << e.what() << "\n";
    return 2;
  } catch (const firmware::OutputError& e) {
    std::cerr << "rov-sim: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rov-sim: error: " << e.what() << "\n";
    return 1;
  }
}
