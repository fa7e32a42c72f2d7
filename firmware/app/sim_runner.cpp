#include "firmware/app/sim_runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "control/allocation/allocator.hpp"
#include "control/trajectory/trajectory.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/app/mag_recorder.hpp"
#include "firmware/app/metrics.hpp"
#include "firmware/configio/mag_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/link/topside.hpp"
#include "firmware/loop/loop.hpp"
#include "firmware/loop/scheduler.hpp"
#include "firmware/loop/trajectory_setpoints.hpp"
#include "firmware/util/alloc_counter.hpp"
#include "firmware/util/json.hpp"
#include "host_sim/sim_devices.hpp"
#include "host_sim/world.hpp"
#include "platform/linux/linux_clock.hpp"

namespace firmware {

namespace {

void apply_fault(const config::FaultEvent& f, host_sim::World& w, const control::VehicleParams& truth, bool& link_up) {
  host_sim::Faults& x = w.faults();
  if (f.kind == "link_loss") link_up = !f.active;
  const uint8_t bit = f.thruster >= 1 ? static_cast<uint8_t>(1u << (f.thruster - 1)) : 0;
  if (f.kind == "leak") x.leak = f.active;
  else if (f.kind == "imu_dropout") x.imu_dropout = f.active;
  else if (f.kind == "depth_dropout") x.depth_dropout = f.active;
  else if (f.kind == "dvl_dropout") x.dvl_dropout = f.active;
  else if (f.kind == "nav_dropout") x.nav_dropout = f.active;
  else if (f.kind == "imu_nan") x.imu_nan = f.active;
  else if (f.kind == "depth_nan") x.depth_nan = f.active;
  else if (f.kind == "imu_stuck") x.imu_stuck = f.active;
  else if (f.kind == "depth_stuck") x.depth_stuck = f.active;
  else if (f.kind == "mag_dropout") x.mag_dropout = f.active;
  else if (f.kind == "mag_disturbance_ned_ut" || f.kind == "gyro_bias_radps") {
    double* v = f.kind == "gyro_bias_radps" ? x.gyro_bias_offset_radps : x.mag_disturbance_ned_ut;
    for (int i = 0; i < 3; ++i) v[i] = f.active ? f.value[static_cast<std::size_t>(i)] : 0.0;
  }
  else if (f.kind == "thruster_dead") x.thruster_dead_mask = f.active ? (x.thruster_dead_mask | bit) : (x.thruster_dead_mask & ~bit);
  else if (f.kind == "thruster_stuck") x.thruster_stuck_mask = f.active ? (x.thruster_stuck_mask | bit) : (x.thruster_stuck_mask & ~bit);
  else if (f.kind == "buoyancy_n") {
    control::VehicleParams p = truth;
    p.buoyancy_n = f.value[0];
    w.plant().set_truth(p);
  } else if (f.kind == "current_ned_mps") {
    w.environment().set_constant_current(control::Vec3(f.value[0], f.value[1], f.value[2]));
  }
}

}  // namespace

SimRun run_scenario(const config::Scenario& sc, const std::string& controller_file, const SimOptions& opt) {
  const control::VehicleParams vehicle = config::load_vehicle(sc.vehicle_file);
  const control::VehicleParams truth = config::apply_truth(vehicle, sc.truth);
  config::validate_vehicle(truth, sc.file + " [truth]");

  host_sim::World world(truth, sc.environment, 1.0 / sc.plant_rate_hz);
  world.plant().set_state(sc.eta0, sc.nu0);
  world.plant().set_hull_height(sc.truth.free_surface_hull_m);
  host_sim::SimImu imu(world, sc.imu_noise, sc.seed * 31 + 2);
  host_sim::SimDepth depth(world, sc.depth_noise, sc.seed * 31 + 3);
  host_sim::SimDvl dvl(world, sc.dvl_noise, sc.seed * 31 + 4);
  host_sim::SimLeak leak(world);
  host_sim::SimNavigation nav(world);
  host_sim::SimThrusters thrusters(world);
  host_sim::SimMagnetometer mag(world, sc.mag_field, sc.seed * 31 + 6);

  BuiltController ctl = make_controller(controller_file, vehicle, sc.vehicle_file);
  const control::Allocator allocator(vehicle);
  TimelineSetpoints setpoints;
  for (const auto& s : sc.setpoints) (void)setpoints.add(s.t_s, s.sp);
  // [setpoints] trajectory = true: each step becomes a trajectory within the allocation's capacity.
  std::unique_ptr<TrajectorySetpoints> trajectory;
  if (sc.trajectory)
    trajectory = std::make_unique<TrajectorySetpoints>(
        setpoints, control::limits_from_allocation(control::Model(vehicle), allocator, sc.trajectory_margin,
                                                   sc.trajectory_jerk_time_s));
  SetpointSource& scenario_setpoints = trajectory ? static_cast<SetpointSource&>(*trajectory) : setpoints;

  LoopConfig cfg;
  cfg.rate_hz = sc.rate_hz;
  cfg.estimator = sc.estimator == "sensors" ? EstimatorMode::kSensors : EstimatorMode::kTruth;
  cfg.fluid_density_kgm3 = vehicle.fluid_density_kgm3;
  cfg.start_depth_m = sc.eta0(2);
  cfg.initial_eta = sc.eta0;
  cfg.failsafe = sc.failsafe;
  cfg.estimator_params.mag = config::load_vehicle_magnetometer(sc.vehicle_file).fusion;
  LoopDevices dev;
  dev.thrusters = &thrusters;
  dev.nav = &nav;
  dev.imu = &imu;
  dev.depth = &depth;
  dev.dvl = sc.dvl ? &dvl : nullptr;
  dev.leak = &leak;
  if (sc.magnetometer) dev.mag = &mag;
  // A simulated topside: heartbeats every step until a link_loss fault (only when the scenario has one, or asks).
  std::atomic<int64_t> heartbeat_ns{0};
  bool link_up = true;
  bool has_link = false;
  for (const auto& f : sc.faults) has_link = has_link || f.kind == "link_loss";
  if (has_link) dev.heartbeat_ns = &heartbeat_ns;

  host_sim::SimClock clock(world, opt.realtime);
  // A real topside instead (--command-port): heartbeat, arming and set-points come from the UDP channel.
  std::unique_ptr<link::OffsetClock> link_clock;
  std::unique_ptr<link::Topside> topside;
  if (opt.command_port >= 0) {
    if (!opt.realtime)
      throw config::ConfigError("--command-port " + std::to_string(opt.command_port) +
                                ": needs --realtime (a topside talks in wall-clock time)");
    if (opt.command_port > 65535)
      throw config::ConfigError("--command-port " + std::to_string(opt.command_port) + ": must be in 0…65535");
    link::TopsideConfig tc;
    tc.channel.bind_address = opt.command_bind;
    tc.channel.port = static_cast<uint16_t>(opt.command_port);
    link_clock = std::make_unique<link::OffsetClock>(clock, 0);
    topside = std::make_unique<link::Topside>(tc, *link_clock, &setpoints);
    dev.heartbeat_ns = topside->heartbeat_ns();
  }
  // A ground station (--mavlink-port, or a test's pilot_script): pilot modes make the set-points.
  std::unique_ptr<link::PilotInbox> pilot_in;
  std::unique_ptr<link::PilotOutbox> pilot_out;
  std::unique_ptr<link::Pilot> pilot;
  std::unique_ptr<link::MavlinkLink> mavlink;
  if (opt.mavlink_port >= 0 || opt.pilot_script) {
    if (topside) throw config::ConfigError("--mavlink-port with --command-port: choose one topside link");
    if (opt.mavlink_port >= 0 && !opt.realtime)
      throw config::ConfigError("--mavlink-port " + std::to_string(opt.mavlink_port) +
                                ": needs --realtime (a ground station talks in wall-clock time)");
    if (opt.mavlink_port > 65535)
      throw config::ConfigError("--mavlink-port " + std::to_string(opt.mavlink_port) + ": must be in 0…65535");
    link::PilotConfig pc = opt.pilot;
    pc.dvl_present = sc.dvl;
    pc.fluid_density_kgm3 = vehicle.fluid_density_kgm3;
    pc.guided_limits = control::limits_from_allocation(control::Model(vehicle), allocator);
    pilot_in = std::make_unique<link::PilotInbox>();
    pilot_out = std::make_unique<link::PilotOutbox>();
    pilot = std::make_unique<link::Pilot>(pc, *pilot_in, *pilot_out, allocator, sc.rate_hz);
    ctl.slot = pilot->wrap(std::move(ctl.slot));
    dev.heartbeat_ns = pilot->heartbeat_ns();
    if (opt.mavlink_port >= 0) {
      link_clock = std::make_unique<link::OffsetClock>(clock, 0);
      link::MavlinkConfig mc = opt.mavlink;
      mc.port = static_cast<uint16_t>(opt.mavlink_port);
      mavlink = std::make_unique<link::MavlinkLink>(mc, *link_clock, *pilot_in, *pilot_out);
    }
  }
  DeviceBackend backend(opt.devices, sc, world, clock, truth, opt.can_ifaces);  // ideal: the Sim* devices stay
  backend.wire(dev);
  // Raw magnetometer samples for rov-design magcal: --record-mag or [sensors] record_mag.
  const std::string record_mag = !opt.record_mag.empty() ? opt.record_mag : sc.record_mag;
  std::unique_ptr<RecordingMagnetometer> recorder;
  if (!record_mag.empty()) {
    if (dev.mag == nullptr)
      throw config::ConfigError(sc.file + ": sensors.record_mag = \"" + record_mag +
                                "\": the scenario has no magnetometer (sensors.magnetometer = true)");
    const double secs = opt.duration_s > 0 ? opt.duration_s : sc.duration_s;
    recorder = std::make_unique<RecordingMagnetometer>(
        *dev.mag, static_cast<std::size_t>(secs * std::max(sc.rate_hz, sc.mag_field.rate_hz)) + 16);
    dev.mag = recorder.get();
  }
  platform::linux_os::LinuxClock stopwatch;
  const auto period_ns = static_cast<int64_t>(std::llround(1e9 / sc.rate_hz));
  Scheduler sched(clock, stopwatch, period_ns);
  SetpointSource& source = topside ? topside->setpoints() : scenario_setpoints;
  SetpointSource& loop_source = pilot ? pilot->setpoints() : source;
  auto loop = std::make_unique<Loop>(cfg, dev, std::move(ctl.slot), allocator, loop_source, stopwatch);

  SimRun run;
  run.scenario = sc.name;
  run.controller_type = ctl.type;
  run.controller_file = controller_file;
  run.vehicle_file = sc.vehicle_file;
  run.estimator = sc.estimator;
  run.rate_hz = sc.rate_hz;
  run.plant_rate_hz = sc.plant_rate_hz;
  run.realtime = opt.realtime;
  run.duration_s = opt.duration_s > 0 ? opt.duration_s : sc.duration_s;
  const auto steps = static_cast<uint64_t>(std::llround(run.duration_s * sc.rate_hz));
  run.records.reserve(steps + 1);
  run.nu_true.reserve(steps + 1);

  std::vector<config::FaultEvent> faults = sc.faults;
  std::size_t next_fault = 0;
  std::stable_sort(faults.begin(), faults.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  bool arm_sent = false;

  const auto wall0 = std::chrono::steady_clock::now();
  alloc::reset();
  sched.start();
  const int64_t t0 = clock.now_ns();
  if (topside) {
    link_clock->set_origin_ns(t0);
    topside->start();
    if (opt.on_command_port) opt.on_command_port(topside->port());
  }
  if (mavlink) {
    link_clock->set_origin_ns(t0);
    mavlink->start();
    if (opt.on_mavlink_port) opt.on_mavlink_port(mavlink->port());
  }
  for (uint64_t k = 0; k < steps; ++k) {
    const int64_t t = sched.wait_next();
    const double t_s = static_cast<double>(t - t0) * 1e-9;
    while (next_fault < faults.size() && faults[next_fault].t_s <= t_s)
      apply_fault(faults[next_fault++], world, truth, link_up);
    if (link_up) heartbeat_ns.store(t - t0, std::memory_order_relaxed);
    if (topside) topside->before_step(*loop);
    else if (pilot) {
      if (opt.pilot_script) opt.pilot_script(t_s, t - t0, *pilot_in);
      pilot->before_step(*loop, t - t0);
    } else if (!arm_sent && t_s >= sc.arm_at_s) {
      loop->request_arm();
      arm_sent = loop->mode() != Mode::kDisarmed || loop->estimator_ready();
    }
    sched.begin_step();
    alloc::set_counting(true);
    loop->step(t - t0, sched.consecutive_misses());
    alloc::set_counting(false);
    sched.end_step();
    if (topside) topside->after_step(*loop, t_s);
    if (pilot) {
      pilot->after_step(*loop, t_s);
      link::PilotMessage m;
      while (!mavlink && pilot_out->messages.pop(m)) {  // no link thread to send them: keep them for the run
        if (m.kind == link::PilotMessage::Kind::kAck)
          run.pilot_messages.push_back("ack " + std::to_string(m.command) + " " + std::to_string(m.result));
        else
          run.pilot_messages.emplace_back(m.text.data(), strnlen(m.text.data(), m.text.size()));
      }
    }
    LogRecord r;
    while (loop->log().pop(r)) {
      r.eta_true = world.plant().state().eta;
      run.records.push_back(r);
      run.nu_true.push_back(world.plant().state().nu);
    }
  }
  loop->shutdown();
  if (recorder) write_mag_csv(record_mag, recorder->records());
  run.mag_accepted = loop->estimator_state().mag_accepted;
  run.mag_rejections = loop->estimator_state().mag_rejections;
  run.gyro_bias_final = loop->estimator_state().gyro_bias;
  if (topside) topside->stop();
  if (mavlink) mavlink->stop();
  if (pilot) run.final_flight_mode = link::flight_mode_name(pilot->mode());
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  run.heap_allocations_after_start = alloc::count();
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

namespace {
const char* kDofNames[6] = {"x", "y", "z", "phi", "theta", "psi"};

std::string stats_json(const TimingStats& s) {
  return json::Object()
      .num("min", s.min_us())
      .num("median", s.quantile_us(0.5))
      .num("p99", s.quantile_us(0.99))
      .num("p999", s.quantile_us(0.999))
      .num("max", s.max_us())
      .num("mean", s.mean_us())
      .num("count", static_cast<double>(s.count()))
      .str();
}
}  // namespace

std::string summary_json(const SimRun& run) {
  const auto dm = dof_metrics(run.records);
  const auto tm = thruster_metrics(run.records);
  json::Object dof;
  for (int d = 0; d < 6; ++d) {
    const auto& m = dm[static_cast<std::size_t>(d)];
    dof.raw(kDofNames[d], json::Object()
                              .num("final", m.final)
                              .num("target", m.target)
                              .num("steady_state_error", m.steady_state_error)
                              .num("overshoot_pct", m.overshoot_pct)
                              .raw("settling_time_s", m.settling_time_s ? json::number(*m.settling_time_s) : "null")
                              .num("iae", m.iae)
                              .str());
  }
  std::vector<std::string> th;
  for (const auto& m : tm) th.push_back(json::Object().num("final", m.final).num("max_abs", m.max_abs).str());
  json::Object tasks;
  for (std::size_t i = 0; i < run.task_times.size(); ++i)
    tasks.raw(run.task_times[i].first,
              json::Object()
                  .raw("time_us", stats_json(run.task_times[i].second))
                  .num("overruns", static_cast<double>(run.task_overruns[i]))
                  .str());
  std::vector<std::string> ev;
  for (const auto& e : run.events)
    ev.push_back(
        json::Object().num("t", e.t_s).str("event", to_string(e.code)).num("detail", e.detail).num("value", e.value).str());
  json::Object loop;
  loop.raw("step_us", stats_json(run.step_time))
      .raw("jitter_us", stats_json(run.jitter))
      .num("deadline_misses", static_cast<double>(run.deadline_misses))
      .num("steps", static_cast<double>(run.steps))
      .num("heap_allocations_after_start", static_cast<double>(run.heap_allocations_after_start))
      .num("log_records_dropped", static_cast<double>(run.log_dropped))
      .num("rate_hz", run.rate_hz)
      .num("plant_rate_hz", run.plant_rate_hz)
      .boolean("realtime", run.realtime)
      .raw("tasks", tasks.str());
  return json::Object()
      .str("scenario", run.scenario)
      .str("controller", run.controller_type)
      .str("controller_file", run.controller_file)
      .str("vehicle_file", run.vehicle_file)
      .str("estimator", run.estimator)
      .num("duration_s", run.duration_s)
      .raw("dof", dof.str())
      .raw("thrusters", json::array(th))
      .raw("loop", loop.str())
      .num("wall_time_s", run.wall_time_s)
      .raw("events", json::array(ev))
      .raw("magnetometer", json::Object()
                               .num("accepted", static_cast<double>(run.mag_accepted))
                               .num("rejected", static_cast<double>(run.mag_rejections))
                               .raw("gyro_bias_radps", json::vector(run.gyro_bias_final))
                               .str())
      .str();
}

std::string summary_table(const SimRun& run) {
  const auto dm = dof_metrics(run.records);
  const auto tm = thruster_metrics(run.records);
  std::ostringstream o;
  char buf[256];
  o << "scenario " << run.scenario << "  controller " << run.controller_type << "  estimator " << run.estimator
    << "  " << run.duration_s << " s at " << run.rate_hz << " Hz (plant " << run.plant_rate_hz << " Hz)"
    << (run.realtime ? "  real time" : "") << "\n";
  std::snprintf(buf, sizeof buf, "%-6s %10s %10s %12s %11s %11s %10s\n", "dof", "target", "final", "ss_error",
                "overshoot%", "settle_s", "iae");
  o << buf;
  for (int d = 0; d < 6; ++d) {
    const auto& m = dm[static_cast<std::size_t>(d)];
    char st[32];
    if (m.settling_time_s) std::snprintf(st, sizeof st, "%.2f", *m.settling_time_s);
    else std::snprintf(st, sizeof st, "never");
    std::snprintf(buf, sizeof buf, "%-6s %10.4f %10.4f %12.5f %11.2f %11s %10.4f\n", kDofNames[d], m.target, m.final,
                  m.steady_state_error, m.overshoot_pct, st, m.iae);
    o << buf;
  }
  o << "thrusters final:";
  for (const auto& m : tm) {
    std::snprintf(buf, sizeof buf, " %+.4f", m.final);
    o << buf;
  }
  o << "\nthrusters max|u|:";
  for (const auto& m : tm) {
    std::snprintf(buf, sizeof buf, " %.3f", m.max_abs);
    o << buf;
  }
  std::snprintf(buf, sizeof buf,
                "\nloop step_us min %.2f median %.2f p99 %.2f max %.2f; deadline misses %llu; heap allocations after "
                "start %llu; jitter p99 %.1f us; wall time %.3f s\n",
                run.step_time.min_us(), run.step_time.quantile_us(0.5), run.step_time.quantile_us(0.99),
                run.step_time.max_us(), static_cast<unsigned long long>(run.deadline_misses),
                static_cast<unsigned long long>(run.heap_allocations_after_start), run.jitter.quantile_us(0.99),
                run.wall_time_s);
  o << buf;
  for (const auto& e : run.events) {
    std::snprintf(buf, sizeof buf, "event t=%.2f %s (%d, %g)\n", e.t_s, to_string(e.code), e.detail, e.value);
    o << buf;
  }
  return o.str();
}

std::string write_outputs(const SimRun& run, const std::string& dir) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir + "/log.csv");
    if (!csv) throw std::runtime_error("cannot write " + dir + "/log.csv");
    csv << "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,x_d,y_d,z_d,phi_d,theta_d,psi_d,tau_1,tau_2,tau_3,tau_4,tau_5,tau_6,"
           "u_1,u_2,u_3,u_4,u_5,u_6,u_7,u_8,mode,step_us,est_x,est_y,est_z,est_phi,est_theta,est_psi,est_u,est_v,"
           "est_w,est_p,est_q,est_r,saturated\n";
    char buf[64];
    auto put = [&](double v) {
      std::snprintf(buf, sizeof buf, "%.6g,", v);
      csv << buf;
    };
    for (std::size_t k = 0; k < run.records.size(); ++k) {
      const LogRecord& r = run.records[k];
      put(r.t_s);
      for (int i = 0; i < 6; ++i) put(r.eta_true(i));
      for (int i = 0; i < 6; ++i) put(run.nu_true[k](i));
      for (int i = 0; i < 6; ++i) put(r.eta_d(i));
      for (int i = 0; i < 6; ++i) put(r.tau(i));
      for (int i = 0; i < 8; ++i) put(r.u(i));
      csv << to_string(static_cast<Mode>(r.mode)) << ",";
      put(r.step_us);
      for (int i = 0; i < 6; ++i) put(r.eta(i));
      for (int i = 0; i < 6; ++i) put(r.nu(i));
      csv << (r.saturated ? 1 : 0) << "\n";
    }
  }
  const std::string s = summary_json(run);
  std::ofstream js(dir + "/summary.json");
  if (!js) throw std::runtime_error("cannot write " + dir + "/summary.json");
  js << s << "\n";
  return s;
}

}  // namespace firmware
