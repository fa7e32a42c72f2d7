#include "firmware/loop/loop.hpp"

#include <cmath>
#include <limits>

#include "control/model/kinematics.hpp"
#include "control/physics.hpp"

namespace firmware {

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kDisarmed: return "disarmed";
    case Mode::kArmed: return "armed";
    case Mode::kFailsafe: return "failsafe";
  }
  return "unknown";
}

const char* to_string(Task t) noexcept {
  switch (t) {
    case Task::kSensors: return "sensors";
    case Task::kEstimate: return "estimate";
    case Task::kSetpoint: return "setpoint";
    case Task::kControl: return "control";
    case Task::kAllocate: return "allocate";
    case Task::kOutput: return "output";
    case Task::kLog: return "log";
    case Task::kCount: break;
  }
  return "unknown";
}

const char* to_string(FailsafeAction a) noexcept {
  switch (a) {
    case FailsafeAction::kWarn: return "warn";
    case FailsafeAction::kHold: return "hold";
    case FailsafeAction::kSurface: return "surface";
    case FailsafeAction::kDisarm: return "disarm";
  }
  return "unknown";
}

Loop::Loop(const LoopConfig& cfg, const LoopDevices& dev, std::unique_ptr<ControllerSlot> controller,
           const control::Allocator& allocator, SetpointSource& setpoints, hal::Clock& stopwatch)
    : cfg_(cfg),
      dev_(dev),
      controller_(std::move(controller)),
      allocator_(allocator),
      setpoints_(setpoints),
      stopwatch_(stopwatch),
      estimator_(cfg.estimator_params),
      ins_(cfg.ins_params) {
  estimator_.reset(est_state_, cfg_.initial_eta);
  ins_.reset(ins_state_, cfg_.initial_eta);
  cal_.ready = cfg_.estimator == EstimatorMode::kTruth;
  reported_lo_ = allocator_.lower();  // the set-point source planned with the allocator's start-up capacity
  reported_hi_ = allocator_.upper();
}

void Loop::mark(Task t) noexcept {
  const int64_t now = stopwatch_.now_ns();
  const double us = static_cast<double>(now - mark_ns_) * 1e-3;
  const auto i = static_cast<std::size_t>(t);
  task_stats_[i].add(us);
  task_last_us_[i] = us;
  if (us > cfg_.budget_us[i]) ++task_overruns_[i];
  mark_ns_ = now;
}

