#include "firmware/vehicle/run_vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <ostream>
#include <tuple>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"
#include "control/trajectory/trajectory.hpp"
#include "firmware/app/mag_recorder.hpp"
#include "firmware/configio/params_file.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/link/topside.hpp"
#include "firmware/loop/scheduler.hpp"
#include "firmware/loop/setpoint_source.hpp"
#include "firmware/loop/step_log.hpp"

namespace firmware {

const char* to_string(TopsideLink l) noexcept {
  return l == TopsideLink::kMavlink ? "mavlink" : "command channel";
}

namespace {
using link::Param;
struct Binding {
  Param param;
  float (*get)(const VehicleSetup&);
  void (*set)(VehicleSetup&, float);
};
float action(FailsafeAction a) {
  return static_cast<float>(static_cast<int>(a));
}
FailsafeAction action(float v) {
  return static_cast<FailsafeAction>(static_cast<int>(std::lround(v)));
}
// The kRestart parameters that stand for a configuration value (SERVOn_FUNCTION has none: table default).
constexpr Binding kBindings[] = {
    {Param::kFsGcsAct, [](const VehicleSetup& s) { return action(s.loop.failsafe.link_lost); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.link_lost = action(v); }},
    {Param::kFsGcsTimeout, [](const VehicleSetup& s) { return static_cast<float>(s.loop.failsafe.link_timeout_s); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.link_timeout_s = v; }},
    {Param::kFsGcsSurfS, [](const VehicleSetup& s) { return static_cast<float>(s.loop.failsafe.link_surface_s); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.link_surface_s = v; }},
    {Param::kFsLeakAct, [](const VehicleSetup& s) { return action(s.loop.failsafe.leak); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.leak = action(v); }},
    {Param::kFsCrashAct, [](const VehicleSetup& s) { return action(s.loop.failsafe.crash); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.crash = action(v); }},
    {Param::kFsDepthAct, [](const VehicleSetup& s) { return action(s.loop.failsafe.depth_limit); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.depth_limit = action(v); }},
    {Param::kFsDepthMax, [](const VehicleSetup& s) { return static_cast<float>(s.loop.failsafe.max_depth_m); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.max_depth_m = v; }},
    {Param::kFsRunawayAct, [](const VehicleSetup& s) { return action(s.loop.failsafe.runaway); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.runaway = action(v); }},
    {Param::kEnvDepthMax, [](const VehicleSetup& s) { return static_cast<float>(s.loop.envelope.max_depth_m); },
     [](VehicleSetup& s, float v) { s.loop.envelope.max_depth_m = v; }},
    {Param::kEnvSpeedMax, [](const VehicleSetup& s) { return static_cast<float>(s.loop.envelope.max_speed_mps); },
     [](VehicleSetup& s, float v) { s.loop.envelope.max_speed_mps = v; }},
    {Param::kBattLowVolt, [](const VehicleSetup& s) { return static_cast<float>(s.loop.failsafe.battery_low_v); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.battery_low_v = v; }},
    {Param::kBattCrtVolt, [](const VehicleSetup& s) { return static_cast<float>(s.loop.failsafe.battery_critical_v); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.battery_critical_v = v; }},
    {Param::kBattLowMah, [](const VehicleSetup& s) { return static_cast<float>(s.loop.failsafe.battery_low_mah); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.battery_low_mah = v; }},
    {Param::kBattCrtMah, [](const VehicleSetup& s) { return static_cast<float>(s.loop.failsafe.battery_critical_mah); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.battery_critical_mah = v; }},
    {Param::kBattLowTimer, [](const VehicleSetup& s) { return static_cast<float>(s.loop.failsafe.battery_low_timer_s); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.battery_low_timer_s = v; }},
    {Param::kBattFsLowAct, [](const VehicleSetup& s) { return action(s.loop.failsafe.battery_low); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.battery_low = action(v); }},
    {Param::kBattFsCrtAct, [](const VehicleSetup& s) { return action(s.loop.failsafe.battery_critical); },
     [](VehicleSetup& s, float v) { s.loop.failsafe.battery_critical = action(v); }},
};
}  // namespace

void params_from_setup(const VehicleSetup& setup, link::ParamStore& params) noexcept {
  for (const Binding& b : kBindings) params.set_base(b.param, b.get(setup));
  for (int m = 0; m < link::kMotors && static_cast<std::size_t>(m) < setup.vehicle.thrusters.size(); ++m)
    params.set_base(link::mot_direction(m), setup.vehicle.thrusters[static_cast<std::size_t>(m)].reversed ? -1 : 1);
}

void apply_params(const link::ParamStore& params, VehicleSetup& setup) noexcept {
  for (const Binding& b : kBindings) b.set(setup, params.get(b.param));
  for (int m = 0; m < link::kMotors && static_cast<std::size_t>(m) < setup.vehicle.thrusters.size(); ++m)
    setup.vehicle.thrusters[static_cast<std::size_t>(m)].reversed = params.get_int(link::mot_direction(m)) < 0;
}

void check_links(const LinkOptions& lo, bool wall_clock) {
  const bool command = lo.command_port >= 0, mav = lo.mavlink_port >= 0;
  if (command && (mav || lo.scripted_pilot))
    throw config::ConfigError("--mavlink-port with --command-port: choose one topside link");
  for (const auto& [on, port, name] : {std::tuple{command, lo.command_port, "--command-port"},
                                       std::tuple{mav, lo.mavlink_port, "--mavlink-port"}}) {
    if (!on) continue;
    if (port > 65535)
      throw config::ConfigError(std::string(name) + " = " + std::to_string(port) + ": must be in 0…65535");
    if (!wall_clock)
      throw config::ConfigError(std::string(name) + " = " + std::to_string(port) +
                                ": needs --realtime (a topside talks in wall-clock time)");
  }
}

VehicleRun run_vehicle(Board& board, VehicleSetup setup, VehicleHooks& hooks, std::ostream& out) {
  LinkOptions& lo = setup.links;
  check_links(lo, board.wall_clock());
  // The parameters: the configuration's values, then the parameters file's changes, used from here on.
  link::ParamStore params;
  params_from_setup(setup, params);
  const int params_loaded = setup.params_file.empty() ? 0 : config::load_params_file(setup.params_file, params);
  apply_params(params, setup);
  // A failsafe bound the parameters file moved must still make sense with the others.
  if (setup.loop.envelope.max_depth_m <= setup.loop.envelope.min_depth_m)
    throw config::ConfigError(setup.params_file + ": ENV_DEPTH_MAX = " +
                              std::to_string(setup.loop.envelope.max_depth_m) +
                              ": must be deeper than the envelope's min_depth_m");
  const bool command = lo.command_port >= 0, mav = lo.mavlink_port >= 0,
             pilot_modes = mav || lo.scripted_pilot;

  LoopDevices dev = board.devices();
  // The pack's capacity for the charge left and the mAh failsafes (docs/thrusters-and-power.md).
  setup.loop.battery_capacity_mah = setup.vehicle.has_battery ? setup.vehicle.battery.capacity_mah : 0.0;
  std::unique_ptr<RecordingMagnetometer> mag_recorder;
  if (!setup.record_mag.empty()) {
    if (dev.mag == nullptr)
      throw config::ConfigError(setup.record_mag_what + " = \"" + setup.record_mag +
                                "\": no magnetometer on board " + board.name());
    const double hz = std::max(setup.loop.rate_hz, setup.record_mag_rate_hz);
    mag_recorder = std::make_unique<RecordingMagnetometer>(
        *dev.mag, static_cast<std::size_t>(setup.record_mag_s * hz) + 16);
    dev.mag = mag_recorder.get();
  }
  if (const std::atomic<int64_t>* hb = hooks.heartbeat()) dev.heartbeat_ns = hb;

  const control::Allocator allocator(setup.vehicle);
  SetpointSource* mission = hooks.setpoints();

  // One flight-mode machine, driven by whichever topside link there is: a pilot starts in its initial mode,
  // the command channel in guided (its set-point messages), no link in auto (the mission; none: hold).
  ModeRules rules;
  rules.sticks = pilot_modes;
  rules.dvl_present = dev.dvl != nullptr;
  rules.mission = mission != nullptr;
  const FlightMode initial = pilot_modes ? lo.pilot.initial_mode
                             : command   ? FlightMode::kGuided
                                         : FlightMode::kAuto;
  if (const char* why = mode_refusal(initial, rules, /*xy_valid=*/true))
    throw config::ConfigError(std::string("initial flight mode ") + flight_mode_name(initial) + ": " + why);
  FlightModes modes(rules, initial);

  hal::Clock& clock = board.clock();
  link::OffsetClock link_clock(clock, 0);
  // The command channel: heartbeat (link-loss failsafe), arming, modes and set-points over UDP.
  std::unique_ptr<link::Topside> topside;
  if (command) {
    link::TopsideConfig tc;
    tc.channel.bind_address = lo.command_bind;
    tc.channel.port = static_cast<uint16_t>(lo.command_port);
    tc.envelope = setup.loop.envelope;
    topside = std::make_unique<link::Topside>(tc, link_clock, modes);
    dev.heartbeat_ns = topside->heartbeat_ns();
  }
  // A ground station: the sticks and targets make the set-points, arming and modes from the ground station.
  link::PilotInbox pilot_in;
  link::PilotOutbox pilot_out;
  std::unique_ptr<link::Pilot> pilot;
  std::unique_ptr<link::MavlinkLink> mavlink;
  if (pilot_modes) {
    link::PilotConfig pc = lo.pilot;
    pc.dvl_present = dev.dvl != nullptr;
    pc.aux_outputs = dev.aux != nullptr;
    pc.fluid_density_kgm3 = setup.vehicle.fluid_density_kgm3;
    pc.envelope = setup.loop.envelope;
    pc.guided_limits = control::limits_from_allocation(control::Model(setup.vehicle), allocator);
    pilot =
        std::make_unique<link::Pilot>(pc, pilot_in, pilot_out, allocator, setup.loop.rate_hz, modes, params);
    setup.controller.slot = pilot->wrap(std::move(setup.controller.slot));
    dev.heartbeat_ns = pilot->heartbeat_ns();
    if (mav) {
      link::MavlinkConfig mc = lo.mavlink;
      mc.port = static_cast<uint16_t>(lo.mavlink_port);
      link::MavlinkLink::ParamSaver save;
      if (!setup.params_file.empty())
        save = [path = setup.params_file, &params](std::string& why) {
          return config::save_params_file(path, params, why);
        };
      mavlink = std::make_unique<link::MavlinkLink>(mc, link_clock, pilot_in, pilot_out, params, std::move(save));
    }
  }
  // Lights and camera tilt (SERVOn_FUNCTION): the pilot's pulses, written when they change; off and centred
  // from the start. An output that is a thruster's is refused before anything runs.
  std::array<uint16_t, link::kAuxServos> aux_sent{};
  const auto drive_aux = [&](bool at_start) {
    if (!pilot || dev.aux == nullptr) return;
    for (int k = 0; k < link::kAuxServos; ++k) {
      const uint16_t us = pilot->aux_pulse_us(k);
      if (us == 0 || us == aux_sent[static_cast<std::size_t>(k)]) continue;
      const hal::Status s = dev.aux->set_pulse_us(link::kFirstAuxServo + k, us);
      if (at_start && s == hal::Status::kInvalidArgument)
        throw config::ConfigError(
            std::string(link::param_info(link::servo_function(link::kFirstAuxServo + k)).name.data()) + " = " +
            std::to_string(params.get_int(link::servo_function(link::kFirstAuxServo + k))) + ": output " +
            std::to_string(link::kFirstAuxServo + k) + " is a thruster's (hardware esc.channels)");
      if (s == hal::Status::kOk) aux_sent[static_cast<std::size_t>(k)] = us;
    }
  };
  if (pilot && dev.aux == nullptr)
    for (int s = link::kFirstAuxServo; s < link::kFirstAuxServo + link::kAuxServos; ++s)
      if (params.get_int(link::servo_function(s)) != 0)
        out << "warning: " << link::param_info(link::servo_function(s)).name.data()
            << " is set but board " << board.name() << " has no auxiliary outputs (thrusters over DroneCAN)\n";
  drive_aux(/*at_start=*/true);
  ModeSetpoints::Sources sources;
  sources.pilot = pilot ? &pilot->setpoints() : nullptr;
  sources.guided = pilot ? &pilot->setpoints() : topside ? &topside->setpoints() : nullptr;
  sources.mission = mission;
  ModeSetpoints loop_source(modes, sources);
  const auto period_ns = static_cast<int64_t>(std::llround(1e9 / setup.loop.rate_hz));
  Scheduler sched(clock, board.stopwatch(), period_ns);
  auto loop = std::make_unique<Loop>(setup.loop, dev, std::move(setup.controller.slot), allocator,
                                     loop_source, board.stopwatch());

  // Arming by time (rov-fw --arm, a scenario's arm_at_s) only when no topside owns it.
  bool arm_sent = setup.arm_at_s < 0 || topside || pilot;
  Mode last_mode = loop->mode();
  std::size_t events_printed = 0;
  hooks.starting();
  const int64_t t0 = sched.start();
  link_clock.set_origin_ns(t0);
  // A link that cannot start (port taken, ...) ends the run as any exit does: loop shut down, thrusters
  // neutral.
  const auto start_link = [&](auto& link, TopsideLink which, const std::string& bind) {
    try {
      link.start();
    } catch (const std::exception& e) {
      loop->shutdown();
      throw LinkStartError(e.what());
    }
    if (setup.print_events)
      out << to_string(which) << " on " << bind << ":" << link.port() << "\n" << std::flush;
    hooks.link_started(which, link.port());
  };
  if (topside) start_link(*topside, TopsideLink::kCommandChannel, lo.command_bind);
  if (mavlink) start_link(*mavlink, TopsideLink::kMavlink, lo.mavlink.bind_address);

  std::optional<StepLogger> flight_log;
  if (setup.flight_log != nullptr) flight_log.emplace(*setup.flight_log);
  VehicleRun run;
  run.params_loaded = params_loaded;
  double t_last_s = 0.0;
  for (uint64_t k = 0; k < setup.steps; ++k) {
    if (setup.stop != nullptr && *setup.stop != 0) {
      run.stopped_by_signal = true;
      break;
    }
    const int64_t t = sched.wait_next();
    const double t_s = static_cast<double>(t - t0) * 1e-9;
    t_last_s = t_s;
    hooks.before_step(t_s, t - t0, *loop, pilot ? &pilot_in : nullptr);
    if (!arm_sent && t_s >= setup.arm_at_s) {
      loop->request_arm();  // the loop keeps the request until calibration is done
      arm_sent = loop->mode() != Mode::kDisarmed || loop->estimator_ready();
    }
    if (topside) topside->before_step(*loop);
    if (pilot) pilot->before_step(*loop, t - t0);
    loop_source.follow_pose(loop->mode() == Mode::kDisarmed);
    sched.begin_step();
    hooks.step_begins();
    loop->step(t - t0, sched.consecutive_misses());
    hooks.step_ends();
    sched.end_step();
    if (topside) topside->after_step(*loop, t_s);
    if (pilot) pilot->after_step(*loop, t_s);
    drive_aux(/*at_start=*/false);
    hooks.after_step(t_s, *loop, pilot && !mavlink ? &pilot_out : nullptr);
    LogRecord r;
    while (loop->log().pop(r)) {
      hooks.record(r);
      if (flight_log)
        flight_log->log_step(*loop, r, static_cast<uint8_t>(modes.mode()),
                             {sched.last_step_us(), sched.last_jitter_us(), sched.consecutive_misses(),
                              sched.deadline_misses()});
    }
    if (hooks.failed(run.failure)) break;
    if (setup.print_events) {  // outside the step: allocation here is off the control path
      if (loop->mode() != last_mode) {
        last_mode = loop->mode();
        out << "mode " << to_string(last_mode) << " at t=" << t_s << " s\n";
      }
      for (; events_printed < loop->events().size(); ++events_printed) {
        const Event& e = loop->events()[events_printed];
        out << "event t=" << e.t_s << " " << to_string(e.code) << " (" << e.detail << ", " << e.value
            << ")\n";
      }
    }
  }
  loop->shutdown();
  if (flight_log) flight_log->finish(*loop, static_cast<uint8_t>(modes.mode()), t_last_s);
  // The state after the shutdown (disarmed) is what the links send last when they stop.
  if (topside) topside->after_step(*loop, t_last_s);
  if (pilot) pilot->after_step(*loop, t_last_s);
  if (mag_recorder) {
    try {
      write_mag_csv(setup.record_mag, mag_recorder->records());
      run.mag_samples_written = mag_recorder->records().size();
    } catch (const std::exception& e) {
      run.mag_error = e.what();
    }
  }
  if (topside) topside->stop();
  if (mavlink) mavlink->stop();
  run.final_flight_mode = flight_mode_name(modes.mode());
  run.mag_accepted = loop->mag_accepted();
  run.mag_rejections = loop->mag_rejections();
  run.gyro_bias = loop->gyro_bias();
  run.ins = loop->runs_inertial_filter();
  if (run.ins) {
    const control::InsState& ins = loop->ins_state();
    run.ins_dvl = ins.dvl;
    run.ins_depth = ins.depth;
    run.ins_heading = ins.heading;
    run.xy_std_m = static_cast<float>(control::InsFilter::xy_std_m(ins));
  }
  run.step_time = sched.step_time();
  run.jitter = sched.jitter();
  run.deadline_misses = sched.deadline_misses();
  run.steps = sched.steps();
  run.log_dropped = loop->log().dropped();
  for (std::size_t i = 0; i < loop->events().size(); ++i) run.events.push_back(loop->events()[i]);
  for (int i = 0; i < static_cast<int>(Task::kCount); ++i) {
    run.task_times.emplace_back(to_string(static_cast<Task>(i)), loop->task_time(static_cast<Task>(i)));
    run.task_overruns.push_back(loop->task_overruns(static_cast<Task>(i)));
  }
  return run;
}

}  // namespace firmware
