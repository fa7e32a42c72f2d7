#include "firmware/vehicle/fw_app.hpp"

#include <array>
#include <cmath>
#include <csignal>
#include <exception>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <ostream>
#include <sstream>

#include "control/allocation/allocator.hpp"
#include "control/trajectory/trajectory.hpp"
#include "drivers/esc_pwm/esc_pwm.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/app/mag_recorder.hpp"
#include "firmware/configio/hardware_config.hpp"
#include "firmware/configio/mag_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/link/topside.hpp"
#include "firmware/loop/loop.hpp"
#include "firmware/loop/scheduler.hpp"
#include "firmware/util/json.hpp"
#include "firmware/vehicle/vehicle_devices.hpp"
#include "platform/linux/linux_clock.hpp"
#include "platform/linux/rt_setup.hpp"

namespace firmware::vehicle {

namespace {

// SIGINT/SIGTERM: the first one asks the loop to stop (it then shuts down: thrusters neutral, disarmed);
// a second one chains to the handler that was installed before (EscPwm's: neutral now, then die by the
// signal), for a loop that does not come back.
volatile std::sig_atomic_t g_stop = 0;
struct sigaction g_previous[2]{};
constexpr std::array<int, 2> kStopSignals{SIGINT, SIGTERM};

extern "C" void stop_handler(int sig) {
  if (g_stop == 0) {
    g_stop = 1;
    return;
  }
  const std::size_t i = sig == SIGINT ? 0 : 1;
  if (g_previous[i].sa_handler != SIG_DFL && g_previous[i].sa_handler != SIG_IGN &&
      g_previous[i].sa_handler != nullptr) {
    g_previous[i].sa_handler(sig);
    return;
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_stop_handlers() {
  g_stop = 0;
  for (std::size_t i = 0; i < kStopSignals.size(); ++i) {
    struct sigaction sa {};
    sa.sa_handler = stop_handler;
    sigemptyset(&sa.sa_mask);
    sigaction(kStopSignals[i], &sa, &g_previous[i]);
  }
}

void restore_stop_handlers() {
  for (std::size_t i = 0; i < kStopSignals.size(); ++i) sigaction(kStopSignals[i], &g_previous[i], nullptr);
}

std::string rt_json(const platform::linux_os::RtReport& r) {
  std::vector<std::string> items;
  for (const auto& it : r.items)
    items.push_back(
        json::Object().str("what", it.what).boolean("granted", it.granted).str("detail", it.detail).str());
  return json::array(items);
}

/// Release lateness buckets (µs upper edges); the last bucket is everything above.
constexpr std::array<double, 10> kEdgesUs{5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000};

}  // namespace

std::string check_rt(const std::string& hardware_file, double rate_hz, double duration_s, bool as_json) {
  const config::HardwareConfig hw = config::load_hardware_config(hardware_file);
  const platform::linux_os::RtReport rt = platform::linux_os::apply_rt(hw.rt);
  platform::linux_os::LinuxClock clock;
  const auto period_ns = static_cast<int64_t>(std::llround(1e9 / rate_hz));
  Scheduler sched(clock, clock, period_ns);
  const auto steps = static_cast<uint64_t>(std::llround(duration_s * rate_hz));
  std::array<uint64_t, kEdgesUs.size() + 1> hist{};
  sched.start();
  for (uint64_t k = 0; k < steps; ++k) {
    const int64_t release = sched.wait_next();
    const double late_us = static_cast<double>(clock.now_ns() - release) * 1e-3;
    std::size_t b = 0;
    while (b < kEdgesUs.size() && late_us >= kEdgesUs[b]) ++b;
    ++hist[b];
    sched.begin_step();
    sched.end_step();
  }
  const TimingStats& j = sched.jitter();
  if (as_json) {
    std::vector<std::string> h;
    for (std::size_t b = 0; b < hist.size(); ++b)
      h.push_back(json::Object()
                      .raw("below_us", b < kEdgesUs.size() ? json::number(kEdgesUs[b]) : "null")
                      .num("count", static_cast<double>(hist[b]))
                      .str());
    return json::Object()
               .str("hardware_file", hardware_file)
               .raw("rt", rt_json(rt))
               .num("rate_hz", rate_hz)
               .num("duration_s", duration_s)
               .num("steps", static_cast<double>(sched.steps()))
               .num("deadline_misses", static_cast<double>(sched.deadline_misses()))
               .raw("jitter_us", json::Object()
                                     .num("min", j.min_us())
                                     .num("median", j.quantile_us(0.5))
                                     .num("p99", j.quantile_us(0.99))
                                     .num("p999", j.quantile_us(0.999))
                                     .num("max", j.max_us())
                                     .num("mean", j.mean_us())
                                     .str())
               .raw("histogram", json::array(h))
               .str() +
           "\n";
  }
  std::ostringstream o;
  o << "real-time settings (" << hardware_file << "):\n" << rt.to_string();
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "scheduler alone at %.0f Hz for %.1f s: %llu steps, %llu deadline misses\n"
                "release jitter us: min %.1f median %.1f p99 %.1f p99.9 %.1f max %.1f\n",
                rate_hz, duration_s, static_cast<unsigned long long>(sched.steps()),
                static_cast<unsigned long long>(sched.deadline_misses()), j.min_us(), j.quantile_us(0.5),
                j.quantile_us(0.99), j.quantile_us(0.999), j.max_us());
  o << buf;
  const uint64_t total = steps > 0 ? steps : 1;
  for (std::size_t b = 0; b < hist.size(); ++b) {
    if (b < kEdgesUs.size())
      std::snprintf(buf, sizeof buf, "  < %6.0f us ", kEdgesUs[b]);
    else
      std::snprintf(buf, sizeof buf, "  >=%6.0f us ", kEdgesUs.back());
    o << buf;
    const auto bar =
        static_cast<int>(std::lround(50.0 * static_cast<double>(hist[b]) / static_cast<double>(total)));
    std::snprintf(buf, sizeof buf, "%8llu %-50s\n", static_cast<unsigned long long>(hist[b]),
                  std::string(static_cast<std::size_t>(bar), '#').c_str());
    o << buf;
  }
  return o.str();
}

int run_fw(const FwOptions& opt, std::ostream& out, std::ostream& err) {
  config::HardwareConfig hw;
  control::VehicleParams vehicle;
  BuiltController ctl;
  control::MagFusionParams mag_fusion;
  try {
    if (opt.mavlink_port > 65535)
      throw config::ConfigError("--mavlink-port = " + std::to_string(opt.mavlink_port) + ": must be in 0…65535");
    if (opt.command_port > 65535)
      throw config::ConfigError("--command-port = " + std::to_string(opt.command_port) + ": must be in 0…65535");
    if (!(opt.rate_hz >= 1.0 && opt.rate_hz <= 2000.0))
      throw config::ConfigError("--rate-hz = " + std::to_string(opt.rate_hz) + ": must be in 1…2000");
    if (opt.check_rt) {
      if (!(opt.check_rt_s > 0.0 && opt.check_rt_s <= 3600.0))
        throw config::ConfigError("--check-rt-seconds = " + std::to_string(opt.check_rt_s) +
                                  ": must be in (0, 3600]");
      out << check_rt(opt.hardware_file, opt.rate_hz, opt.check_rt_s, opt.json);
      return 0;
    }
    if (opt.vehicle_file.empty())
      throw config::ConfigError("--vehicle = <missing>: required unless --check-rt");
    if (opt.controller_file.empty())
      throw config::ConfigError("--controller = <missing>: required unless --check-rt");
    hw = config::load_hardware_config(opt.hardware_file);
    vehicle = config::load_vehicle(opt.vehicle_file);
    ctl = make_controller(opt.controller_file, vehicle, opt.vehicle_file);
    mag_fusion = config::load_vehicle_magnetometer(opt.vehicle_file).fusion;  // calibration, declination, gains
  } catch (const config::ConfigError& e) {
    err << "rov-fw: " << e.what() << "\n";
    return 2;
  }

  out << "rov-fw: hardware " << (hw.name.empty() ? hw.file : hw.name) << ", thrusters over "
      << config::to_string(hw.backend) << ", controller " << ctl.type << ", " << opt.rate_hz << " Hz\n";
  out << "real-time settings:\n" << platform::linux_os::apply_rt(hw.rt).to_string();

  platform::linux_os::LinuxClock clock;
  VehicleDevices devices(hw, clock);
  std::string missing_required;
  for (const DeviceReport& d : devices.open()) {
    if (d.ok) {
      out << "device " << d.name << ": ok: " << d.detail << "\n";
    } else if (d.required) {
      err << "rov-fw: device " << d.name << ": MISSING (required): " << d.detail << "\n";
      missing_required += (missing_required.empty() ? "" : ", ") + d.name;
    } else {
      err << "rov-fw: warning: device " << d.name << ": missing (optional): " << d.detail << "\n";
    }
  }
  if (devices.thrusters() == nullptr) {
    err << "rov-fw: cannot run without thrusters\n";
    return 1;
  }
  drivers::install_neutral_on_signal(devices.thrusters());
  if (!missing_required.empty() && opt.arm) {
    err << "rov-fw: arming refused: required device(s) missing: " << missing_required << "\n";
    drivers::install_neutral_on_signal(nullptr);
    return 1;
  }
  if (!missing_required.empty())
    err << "rov-fw: running disarmed: required device(s) missing: " << missing_required << "\n";

  const control::Allocator allocator(vehicle);
  TimelineSetpoints setpoints;  // none: hold the pose at arming, unless a topside sends set-points
  LoopConfig cfg;
  cfg.rate_hz = opt.rate_hz;
  cfg.estimator = EstimatorMode::kSensors;
  cfg.fluid_density_kgm3 = vehicle.fluid_density_kgm3;
  cfg.estimator_params.mag = mag_fusion;
  LoopDevices dev = devices.loop_devices();
  // --record-mag: raw samples for rov-design magcal, buffered (no allocation in the loop), written at the end.
  std::unique_ptr<RecordingMagnetometer> mag_recorder;
  if (!opt.record_mag.empty()) {
    if (dev.mag == nullptr) {
      err << "rov-fw: --record-mag = " << opt.record_mag << ": no magnetometer opened ([hardware.magnetometer])\n";
      drivers::install_neutral_on_signal(nullptr);
      return 2;
    }
    const double secs = opt.duration_s > 0 ? opt.duration_s : 600.0;  // until a signal: the first 10 min
    mag_recorder = std::make_unique<RecordingMagnetometer>(*dev.mag, static_cast<std::size_t>(secs * opt.rate_hz) + 16);
    dev.mag = mag_recorder.get();
  }
  // The topside: heartbeat (link-loss failsafe), arming and set-points over UDP.
  link::OffsetClock link_clock(clock, 0);
  std::unique_ptr<link::Topside> topside;
  if (opt.command_port >= 0) {
    link::TopsideConfig tc;
    tc.channel.bind_address = opt.command_bind;
    tc.channel.port = static_cast<uint16_t>(opt.command_port);
    topside = std::make_unique<link::Topside>(tc, link_clock, &setpoints);
    dev.heartbeat_ns = topside->heartbeat_ns();
  }
  // A ground station over MAVLink: pilot modes make the set-points, arming from the ground station.
  link::PilotInbox pilot_in;
  link::PilotOutbox pilot_out;
  std::unique_ptr<link::Pilot> pilot;
  std::unique_ptr<link::MavlinkLink> mavlink;
  if (opt.mavlink_port >= 0) {
    if (topside) {
      err << "rov-fw: --mavlink-port with --command-port: choose one topside link\n";
      drivers::install_neutral_on_signal(nullptr);
      return 2;
    }
    link::PilotConfig pc;
    pc.dvl_present = dev.dvl != nullptr;
    pc.fluid_density_kgm3 = vehicle.fluid_density_kgm3;
    pc.guided_limits = control::limits_from_allocation(control::Model(vehicle), allocator);
    pilot = std::make_unique<link::Pilot>(pc, pilot_in, pilot_out, allocator, opt.rate_hz);
    ctl.slot = pilot->wrap(std::move(ctl.slot));
    dev.heartbeat_ns = pilot->heartbeat_ns();
    link::MavlinkConfig mc = opt.mavlink;
    mc.port = static_cast<uint16_t>(opt.mavlink_port);
    mavlink = std::make_unique<link::MavlinkLink>(mc, link_clock, pilot_in, pilot_out);
  }
  const auto period_ns = static_cast<int64_t>(std::llround(1e9 / opt.rate_hz));
  Scheduler sched(clock, clock, period_ns);
  SetpointSource& source = topside ? topside->setpoints() : static_cast<SetpointSource&>(setpoints);
  SetpointSource& loop_source = pilot ? pilot->setpoints() : source;
  auto loop = std::make_unique<Loop>(cfg, dev, std::move(ctl.slot), allocator, loop_source, clock);

  install_stop_handlers();
  const uint64_t steps =
      opt.duration_s > 0 ? static_cast<uint64_t>(std::llround(opt.duration_s * opt.rate_hz)) : UINT64_MAX;
  bool arm_pending = opt.arm && missing_required.empty();
  Mode last_mode = loop->mode();
  std::size_t events_printed = 0;
  sched.start();
  const int64_t t0 = clock.now_ns();
  // Starts the topside link's thread (command channel or MAVLink, never both); if that fails (port taken, ...)
  // the loop is shut down with the thrusters neutral, as on a normal exit.
  const auto start_link = [&](auto& link, const char* what, const std::string& bind) {
    link_clock.set_origin_ns(t0);
    try {
      link.start();
    } catch (const std::exception& e) {
      err << "rov-fw: " << e.what() << "\n";
      loop->shutdown();
      restore_stop_handlers();
      drivers::install_neutral_on_signal(nullptr);
      return false;
    }
    out << what << " on " << bind << ":" << link.port() << "\n";
    return true;
  };
  if (topside && !start_link(*topside, "command channel", opt.command_bind)) return 1;
  if (mavlink && !start_link(*mavlink, "mavlink", opt.mavlink.bind_address)) return 1;
  for (uint64_t k = 0; k < steps && g_stop == 0; ++k) {
    const int64_t t = sched.wait_next();
    if (arm_pending && loop->estimator_ready()) {
      loop->request_arm();
      arm_pending = false;
    }
    if (topside) topside->before_step(*loop);
    if (pilot) pilot->before_step(*loop, t - t0);
    sched.begin_step();
    loop->step(t - t0, sched.consecutive_misses());
    sched.end_step();
    if (topside) topside->after_step(*loop, static_cast<double>(t - t0) * 1e-9);
    if (pilot) pilot->after_step(*loop, static_cast<double>(t - t0) * 1e-9);
    LogRecord r;
    while (loop->log().pop(r)) {
    }
    // Outside the step: report mode changes and events (allocation here is off the control path).
    if (loop->mode() != last_mode) {
      last_mode = loop->mode();
      out << "mode " << to_string(last_mode) << " at t=" << static_cast<double>(t - t0) * 1e-9 << " s\n";
    }
    for (; events_printed < loop->events().size(); ++events_printed) {
      const Event& e = loop->events()[events_printed];
      out << "event t=" << e.t_s << " " << to_string(e.code) << " (" << e.detail << ", " << e.value << ")\n";
    }
  }
  loop->shutdown();
  if (mag_recorder) {
    try {
      write_mag_csv(opt.record_mag, mag_recorder->records());
      out << "magnetometer: " << mag_recorder->records().size() << " raw samples written to " << opt.record_mag << "\n";
    } catch (const std::exception& e) {
      err << "rov-fw: --record-mag: " << e.what() << "\n";
    }
  }
  if (topside) topside->stop();
  if (mavlink) mavlink->stop();
  restore_stop_handlers();
  drivers::install_neutral_on_signal(nullptr);
  char buf[200];
  std::snprintf(
      buf, sizeof buf,
      "rov-fw: stopped%s after %llu steps: thrusters neutral; step us median %.2f p99 %.2f max %.2f; "
      "deadline misses %llu\n",
      g_stop != 0 ? " by signal" : "", static_cast<unsigned long long>(sched.steps()),
      sched.step_time().quantile_us(0.5), sched.step_time().quantile_us(0.99), sched.step_time().max_us(),
      static_cast<unsigned long long>(sched.deadline_misses()));
  out << buf;
  return 0;
}

}  // namespace firmware::vehicle