void Loop::estimate(double dt_s) noexcept {
  if (cfg_.estimator == EstimatorMode::kTruth) {
    if (s_.nav_fresh) {
      for (int i = 0; i < 6; ++i) {
        state_.eta(i) = s_.nav.eta[static_cast<std::size_t>(i)];
        state_.nu(i) = s_.nav.nu[static_cast<std::size_t>(i)];
      }
      state_.health = control::StateHealth{};
    } else {
      state_.health = control::StateHealth{false, false, false, false, false};
    }
    return;
  }
  // Sensors mode: calibrate the surface pressure and the gyro bias first (the vehicle sits at start_depth_m).
  const bool ins = runs_inertial_filter();
  const CalibrationOutcome cal = calibrate(s_, dt_s, cfg_.calibration_s, cfg_.start_depth_m, cfg_.fluid_density_kgm3,
                                           cfg_.max_gyro_bias_radps, cal_, est_state_.gyro_bias);
  if (ins && cal == CalibrationOutcome::kDone) ins_.set_gyro_bias(ins_state_, est_state_.gyro_bias);
  if (cal == CalibrationOutcome::kDoneGyroRefused)
    events_.add(t_s_, EventCode::kGyroCalibrationRefused, 0,
                (cal_.gyro_sum / static_cast<double>(cal_.gyro_n)).cwiseAbs().maxCoeff());
  if (cal != CalibrationOutcome::kNone)
    events_.add(t_s_, EventCode::kCalibrated, static_cast<int32_t>(cal_.n), cal_.surface_pa);
  const Measurements m = to_measurements(s_, cal_, cfg_.fluid_density_kgm3);
  // Both filters run. The inertial filter drives while it is aided: a magnetometer's heading and a horizontal
  // 1σ within its limit (the DVL). Without that aiding its attitude has no reference (nothing observes the tilt
  // when the DVL is gone) and the complementary filter, whose tilt comes from gravity, drives instead, from the
  // position the inertial filter had; the inertial filter restarts from the complementary estimate when the DVL is
  // back and takes over again after kInsRejoinS (docs/navigation.md, "Fallback").
  const control::VehicleState comp = estimator_.update(m.imu, m.depth, m.dvl, m.mag, dt_s, est_state_);
  if (!ins) {
    state_ = comp;
  } else {
    if (ins_restart_pending_ && m.dvl.fresh && comp.health.velocity_valid) {
      ins_.restart_from(ins_state_, comp);
      ins_restart_pending_ = false;
      ins_restart_t_s_ = t_s_;
    }
    const control::VehicleState insv =
        ins_.update(m.imu, m.depth, m.dvl, m.mag, control::PositionFixMeasurement{}, dt_s, ins_state_);
    const bool aided = ins_state_.heading_aligned && insv.health.xy_valid &&
                       ins_state_.dvl_age_s < cfg_.ins_params.sensor_timeout_s;
    const bool use = using_ins_ ? aided : aided && t_s_ - ins_restart_t_s_ >= kInsRejoinS;
    if (use != using_ins_) {
      using_ins_ = use;
      events_.add(t_s_, use ? EventCode::kNavInertial : EventCode::kNavFallback, 0, insv.health.xy_std_m);
      if (!use) ins_restart_pending_ = true;
    }
    if (using_ins_) {
      state_ = insv;
      // The complementary filter carries on from here if it has to take over.
      est_state_.xy_m = insv.eta.head<2>();
    } else {
      state_ = comp;
    }
  }
  if (dev_.mag != nullptr && state_.health.heading_valid != heading_valid_) {
    heading_valid_ = state_.health.heading_valid;
    events_.add(t_s_, heading_valid_ ? EventCode::kHeadingBack : EventCode::kHeadingLost,
                static_cast<int32_t>(mag_rejections()), using_ins_ ? ins_state_.mag_norm_ut : est_state_.mag_norm_ut);
  }
}

void Loop::trigger(FailsafeAction a, EventCode why, int32_t detail) noexcept {
  events_.add(t_s_, why, detail, static_cast<double>(static_cast<int>(a)));  // every cause is logged
  apply(event_for(a), why);
}

void Loop::apply(SupervisorEvent e, EventCode why) noexcept {
  const SupervisorTransition& t = transition(sup_, e);
  const SupervisorEffects& x = t.effects;
  sup_ = t.to;
  if (x.latch_pose) fs_hold_eta_ = state_.eta;
  if (x.disarm_outputs) {
    dev_.thrusters->neutral();
    dev_.thrusters->disarm();
  }
  if (x.rearm_detectors) {
    depth_limit_ = crashed_ = link_lost_ = link_surfacing_ = runaway_ = false;
    crash_s_ = rate_s_ = speed_s_ = fault_s_ = gravity_s_ = 0.0;
  }
  if (x.armed_event) events_.add(t_s_, EventCode::kArmed);
  if (x.disarmed_event) events_.add(t_s_, EventCode::kDisarmed);
  if (x.cleared_event) events_.add(t_s_, EventCode::kFailsafeCleared);
  if (x.failsafe_event)
    events_.add(t_s_, EventCode::kFailsafe, static_cast<int32_t>(why),
                static_cast<double>(static_cast<int>(action_of(sup_))));
}

