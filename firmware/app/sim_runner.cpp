#include "firmware/app/sim_runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"
#include "control/trajectory/time_bound.hpp"
#include "control/trajectory/trajectory.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "firmware/app/log_writer.hpp"
#include "firmware/app/mag_recorder.hpp"
#include "firmware/app/metrics.hpp"
#include "firmware/configio/mag_config.hpp"
#include "firmware/configio/navigation_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/app/sim_board.hpp"
#include "firmware/loop/loop.hpp"
#include "firmware/loop/identification_setpoints.hpp"
#include "firmware/loop/trajectory_setpoints.hpp"
#include "tests/support/alloc_counter.hpp"
#include "firmware/util/json.hpp"
#include "firmware/vehicle/run_vehicle.hpp"
#include "host_sim/world.hpp"

namespace firmware {

namespace {

void apply_fault(const config::FaultEvent& f, host_sim::World& w, const control::VehicleParams& truth, bool& link_up) {
  using config::FaultKind;
  host_sim::Faults& x = w.faults();
  const uint8_t bit = f.thruster >= 1 ? static_cast<uint8_t>(1u << (f.thruster - 1)) : 0;
  const auto vec3 = [&](double* v) {
    for (int i = 0; i < 3; ++i) v[i] = f.active ? f.value[static_cast<std::size_t>(i)] : 0.0;
  };
  switch (f.kind) {
    case FaultKind::kLeak: x.leak = f.active; break;
    case FaultKind::kImuDropout: x.imu_dropout = f.active; break;
    case FaultKind::kImuNan: x.imu_nan = f.active; break;
    case FaultKind::kImuStuck: x.imu_stuck = f.active; break;
    case FaultKind::kDepthDropout: x.depth_dropout = f.active; break;
    case FaultKind::kDepthNan: x.depth_nan = f.active; break;
    case FaultKind::kDepthStuck: x.depth_stuck = f.active; break;
    case FaultKind::kDvlDropout: x.dvl_dropout = f.active; break;
    case FaultKind::kNavDropout: x.nav_dropout = f.active; break;
    case FaultKind::kMagDropout: x.mag_dropout = f.active; break;
    case FaultKind::kThrusterDead:
      x.thruster_dead_mask = f.active ? (x.thruster_dead_mask | bit) : (x.thruster_dead_mask & ~bit);
      break;
    case FaultKind::kThrusterStuck:
      x.thruster_stuck_mask = f.active ? (x.thruster_stuck_mask | bit) : (x.thruster_stuck_mask & ~bit);
      break;
    case FaultKind::kBuoyancyN: {
      control::VehicleParams p = truth;
      p.buoyancy_n = f.value[0];
      w.plant().set_truth(p);
      break;
    }
    case FaultKind::kCurrentNedMps:
      w.environment().set_constant_current(control::Vec3(f.value[0], f.value[1], f.value[2]));
      break;
    case FaultKind::kMagDisturbanceNedUt: vec3(x.mag_disturbance_ned_ut); break;
    case FaultKind::kGyroBiasRadps: vec3(x.gyro_bias_offset_radps); break;
    case FaultKind::kLinkLoss: link_up = !f.active; break;
  }
}

}  // namespace

namespace {

/// What a scenario adds to the vehicle program: its set-points, fault injection at their times, a simulated
/// topside heartbeat until a link_loss fault, arming at arm_at_s, the scripted ground station of tests, the
/// plant's truth beside each log record, and allocation counting around each step.
class ScenarioHooks final : public VehicleHooks {
 public:
  ScenarioHooks(const config::Scenario& sc, const SimOptions& opt, SimBoard& board, const control::VehicleParams& truth,
                SetpointSource& setpoints, SimRun& run)
      : opt_(opt), board_(board), truth_(truth), setpoints_(setpoints), run_(run), faults_(sc.faults) {
    std::stable_sort(faults_.begin(), faults_.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
    for (const auto& f : sc.faults) has_link_ = has_link_ || f.kind == config::FaultKind::kLinkLoss;
  }
  SetpointSource* setpoints() override { return &setpoints_; }
  const std::atomic<int64_t>* heartbeat() override { return has_link_ ? &heartbeat_ns_ : nullptr; }
  void link_started(TopsideLink link, uint16_t port) override {
    const auto& report = link == TopsideLink::kMavlink ? opt_.on_mavlink_port : opt_.on_command_port;
    if (report) report(port);
  }
  void starting() override {
    alloc::reset();
    for (const Move& m : run_.moves) {  // the summary's moves, for rov-log summary
      flightlog::MoveRecord r{};
      r.t_s = m.t_s;
      for (int i = 0; i < 6; ++i) {
        r.from[i] = static_cast<float>(m.from(i));
        r.to[i] = static_cast<float>(m.to(i));
      }
      r.bound_s = static_cast<float>(m.bound_s);
      if (flight_log_ != nullptr) (void)flight_log_->push(r);
    }
  }
  void before_step(double t_s, int64_t t_ns, Loop&, link::PilotInbox* pilot_in) override {
    while (next_fault_ < faults_.size() && faults_[next_fault_].t_s <= t_s)
      apply_fault(faults_[next_fault_++], board_.world(), truth_, link_up_);
    if (link_up_) heartbeat_ns_.store(t_ns, std::memory_order_relaxed);
    if (pilot_in != nullptr && opt_.pilot_script) opt_.pilot_script(t_s, t_ns, *pilot_in);
  }
  void step_begins() noexcept override { alloc::set_counting(true); }
  void step_ends() noexcept override { alloc::set_counting(false); }
  void after_step(double t_s, Loop&, link::PilotOutbox* unsent) override {
    if (trajectory_ != nullptr && trajectory_->generator().target() != last_target_) {
      last_target_ = trajectory_->generator().target();
      run_.planned_moves.push_back({t_s, last_target_, trajectory_->generator().limits()});
    }
    if (const auto& pack = board_.world().plant().pack()) {
      const double v = pack->voltage_v();
      if (!run_.has_pack) run_.pack_v_first = run_.pack_v_min = v;
      run_.has_pack = true;
      run_.pack_v_last = v;
      run_.pack_v_min = std::min(run_.pack_v_min, v);
      run_.pack_used_mah = pack->consumed_mah();
    }
    link::PilotMessage m;
    while (unsent != nullptr && unsent->messages.pop(m)) {  // no link thread sends them: keep them for the run
      if (m.kind == link::PilotMessage::Kind::kAck)
        run_.pilot_messages.push_back("ack " + std::to_string(m.command) + " " + std::to_string(m.result));
      else
        run_.pilot_messages.emplace_back(m.text.data(), strnlen(m.text.data(), m.text.size()));
    }
  }
  bool failed(std::string& why) override {
    const host_sim::PlantState& x = board_.world().plant().state();
    if (x.eta.allFinite() && x.nu.allFinite()) return false;
    std::ostringstream o;
    o << "the simulated plant's state is not finite at t = " << board_.world().now_ns() * 1e-9
      << " s (eta = [" << x.eta.transpose() << "], nu = [" << x.nu.transpose()
      << "]): the simulation diverged; check the scenario's [truth], [environment] and faults";
    why = o.str();
    return true;
  }
  /// log: every record streamed there (null: none); every `keep_every`-th record is kept for the metrics.
  void set_log(LogWriter* log, uint64_t keep_every) {
    log_ = log;
    keep_every_ = keep_every;
  }
  void set_flight_log(flightlog::RecordQueue* q) { flight_log_ = q; }
  void set_trajectory(const TrajectorySetpoints* t) {
    trajectory_ = t;
    if (t != nullptr) last_target_ = t->generator().target();
  }
  void record(const LogRecord& rec) override {
    LogRecord r = rec;
    r.eta_true = board_.world().plant().state().eta;
    const control::Vec6& nu = board_.world().plant().state().nu;
    if (log_ != nullptr) log_->push(r, nu);
    if (flight_log_ != nullptr) {
      flightlog::TruthRecord t{};
      t.t_s = r.t_s;
      for (int i = 0; i < 6; ++i) {
        t.eta[i] = static_cast<float>(r.eta_true(i));
        t.nu[i] = static_cast<float>(nu(i));
      }
      (void)flight_log_->push(t);
    }
    if (n_records_++ % keep_every_ != 0) return;
    run_.records.push_back(r);
    run_.nu_true.push_back(nu);
  }

 private:
  const SimOptions& opt_;
  SimBoard& board_;
  const control::VehicleParams& truth_;
  SetpointSource& setpoints_;
  SimRun& run_;
  std::vector<config::FaultEvent> faults_;
  std::size_t next_fault_ = 0;
  bool has_link_ = false, link_up_ = true;
  std::atomic<int64_t> heartbeat_ns_{0};
  LogWriter* log_ = nullptr;
  flightlog::RecordQueue* flight_log_ = nullptr;
  uint64_t keep_every_ = 1, n_records_ = 0;
  const TrajectorySetpoints* trajectory_ = nullptr;
  control::Vec6 last_target_ = control::Vec6::Zero();
};

}  // namespace

void check_scenario_envelope(const config::Scenario& sc, const Envelope& e) {
  control::Vec6 from = sc.eta0;  // each step from the pose the previous set-point asked for
  for (std::size_t i = 0; i < sc.setpoints.size(); ++i) {
    const EnvelopeCheck c = check_setpoint(sc.setpoints[i].sp, from, e);
    if (!c.ok()) {
      char why[96];
      std::ostringstream v;
      v << "[" << sc.setpoints[i].sp.eta_d.transpose() << "]";
      throw config::ConfigError(sc.file + ": setpoint[" + std::to_string(i) + "].eta_d = " + v.str() + ": " +
                                describe(c, why, sizeof why) + ", outside the vehicle's [envelope] (" +
                                sc.vehicle_file + ")");
    }
    from = sc.setpoints[i].sp.eta_d;
  }
}

SimRun run_scenario(const config::Scenario& sc, const std::string& controller_file, const SimOptions& opt) {
  const control::VehicleParams vehicle = config::load_vehicle(sc.vehicle_file);
  const control::VehicleParams truth = config::apply_truth(
      opt.plant_vehicle_file.empty() ? vehicle : config::load_vehicle(opt.plant_vehicle_file), sc.truth);
  config::validate_vehicle(truth, sc.file + " [truth]");

  VehicleSetup setup;
  setup.vehicle = vehicle;
  setup.controller = make_controller(controller_file, vehicle, sc.vehicle_file, kDesignAtStartAllowed, sc.rate_hz);
  const bool designed_at_start = setup.controller.designed_at_start;
  const std::string controller_type = setup.controller.type;
  setup.loop.rate_hz = sc.rate_hz;
  setup.loop.estimator = sc.estimator == "sensors" ? EstimatorMode::kSensors : EstimatorMode::kTruth;
  setup.loop.fluid_density_kgm3 = vehicle.fluid_density_kgm3;
  setup.loop.start_depth_m = sc.eta0(2);
  setup.loop.initial_eta = sc.eta0;
  setup.loop.failsafe = sc.failsafe;
  setup.loop.envelope = config::load_vehicle_envelope(sc.vehicle_file);
  check_scenario_envelope(sc, setup.loop.envelope);
  config::configure_estimation(sc.vehicle_file, setup.loop);
  setup.links.command_port = opt.command_port;
  setup.links.command_bind = opt.command_bind;
  setup.links.mavlink_port = opt.mavlink_port;
  setup.links.mavlink = opt.mavlink;
  setup.links.scripted_pilot = static_cast<bool>(opt.pilot_script);
  setup.links.pilot = opt.pilot;
  setup.params_file = opt.params_file;
  setup.stop = opt.stop;
  check_links(setup.links, opt.realtime);
  setup.arm_at_s = sc.arm_at_s;
  const double duration_s = opt.duration_s > 0 ? opt.duration_s : sc.duration_s;
  setup.steps = static_cast<uint64_t>(std::llround(duration_s * sc.rate_hz));
  // Raw magnetometer samples for rov-design magcal: --record-mag or [sensors] record_mag.
  setup.record_mag = !opt.record_mag.empty() ? opt.record_mag : sc.record_mag;
  setup.record_mag_what = !opt.record_mag.empty() ? "--record-mag" : sc.file + ": sensors.record_mag";
  setup.record_mag_s = duration_s;
  setup.record_mag_rate_hz = sc.mag_field.rate_hz;
  if (!setup.record_mag.empty() && !sc.magnetometer)
    throw config::ConfigError(setup.record_mag_what + " = \"" + setup.record_mag + "\": the scenario " + sc.file +
                              " has no magnetometer (sensors.magnetometer = true)");

  config::Scenario board_sc = sc;
  if (!sc.dvl_lever_arm_given)
    for (int i = 0; i < 3; ++i) board_sc.dvl_noise.lever_arm_m[i] = setup.loop.ins_params.dvl_lever_arm_m(i);
  SimBoard board(board_sc, truth, opt.devices, opt.realtime, opt.can_ifaces);
  (void)board.open();
  TimelineSetpoints timeline;
  for (const auto& s : sc.setpoints) (void)timeline.add(s.t_s, s.sp);
  // [setpoints] trajectory = true: each step becomes a trajectory within the allocation's capacity.
  std::unique_ptr<TrajectorySetpoints> trajectory;
  if (sc.trajectory) {
    // The limits follow the allocation's capacity: on a T200 vehicle the loop reports it at the measured voltage.
    const control::Allocator allocator(vehicle);
    trajectory = std::make_unique<TrajectorySetpoints>(timeline, control::Model(vehicle), allocator,
                                                       sc.trajectory_margin, sc.trajectory_jerk_time_s);
  }
  // [identify]: the identification manoeuvre (docs/identification.md) instead of the timeline.
  std::unique_ptr<IdentificationSetpoints> identify;
  if (sc.identify) identify = std::make_unique<IdentificationSetpoints>(sc.ident);
  SetpointSource& scenario_setpoints = identify     ? static_cast<SetpointSource&>(*identify)
                                       : trajectory ? static_cast<SetpointSource&>(*trajectory)
                                                    : timeline;

  SimRun run;
  run.scenario = sc.name;
  run.controller_type = controller_type;
  run.controller_file = controller_file;
  run.gains_designed_at_start = designed_at_start;
  run.vehicle_file = sc.vehicle_file;
  run.estimator = sc.estimator;
  run.rate_hz = sc.rate_hz;
  run.plant_rate_hz = sc.plant_rate_hz;
  run.realtime = opt.realtime;
  run.duration_s = duration_s;
  if (opt.mavlink_port < 0 && !opt.pilot_script) {
    const control::Model model(vehicle);
    const control::Allocator allocator(vehicle);
    control::Vec6 from = sc.eta0;
    for (const auto& s : sc.setpoints) {
      run.moves.push_back({s.t_s, from, s.sp.eta_d, control::move_bound(model, allocator, from, s.sp.eta_d).bound_s});
      from = s.sp.eta_d;
    }
  }
  // Memory does not grow with the mission: every record goes to the streamed log.csv; the metrics keep at most
  // max_records_in_memory of them, evenly spaced (all of them for missions up to that many steps).
  const uint64_t limit = std::max<uint64_t>(opt.max_records_in_memory, 1);
  run.metrics_every_nth_step = std::max<uint64_t>(1, (setup.steps + limit - 1) / limit);  // one record per step
  run.records.reserve(std::min<uint64_t>(setup.steps, limit) + 1);
  run.nu_true.reserve(std::min<uint64_t>(setup.steps, limit) + 1);
  std::unique_ptr<LogWriter> log;
  if (!opt.log_csv.empty()) log = std::make_unique<LogWriter>(opt.log_csv, opt.realtime);

  std::unique_ptr<flightlog::FlightLog> flight_log;
  if (!opt.flight_log.dir.empty()) {
    flightlog::FlightLogOptions fo = opt.flight_log;
    fo.wait_when_full = !opt.realtime;  // simulated time: nothing is dropped, the simulation waits
    char rate[64];
    std::snprintf(rate, sizeof rate, "%g", sc.rate_hz);
    flight_log = std::make_unique<flightlog::FlightLog>(
        fo, flightlog::Meta{{"program", "rov-sim"},
                            {"scenario", sc.name},
                            {"scenario_file", sc.file},
                            {"controller_file", controller_file},
                            {"controller", controller_type},
                            {"gains_designed_at_start", designed_at_start ? "true" : "false"},
                            {"vehicle_file", sc.vehicle_file},
                            {"estimator", sc.estimator},
                            {"rate_hz", rate},
                            {"plant_rate_hz", std::to_string(sc.plant_rate_hz)},
                            {"realtime", opt.realtime ? "true" : "false"},
                            {"duration_s", std::to_string(duration_s)}});
    setup.flight_log = &flight_log->queue();
  }
  ScenarioHooks hooks(sc, opt, board, truth, scenario_setpoints, run);
  hooks.set_log(log.get(), run.metrics_every_nth_step);
  hooks.set_flight_log(flight_log ? &flight_log->queue() : nullptr);
  hooks.set_trajectory(trajectory.get());
  const auto wall0 = std::chrono::steady_clock::now();
  std::ostringstream quiet;
  const VehicleRun v = run_vehicle(board, std::move(setup), hooks, quiet);
  if (!v.mag_error.empty()) throw std::runtime_error(v.mag_error);
  if (log) {
    log->finish();  // throws OutputError naming log.csv when a write failed
    run.log_file = log->path();
    run.log_records_written = log->written();
    run.log_records_dropped = log->dropped();
  }
  if (flight_log) {
    const std::string why = flight_log->close();
    if (!why.empty()) throw OutputError("--log: " + why);
    run.flight_log_files = flight_log->files();
    run.flight_log_stats = flight_log->stats();
  }
  if (!v.failure.empty()) {
    run.status = "failed";
    run.failure = v.failure;
  } else if (v.stopped_by_signal) {
    run.status = "interrupted";
  }
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  run.heap_allocations_after_start = alloc::count();
  run.mag_accepted = v.mag_accepted;
  run.ins = v.ins;
  run.ins_dvl = v.ins_dvl;
  run.ins_depth = v.ins_depth;
  run.ins_heading = v.ins_heading;
  run.xy_std_m = v.xy_std_m;
  run.mag_rejections = v.mag_rejections;
  run.gyro_bias_final = v.gyro_bias;
  run.final_flight_mode = v.final_flight_mode;
  run.step_time = v.step_time;
  run.jitter = v.jitter;
  run.deadline_misses = v.deadline_misses;
  run.steps = v.steps;
  run.log_dropped = v.log_dropped;
  run.events = v.events;
  run.task_times = v.task_times;
  run.task_overruns = v.task_overruns;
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
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();  // written as null
  const auto counted = [&](uint64_t n) { return run.nav_counted ? static_cast<double>(n) : kUnknown; };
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
  std::vector<std::string> moves;
  auto opt_num = [](const std::optional<double>& v) { return v ? json::number(*v) : std::string("null"); };
  for (const MoveMetrics& m : move_metrics(run.records, run.moves)) {
    std::vector<std::string> per_axis;
    for (const auto& st : m.settling_s) per_axis.push_back(opt_num(st));
    moves.push_back(json::Object()
                        .num("t_s", m.move.t_s)
                        .raw("to", json::vector(m.move.to))
                        .num("bound_s", m.move.bound_s)
                        .num("from_s", m.start_s)
                        .num("until_s", m.end_s)
                        .raw("settling_s", json::array(per_axis))
                        .raw("settled_s", opt_num(m.settled_s))
                        .raw("settled_over_bound",
                             m.settled_s && m.move.bound_s > 0 ? json::number(*m.settled_s / m.move.bound_s) : "null")
                        .num("overshoot_pct", m.overshoot_pct)
                        .num("hold_max_error_m", m.hold_max_err_m)
                        .num("hold_max_error_rad", m.hold_max_err_rad)
                        .str());
  }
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
      .raw("log_csv", json::Object()
                          .str("file", run.log_file)
                          .num("records_written", static_cast<double>(run.log_records_written))
                          .num("records_dropped", static_cast<double>(run.log_records_dropped))
                          .num("metrics_every_nth_step", static_cast<double>(run.metrics_every_nth_step))
                          .str())
      .num("rate_hz", run.rate_hz)
      .num("plant_rate_hz", run.plant_rate_hz)
      .boolean("realtime", run.realtime)
      .raw("tasks", tasks.str());
  return json::Object()
      .str("status", run.status)
      .raw("failure", run.failure.empty() ? "null" : json::Object().str("why", run.failure).str())
      .str("scenario", run.scenario)
      .str("controller", run.controller_type)
      .str("controller_file", run.controller_file)
      .boolean("gains_designed_at_start", run.gains_designed_at_start)
      .str("vehicle_file", run.vehicle_file)
      .str("estimator", run.estimator)
      .num("duration_s", run.duration_s)
      .raw("dof", dof.str())
      .raw("moves", json::array(moves))
      .raw("thrusters", json::array(th))
      .raw("loop", loop.str())
      .num("wall_time_s", run.wall_time_s)
      .raw("events", json::array(ev))
      .raw("magnetometer", json::Object()
                               .num("accepted", static_cast<double>(run.mag_accepted))
                               .num("rejected", static_cast<double>(run.mag_rejections))
                               .raw("gyro_bias_radps", json::vector(run.gyro_bias_final))
                               .str())
      .raw("navigation", json::Object()
                             .str("filter", run.ins ? "ins" : "complementary")
                             .num("dvl_accepted", counted(run.ins_dvl.accepted))
                             .num("dvl_rejected", counted(run.ins_dvl.rejected))
                             .num("dvl_gate_resets", counted(run.ins_dvl.resets))
                             .num("depth_rejected", counted(run.ins_depth.rejected))
                             .num("heading_rejected", counted(run.ins_heading.rejected))
                             .num("xy_std_m", run.nav_counted ? run.xy_std_m : kUnknown)
                             .str())
      .str();
}

namespace {
std::string moves_table(const SimRun& run) {
  const std::vector<MoveMetrics> mm = move_metrics(run.records, run.moves);
  if (mm.empty()) return "";
  std::ostringstream o;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "moves: the plant's truth against each commanded set-point, from the command (or arming); settle: "
                "last entry\ninto max(2 %% of the step, 1 cm / 0.01 rad), per axis; hold: max |error| over the "
                "move's last %.0f s\n",
                kHoldWindowS);
  o << buf;
  std::snprintf(buf, sizeof buf, "%-4s %7s %-36s %7s %7s %7s %7s %7s %7s %7s %9s %8s %11s %12s\n", "move", "t_s",
                "to [x y z phi theta psi]", "bound_s", "x", "y", "z", "phi", "theta", "psi", "settle_s", "/bound",
                "overshoot%", "hold_m/rad");
  o << buf;
  auto settle = [](const std::optional<double>& v) {
    char b[16];
    if (v) std::snprintf(b, sizeof b, "%.2f", *v);
    else std::snprintf(b, sizeof b, "never");
    return std::string(b);
  };
  for (std::size_t i = 0; i < mm.size(); ++i) {
    const MoveMetrics& m = mm[i];
    char to[64];
    std::snprintf(to, sizeof to, "[%.2f %.2f %.2f %.2f %.2f %.2f]", m.move.to(0), m.move.to(1), m.move.to(2),
                  m.move.to(3), m.move.to(4), m.move.to(5));
    char ratio[16];
    if (m.settled_s && m.move.bound_s > 0) std::snprintf(ratio, sizeof ratio, "%.2f", *m.settled_s / m.move.bound_s);
    else std::snprintf(ratio, sizeof ratio, m.settled_s ? "-" : "never");
    char hold[32];
    std::snprintf(hold, sizeof hold, "%.4f/%.4f", m.hold_max_err_m, m.hold_max_err_rad);
    std::snprintf(buf, sizeof buf, "%-4zu %7.2f %-36s %7.2f %7s %7s %7s %7s %7s %7s %9s %8s %11.2f %12s\n", i + 1,
                  m.move.t_s, to, m.move.bound_s, settle(m.settling_s[0]).c_str(), settle(m.settling_s[1]).c_str(),
                  settle(m.settling_s[2]).c_str(), settle(m.settling_s[3]).c_str(), settle(m.settling_s[4]).c_str(),
                  settle(m.settling_s[5]).c_str(), settle(m.settled_s).c_str(), ratio, m.overshoot_pct, hold);
    o << buf;
  }
  return o.str();
}
}  // namespace

std::string summary_table(const SimRun& run) {
  const auto dm = dof_metrics(run.records);
  const auto tm = thruster_metrics(run.records);
  std::ostringstream o;
  char buf[256];
  o << "scenario " << run.scenario << "  controller " << run.controller_type << "  estimator " << run.estimator
    << "  " << run.duration_s << " s at " << run.rate_hz << " Hz (plant " << run.plant_rate_hz << " Hz)"
    << (run.realtime ? "  real time" : "")
    << (run.gains_designed_at_start ? "  (gains designed at start: no gains file)" : "") << "\n";
  // With the scenario's moves known, overshoot and settling are per move (moves_table): the per-DoF figures of
  // summary.json measure from the last change of the flown set-point, which a trajectory changes every step.
  const bool per_move = !run.moves.empty();
  if (per_move) {
    std::snprintf(buf, sizeof buf, "%-6s %10s %10s %12s %10s   (end of the run; overshoot and settling per move below)\n",
                  "dof", "target", "final", "ss_error", "iae");
  } else {
    std::snprintf(buf, sizeof buf, "%-6s %10s %10s %12s %11s %11s %10s\n", "dof", "target", "final", "ss_error",
                  "overshoot%", "settle_s", "iae");
  }
  o << buf;
  for (int d = 0; d < 6; ++d) {
    const auto& m = dm[static_cast<std::size_t>(d)];
    char st[32];
    if (m.settling_time_s) std::snprintf(st, sizeof st, "%.2f", *m.settling_time_s);
    else std::snprintf(st, sizeof st, "never");
    if (per_move)
      std::snprintf(buf, sizeof buf, "%-6s %10.4f %10.4f %12.5f %10.4f\n", kDofNames[d], m.target, m.final,
                    m.steady_state_error, m.iae);
    else
      std::snprintf(buf, sizeof buf, "%-6s %10.4f %10.4f %12.5f %11.2f %11s %10.4f\n", kDofNames[d], m.target,
                    m.final, m.steady_state_error, m.overshoot_pct, st, m.iae);
    o << buf;
  }
  o << moves_table(run);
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
  if (run.estimator == "sensors" && run.ins && !run.nav_counted) {
    o << "navigation (inertial filter): its sample counters are not in the flight log\n";
  } else if (run.estimator == "sensors" && run.ins) {
    const auto src = [&](const char* name, const control::InsSourceCounters& c) {
      std::snprintf(buf, sizeof buf, " %s %u/%u/%u", name, c.accepted, c.rejected, c.resets);
      o << buf;
    };
    o << "navigation (inertial filter): samples accepted/rejected/gate resets:";
    src("dvl", run.ins_dvl);
    src("depth", run.ins_depth);
    src("heading", run.ins_heading);
    std::snprintf(buf, sizeof buf, "; final xy 1-sigma %.3f m\n", run.xy_std_m);
    o << buf;
  }
  for (const auto& e : run.events) {
    std::snprintf(buf, sizeof buf, "event t=%.2f %s (%d, %g)\n", e.t_s, to_string(e.code), e.detail, e.value);
    o << buf;
  }
  return o.str();
}

void prepare_output_dir(const std::string& dir, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw config::ConfigError(what + " = \"" + dir + "\": not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw config::ConfigError(what + " = \"" + dir + "\": cannot create the folder (" + ec.message() + ")");
  if (!fs::is_directory(dir, ec))
    throw config::ConfigError(what + " = \"" + dir + "\": not a folder");
  const std::string probe = dir + "/.rov-sim-write-test";
  {
    std::ofstream o(probe);
    o << "x";
    o.flush();
    if (!o) throw config::ConfigError(what + " = \"" + dir + "\": cannot write there (" + std::strerror(errno) + ")");
  }
  fs::remove(probe, ec);
  // A failed or interrupted run must not leave an earlier run's summary looking like its own.
  fs::remove(dir + "/summary.json", ec);
  if (ec) throw config::ConfigError(what + " = \"" + dir + "\": cannot remove the old summary.json (" + ec.message() + ")");
}

namespace {
[[noreturn]] void write_failed(const std::string& path) {
  throw OutputError("cannot write " + path + " (" + std::strerror(errno) + ")");
}
}  // namespace

std::string write_outputs(const SimRun& run, const std::string& dir) {
  if (run.log_file.empty()) {  // not streamed while flying: from the records in memory
    const std::string path = dir + "/log.csv";
    std::ofstream csv(path);
    if (!csv) write_failed(path);
    csv << kLogCsvHeader;
    char row[1024];
    for (std::size_t k = 0; k < run.records.size() && csv; ++k)
      csv.write(row, static_cast<std::streamsize>(format_log_row(run.records[k], run.nu_true[k], row, sizeof row)));
    csv.close();  // flushes: a full disk shows here
    if (!csv) write_failed(path);
  }
  const std::string s = summary_json(run);
  const std::string path = dir + "/summary.json", tmp = path + ".tmp";
  {
    std::ofstream js(tmp);
    if (!js) write_failed(tmp);
    js << s << "\n";
    js.close();
    if (!js) {
      const int e = errno;
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      errno = e;
      write_failed(tmp);
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw OutputError("cannot write " + path + " (rename: " + ec.message() + ")");
  return s;
}

}  // namespace firmware