void Loop::supervise(double dt_s) noexcept {
  const FailsafeConfig& f = cfg_.failsafe;
  // Leak: latched.
  bool leak = false;
  if (dev_.leak != nullptr && dev_.leak->read(leak) == hal::Status::kOk && leak && !leak_latched_) {
    leak_latched_ = true;
    trigger(f.leak, EventCode::kLeak, 0);
  }
  if (cfg_.estimator == EstimatorMode::kSensors && cal_.ready) {
    // IMU: stale, non-finite, stuck (bit-identical gyro for stuck_samples) or out of range.
    bool imu_ok = s_.imu_fresh;
    if (s_.imu_fresh) {
      const bool same = s_.imu.gyro_radps == imu_prev_gyro_;
      imu_same_ = same ? imu_same_ + 1 : 0;
      imu_prev_gyro_ = s_.imu.gyro_radps;
      double g2 = 0.0;
      for (double v : s_.imu.gyro_radps) g2 += v * v;
      double a2 = 0.0;
      for (double v : s_.imu.accel_mps2) a2 += v * v;
      imu_ok = std::isfinite(g2) && std::isfinite(a2) && imu_same_ < f.stuck_samples && g2 < 40.0 * 40.0 &&
               a2 < 200.0 * 200.0 && a2 > 0.25;
    }
    imu_bad_s_ = imu_ok ? 0.0 : imu_bad_s_ + dt_s;
    if (!imu_lost_ && imu_bad_s_ > f.sensor_timeout_s) {
      imu_lost_ = true;
      trigger(f.imu_lost, EventCode::kImuLost, 0);
    } else if (imu_lost_ && imu_ok) {
      imu_lost_ = false;
      events_.add(t_s_, EventCode::kSensorBack, 0);
    }
    // Depth: stale, non-finite, stuck or out of range (−5 m … 1000 m).
    bool depth_ok = s_.depth_fresh;
    if (s_.depth_fresh) {
      depth_same_ = s_.depth.pressure_pa == depth_prev_pa_ ? depth_same_ + 1 : 0;
      depth_prev_pa_ = s_.depth.pressure_pa;
      depth_ok = std::isfinite(s_.depth.pressure_pa) && depth_same_ < f.stuck_samples && s_.depth.pressure_pa > 0.0 &&
                 state_.eta(2) > -5.0 && state_.eta(2) < 1000.0;
    }
    depth_bad_s_ = depth_ok ? 0.0 : depth_bad_s_ + dt_s;
    if (!depth_lost_ && depth_bad_s_ > f.sensor_timeout_s) {
      depth_lost_ = true;
      trigger(f.depth_lost, EventCode::kDepthLost, 1);
    } else if (depth_lost_ && depth_ok) {
      depth_lost_ = false;
      events_.add(t_s_, EventCode::kSensorBack, 1);
    }
  }
  if (cfg_.estimator == EstimatorMode::kTruth) {
    nav_bad_s_ = s_.nav_fresh ? 0.0 : nav_bad_s_ + dt_s;
    if (!nav_lost_ && nav_bad_s_ > f.sensor_timeout_s) {
      nav_lost_ = true;
      trigger(f.nav_lost, EventCode::kNavLost, 2);
    }
  }
  if (sup_ == SupervisorState::kDisarmed) return;
  // Depth limit.
  if (!depth_limit_ && !depth_lost_ && state_.eta(2) > f.max_depth_m) {
    depth_limit_ = true;
    trigger(f.depth_limit, EventCode::kDepthLimit, 0);
  }
  // Counted up while the condition holds, down while it does not (never below 0): an excursion that keeps
  // coming back adds up although no single one lasts the whole time.
  const auto window = [dt_s](double& t, bool beyond) { t = beyond ? t + dt_s : std::max(0.0, t - dt_s); };
  // Crash: roll/pitch error beyond crash_attitude_rad (30°) for crash_time_s (2 s), by the window count.
  const double e_roll = std::abs(control::wrap_angle(sp_.eta_d(3) - state_.eta(3)));
  const double e_pitch = std::abs(control::wrap_angle(sp_.eta_d(4) - state_.eta(4)));
  window(crash_s_, e_roll > f.crash_attitude_rad || e_pitch > f.crash_attitude_rad);
  // The same check on the estimate's own health (sensors mode): gravity as the accelerometer measures it
  // against gravity as the estimated attitude predicts it. A vehicle tumbling under a gyro bias holds its
  // estimate level while the measured gravity turns round (detail 1).
  if (cfg_.estimator == EstimatorMode::kSensors && s_.imu_fresh) {
    const control::Vec3 f_meas(s_.imu.accel_mps2[0], s_.imu.accel_mps2[1], s_.imu.accel_mps2[2]);
    const control::Vec3 f_pred =
        control::rotation_zyx(state_.eta(3), state_.eta(4), state_.eta(5)).transpose() * control::Vec3(0, 0, -1.0);
    const double n = f_meas.norm();
    const double cos_angle = n > 0.0 ? f_meas.dot(f_pred) / n : 1.0;
    window(gravity_s_, cos_angle < std::cos(f.crash_attitude_rad));
  }
  if (!crashed_ && (crash_s_ > f.crash_time_s || gravity_s_ > f.crash_time_s)) {
    crashed_ = true;
    trigger(f.crash, EventCode::kCrash, crash_s_ > f.crash_time_s ? 0 : 1);
  }
  // Runaway: an angular rate or a speed the vehicle cannot make (a tumble, or an estimate running away).
  // Non-finite counts as beyond.
  const double rate = state_.nu.tail<3>().norm(), speed = state_.nu.head<3>().norm();
  window(rate_s_, !(rate <= f.max_rate_radps));
  window(speed_s_, !(speed <= f.max_speed_mps));
  if (!runaway_ && rate_s_ > f.runaway_time_s) {
    runaway_ = true;
    trigger(f.runaway, EventCode::kRateRunaway, 0);
  } else if (!runaway_ && speed_s_ > f.runaway_time_s) {
    runaway_ = true;
    trigger(f.runaway, EventCode::kSpeedRunaway, 0);
  }
  // Topside link: hold, then surface.
  if (dev_.heartbeat_ns != nullptr) {
    const double age_s =
        static_cast<double>(last_t_ns_ - dev_.heartbeat_ns->load(std::memory_order_relaxed)) * 1e-9;
    if (!link_lost_ && age_s > f.link_timeout_s) {
      link_lost_ = true;
      trigger(f.link_lost, EventCode::kLinkLost, 0);
    }
    if (link_lost_ && !link_surfacing_ && age_s > f.link_timeout_s + f.link_surface_s) {
      link_surfacing_ = true;
      trigger(FailsafeAction::kSurface, EventCode::kLinkSurface, 0);
    }
    // Heartbeats again: the link can be lost (and fail safe) again later. An active hold/surface stays until the
    // pilot disarms (docs/failsafes.md: the vehicle does not resume on its own).
    if (link_lost_ && age_s <= f.link_timeout_s) {
      link_lost_ = false;
      link_surfacing_ = false;
      events_.add(t_s_, EventCode::kLinkBack);
    }
  }
  // Thruster failures reported by the ESC backend: switch to the precomputed allocation without them.
  const uint8_t failed = dev_.thrusters->failed_mask();
  if (failed != failed_mask_) {
    for (int i = 0; i < hal::kThrusterCount; ++i)
      if ((failed & ~failed_mask_) & (1u << i)) events_.add(t_s_, EventCode::kThrusterFailed, i + 1);
    failed_mask_ = failed;
    if (!allocator_.set_failure_mask(failed)) trigger(FailsafeAction::kSurface, EventCode::kAllocationRefused, failed);
  }
}

void Loop::watch_power(double dt_s) noexcept {
  if (dev_.power == nullptr) return;
  hal::PowerSample sample;
  const bool fresh = dev_.power->read(sample) == hal::Status::kOk;
  const BatteryLevel level = battery_update(battery_, sample, fresh, dt_s, cfg_.battery_capacity_mah, cfg_.failsafe);
  if (fresh && battery_.valid) {
    // The output stage inverts the thrust curve at the voltage the ESCs see; the allocator's capacity follows.
    dev_.thrusters->set_supply_voltage(battery_.voltage_v);
    allocator_.set_supply_voltage(battery_.voltage_v);
    // ... and so do the trajectory planner's limits, once the capacity has moved by 0.2 % of the reference thrust
    // (0.13 N on a T200 vehicle, about 0.02 V): not for every sample's noise. Linear vehicles: never moves.
    constexpr double kReportStep = 2e-3;
    if ((allocator_.lower() - reported_lo_).cwiseAbs().maxCoeff() > kReportStep ||
        (allocator_.upper() - reported_hi_).cwiseAbs().maxCoeff() > kReportStep) {
      reported_lo_ = allocator_.lower();
      reported_hi_ = allocator_.upper();
      setpoints_.capacity_changed(allocator_);
    }
  }
  if (level == BatteryLevel::kLow) trigger(cfg_.failsafe.battery_low, EventCode::kBatteryLow, 0);
  if (level == BatteryLevel::kCritical) trigger(cfg_.failsafe.battery_critical, EventCode::kBatteryCritical, 0);
}

void Loop::apply_failsafe_setpoint() noexcept {
  const FailsafeAction action = action_of(sup_);
  if (action == FailsafeAction::kHold) sp_ = control::hold_setpoint(fs_hold_eta_);
  else if (action == FailsafeAction::kSurface) sp_ = control::surface_setpoint(fs_hold_eta_);
}

void Loop::step(int64_t t_ns, uint32_t consecutive_misses) noexcept {
#ifdef EIGEN_RUNTIME_NO_MALLOC
  // No Eigen heap use on the loop path: any dynamic-size temporary asserts (debug) — the tests also count heap calls.
  struct NoEigenMalloc {
    NoEigenMalloc() { Eigen::internal::set_is_malloc_allowed(false); }
    ~NoEigenMalloc() { Eigen::internal::set_is_malloc_allowed(true); }
  } no_eigen_malloc;
#endif
  mark_ns_ = stopwatch_.now_ns();
  const int64_t step_start_ns = mark_ns_;
  const double dt_s = last_t_ns_ < 0 ? 1.0 / cfg_.rate_hz : static_cast<double>(t_ns - last_t_ns_) * 1e-9;
  last_t_ns_ = t_ns;
  t_s_ = static_cast<double>(t_ns) * 1e-9;

  // The pipeline: sensors → estimate (+ supervise) → set-point → requests → control → allocation → output → log.
  read_sensors(dev_, cfg_.estimator, s_);
  watch_power(dt_s);
  mark(Task::kSensors);

  estimate(dt_s);
  supervise(dt_s);
  mark(Task::kEstimate);

  select_setpoint();
  mark(Task::kSetpoint);

  control::ControlInput in;
  in.state = state_;
  in.dt_s = dt_s;
  in.saturated = alloc_.saturated;

  handle_requests(in, consecutive_misses);
  const bool flying = run_controller(in);
  mark(Task::kControl);

  alloc_ = allocator_.allocate(out_.tau);
  mark(Task::kAllocate);

  output(flying);
  mark(Task::kOutput);

  log_step(step_start_ns);
  mark(Task::kLog);
}

void Loop::select_setpoint() noexcept {
  const bool have_sp = setpoints_.setpoint_at(t_s_, state_, sp_);
  if (!have_sp) sp_ = control::hold_setpoint(state_.eta);  // no set-point yet: hold where we are
  free_mask_ = have_sp ? setpoints_.free_mask() : 0;
  // The envelope, for every source: a set-point outside it is not flown.
  const EnvelopeCheck env = check_setpoint(sp_, state_.eta, cfg_.envelope);
  if (env.ok()) {
    last_ok_sp_ = sp_;
    have_ok_sp_ = true;
    refused_ = EnvelopeViolation::kNone;
  } else {
    if (refused_ != env.violation)
      events_.add(t_s_, EventCode::kSetpointRefused, static_cast<int32_t>(env.violation), env.value);
    refused_ = env.violation;
    free_mask_ = 0;  // the last good set-point is flown in every DoF
    if (!have_ok_sp_) {
      last_ok_sp_ = control::hold_setpoint(state_.eta);
      last_ok_sp_.eta_d(3) = last_ok_sp_.eta_d(4) = 0.0;  // level: the pose may itself be outside
      have_ok_sp_ = true;
    }
    sp_ = last_ok_sp_;
  }
  apply_failsafe_setpoint();
  if (sup_ != SupervisorState::kArmed) free_mask_ = 0;  // a failsafe's hold or surface controls every DoF
  // Depth lost: no depth control (the vehicle's positive buoyancy takes it up slowly).
  if (depth_lost_) {
    sp_.eta_d(2) = state_.eta(2);
    sp_.nu_d(2) = 0.0;
  }
  // No x/y control without a horizontal position source: the x/y error is zeroed (documented in docs/failsafes.md).
  if (!state_.health.xy_valid) {
    if (!xy_hold_disabled_) events_.add(t_s_, EventCode::kNoXyPositionSource);
    xy_hold_disabled_ = true;
    sp_.eta_d.head<2>() = state_.eta.head<2>();
    sp_.nu_d.head<2>().setZero();
  } else if (xy_hold_disabled_) {
    xy_hold_disabled_ = false;
    events_.add(t_s_, EventCode::kXyPositionSourceBack);
  }
}

const char* Loop::request_motor_test(int thruster, double u, double duration_s) noexcept {
  if (thruster < 0 || thruster >= hal::kThrusterCount) return "no such thruster";
  if (!(std::abs(u) <= kMaxMotorTestCommand)) return "command above 50%";
  if (!(duration_s > 0.0 && duration_s <= kMaxMotorTestS)) return "time not in (0, 10] s";
  if (sup_ != SupervisorState::kDisarmed) return "armed or in failsafe";
  if (leak_latched_) return "leak detected";
  if (motor_test_active()) end_motor_test(1);  // a new test replaces the one running
  test_thruster_ = thruster;
  test_u_ = u;
  test_s_ = duration_s;
  test_started_ = false;
  return nullptr;
}

ArmRefusal Loop::arm_blocker() const noexcept {
  if (!cal_.ready) return ArmRefusal::kCalibrating;
  if (leak_latched_) return ArmRefusal::kLeak;
  if (imu_lost_) return ArmRefusal::kImuLost;
  if (nav_lost_) return ArmRefusal::kNavLost;
  if (!state_.health.attitude_valid) return ArmRefusal::kNoAttitude;
  if (sup_ != SupervisorState::kDisarmed) return ArmRefusal::kFailsafe;
  return ArmRefusal::kNone;
}

void Loop::refuse_arm(hal::Status st, int motor_test) noexcept {
  last_refusal_ = arm_refusal_from_output(st);
  const char* d = dev_.thrusters->arm_refusal();
  std::size_t i = 0;
  for (; d != nullptr && d[i] != '\0' && i + 1 < refusal_detail_.size(); ++i) refusal_detail_[i] = d[i];
  refusal_detail_[i] = '\0';
  events_.add(t_s_, EventCode::kArmRefused, static_cast<int32_t>(last_refusal_), motor_test);
}

void Loop::end_motor_test(int why) noexcept {
  if (test_started_) events_.add(t_s_, EventCode::kMotorTestEnd, test_thruster_, why);
  test_s_ = 0.0;
  test_started_ = false;
  dev_.thrusters->disarm();
}

void Loop::handle_requests(const control::ControlInput& in, uint32_t consecutive_misses) noexcept {
  if ((arm_requested_ || disarm_requested_) && motor_test_active()) end_motor_test(1);
  // Mode transitions requested from outside (pilot, scenario), by the supervisor's table.
  if (disarm_requested_) {
    disarm_requested_ = false;
    arm_requested_ = false;  // a disarm also cancels an arm request still waiting (e.g. for calibration)
    // The pilot's disarm ends a failsafe action (as in ArduSub): a re-arm flies the pilot's set-points again
    // instead of holding or surfacing forever. Causes that still stand block the arm (leak latched, sensors lost)
    // or trip again once armed (the edge detectors are reset on arming).
    apply(SupervisorEvent::kDisarm);
    dev_.thrusters->disarm();
  }
  if (arm_requested_ && sup_ == SupervisorState::kDisarmed) {
    // Arming waits while a reason to fail safe stands (leak latched, attitude or navigation lost); the pilot
    // refuses its request at once for the same reasons (arm_blocker()).
    if (arm_blocker() == ArmRefusal::kNone) {
      arm_requested_ = false;
      controller_->reset(in, sp_);
      const hal::Status st = dev_.thrusters->arm();
      if (st == hal::Status::kOk) {
        last_refusal_ = ArmRefusal::kNone;
        refusal_detail_[0] = '\0';
        apply(SupervisorEvent::kArm);
      } else {
        refuse_arm(st, 0);
      }
    }
  }
  // Loop supervisor: N consecutive deadline misses → neutral (watchdog).
  const bool thrusting = sup_ == SupervisorState::kArmed || sup_ == SupervisorState::kHold ||
                         sup_ == SupervisorState::kSurface;
  if (thrusting && consecutive_misses >= cfg_.overrun_limit)
    trigger(FailsafeAction::kDisarm, EventCode::kOverrunSupervisor, static_cast<int32_t>(consecutive_misses));
}

bool Loop::run_controller(const control::ControlInput& in) noexcept {
  out_ = control::ControlOutput{};
  const bool flying = sup_ == SupervisorState::kArmed ||
                      ((sup_ == SupervisorState::kHold || sup_ == SupervisorState::kSurface) && dev_.thrusters->armed());
  if (flying) {
    out_ = controller_->step(in, sp_);
    if (!out_.valid || !out_.tau.allFinite()) {
      // Never fly τ = 0 while armed: the controller-fault action (hold: a finite set-point) with the
      // controller started afresh, and disarm when the output stays non-finite for sensor_timeout_s.
      const FailsafeConfig& f = cfg_.failsafe;
      fault_s_ += in.dt_s;
      if (!nonfinite_latched_) {
        nonfinite_latched_ = true;
        trigger(f.controller_fault, EventCode::kNonFiniteOutput, 0);
        controller_->reset(in, control::hold_setpoint(state_.eta));
      } else if (fault_s_ > f.sensor_timeout_s) {
        trigger(FailsafeAction::kDisarm, EventCode::kNonFiniteOutput, 1);
      }
      out_.tau.setZero();
      out_.valid = false;
    } else {
      nonfinite_latched_ = false;
      fault_s_ = 0.0;
      for (int j = 0; j < control::kDof; ++j)
        if ((free_mask_ >> j) & 1U) out_.tau(j) = 0.0;  // a free DoF (identification's free decay)
    }
  }
  return flying;
}

void Loop::output(bool flying) noexcept {
  std::array<double, hal::kThrusterCount> u{};
  if (motor_test_active() && (sup_ != SupervisorState::kDisarmed || leak_latched_)) end_motor_test(1);
  if (motor_test_active()) {  // disarmed: one thruster on the bench, its wire sign applied
    if (!test_started_) {
      const hal::Status st = dev_.thrusters->arm();
      if (st != hal::Status::kOk) {
        refuse_arm(st, 1);
        test_s_ = 0.0;
        return;
      }
      test_started_ = true;
      events_.add(t_s_, EventCode::kMotorTest, test_thruster_, test_u_);
    }
    u[static_cast<std::size_t>(test_thruster_)] = allocator_.sign()(test_thruster_) * test_u_;
    (void)dev_.thrusters->write(u);
    alloc_.u.setZero();
    alloc_.u(test_thruster_) = u[static_cast<std::size_t>(test_thruster_)];
    test_s_ -= 1.0 / cfg_.rate_hz;
    if (test_s_ <= 0.0) end_motor_test(0);
    return;
  }
  const bool drive = flying && out_.valid;
  for (int i = 0; i < hal::kThrusterCount; ++i) u[static_cast<std::size_t>(i)] = drive ? alloc_.u(i) : 0.0;
  if (drive) {
    (void)dev_.thrusters->write(u);
  } else {
    dev_.thrusters->neutral();
    alloc_.u.setZero();
  }
}

void Loop::log_step(int64_t step_start_ns) noexcept {
  LogRecord rec;
  rec.t_s = t_s_;
  rec.eta = state_.eta;
  rec.nu = state_.nu;
  rec.eta_d = sp_.eta_d;
  rec.tau = out_.tau;
  rec.u = alloc_.u;
  rec.eta_true.setConstant(std::numeric_limits<double>::quiet_NaN());
  rec.mode = static_cast<uint8_t>(mode_of(sup_));
  rec.saturated = alloc_.saturated;
  rec.step_us = static_cast<float>(static_cast<double>(stopwatch_.now_ns() - step_start_ns) * 1e-3);
  (void)log_.push(rec);
}

void Loop::shutdown() noexcept {
  dev_.thrusters->neutral();
  dev_.thrusters->disarm();
  if (sup_ == SupervisorState::kArmed) events_.add(t_s_, EventCode::kDisarmed);
  sup_ = SupervisorState::kDisarmed;
}

}  // namespace firmware
