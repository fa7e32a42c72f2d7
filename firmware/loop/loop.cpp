#include "firmware/loop/loop.hpp"

#include <cmath>
#include <limits>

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

namespace {
constexpr double kGravity = 9.80665;
}

Loop::Loop(const LoopConfig& cfg, const LoopDevices& dev, std::unique_ptr<ControllerSlot> controller,
           const control::Allocator& allocator, SetpointSource& setpoints, hal::Clock& stopwatch)
    : cfg_(cfg),
      dev_(dev),
      controller_(std::move(controller)),
      allocator_(allocator),
      setpoints_(setpoints),
      stopwatch_(stopwatch),
      estimator_(cfg.estimator_params) {
  estimator_.reset(est_state_, cfg_.initial_eta);
  ready_ = cfg_.estimator == EstimatorMode::kTruth;
}

void Loop::mark(Task t) noexcept {
  const int64_t now = stopwatch_.now_ns();
  const double us = static_cast<double>(now - mark_ns_) * 1e-3;
  const auto i = static_cast<std::size_t>(t);
  task_stats_[i].add(us);
  if (us > cfg_.budget_us[i]) ++task_overruns_[i];
  mark_ns_ = now;
}

void Loop::read_sensors() noexcept {
  nav_fresh_ = imu_fresh_ = depth_fresh_ = dvl_fresh_ = false;
  if (cfg_.estimator == EstimatorMode::kTruth) {
    if (dev_.nav != nullptr) nav_fresh_ = dev_.nav->read(nav_) == hal::Status::kOk && nav_.valid;
    return;
  }
  if (dev_.imu != nullptr && dev_.imu->read(imu_) == hal::Status::kOk && imu_.valid &&
      imu_.timestamp_ns != imu_last_ts_) {
    imu_fresh_ = true;
    imu_last_ts_ = imu_.timestamp_ns;
  }
  if (dev_.depth != nullptr && dev_.depth->read(depth_) == hal::Status::kOk && depth_.valid &&
      depth_.timestamp_ns != depth_last_ts_ && std::isfinite(depth_.pressure_pa)) {
    depth_fresh_ = true;
    depth_last_ts_ = depth_.timestamp_ns;
  }
  if (dev_.dvl != nullptr && dev_.dvl->read(dvl_) == hal::Status::kOk && dvl_.velocity_valid) dvl_fresh_ = true;
}

void Loop::estimate(double dt_s) noexcept {
  if (cfg_.estimator == EstimatorMode::kTruth) {
    if (nav_fresh_) {
      for (int i = 0; i < 6; ++i) {
        state_.eta(i) = nav_.eta[static_cast<std::size_t>(i)];
        state_.nu(i) = nav_.nu[static_cast<std::size_t>(i)];
      }
      state_.health = control::StateHealth{};
    } else {
      state_.health = control::StateHealth{false, false, false, false};
    }
    return;
  }
  // Sensors mode: calibrate the surface pressure first (the vehicle sits at start_depth_m).
  if (!ready_) {
    cal_elapsed_s_ += dt_s;
    if (depth_fresh_) {
      cal_sum_pa_ += depth_.pressure_pa;
      ++cal_n_;
    }
    if (imu_fresh_ && std::isfinite(imu_.gyro_radps[0] + imu_.gyro_radps[1] + imu_.gyro_radps[2])) {
      for (int i = 0; i < 3; ++i) cal_gyro_sum_(i) += imu_.gyro_radps[static_cast<std::size_t>(i)];
      ++cal_gyro_n_;
    }
    if (cal_elapsed_s_ >= cfg_.calibration_s && cal_n_ > 0 && cal_gyro_n_ > 0) {
      surface_pa_ = cal_sum_pa_ / cal_n_ - cfg_.fluid_density_kgm3 * kGravity * cfg_.start_depth_m;
      const control::Vec3 bias = cal_gyro_sum_ / static_cast<double>(cal_gyro_n_);
      if (bias.cwiseAbs().maxCoeff() <= cfg_.max_gyro_bias_radps) {
        est_state_.gyro_bias = bias;
      } else {
        events_.add(t_s_, EventCode::kGyroCalibrationRefused, 0, bias.cwiseAbs().maxCoeff());
      }
      ready_ = true;
      events_.add(t_s_, EventCode::kCalibrated, static_cast<int32_t>(cal_n_), surface_pa_);
    }
  }
  control::ImuMeasurement imu;
  imu.fresh = imu_fresh_;
  for (int i = 0; i < 3; ++i) {
    imu.gyro_radps(i) = imu_.gyro_radps[static_cast<std::size_t>(i)];
    imu.accel_mps2(i) = imu_.accel_mps2[static_cast<std::size_t>(i)];
  }
  control::DepthMeasurement depth;
  depth.fresh = depth_fresh_ && ready_;
  depth.depth_m = (depth_.pressure_pa - surface_pa_) / (cfg_.fluid_density_kgm3 * kGravity);
  control::DvlMeasurement dvl;
  dvl.fresh = dvl_fresh_;
  for (int i = 0; i < 3; ++i) dvl.velocity_mps(i) = dvl_.velocity_mps[static_cast<std::size_t>(i)];
  state_ = estimator_.update(imu, depth, dvl, dt_s, est_state_);
}

void Loop::enter_failsafe(double t_s, EventCode why, int32_t detail) noexcept {
  if (mode_ != Mode::kFailsafe) {
    events_.add(t_s, EventCode::kFailsafe, static_cast<int32_t>(why), detail);
    events_.add(t_s, why, detail);
  }
  mode_ = Mode::kFailsafe;
  dev_.thrusters->neutral();
  dev_.thrusters->disarm();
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

  read_sensors();
  mark(Task::kSensors);

  estimate(dt_s);
  mark(Task::kEstimate);

  const bool have_sp = setpoints_.setpoint_at(t_s_, state_, sp_);
  if (!have_sp) {
    sp_ = control::Setpoint{};
    sp_.eta_d = state_.eta;  // no set-point yet: hold where we are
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
  mark(Task::kSetpoint);

  control::ControlInput in;
  in.state = state_;
  in.dt_s = dt_s;
  in.saturated = alloc_.saturated;

  // Mode transitions requested from outside (pilot, scenario).
  if (disarm_requested_) {
    disarm_requested_ = false;
    if (mode_ == Mode::kArmed) events_.add(t_s_, EventCode::kDisarmed);
    mode_ = Mode::kDisarmed;
    dev_.thrusters->disarm();
  }
  if (arm_requested_ && mode_ == Mode::kDisarmed) {
    if (ready_ && state_.health.attitude_valid) {
      arm_requested_ = false;
      controller_->reset(in, sp_);
      if (dev_.thrusters->arm() == hal::Status::kOk) {
        mode_ = Mode::kArmed;
        events_.add(t_s_, EventCode::kArmed);
      } else {
        events_.add(t_s_, EventCode::kArmRefused, 1);
      }
    }
  }
  // Loop supervisor: N consecutive deadline misses → neutral (watchdog).
  if (mode_ == Mode::kArmed && consecutive_misses >= cfg_.overrun_limit)
    enter_failsafe(t_s_, EventCode::kOverrunSupervisor, static_cast<int32_t>(consecutive_misses));

  out_ = control::ControlOutput{};
  if (mode_ == Mode::kArmed) {
    out_ = controller_->step(in, sp_);
    if (!out_.valid || !out_.tau.allFinite()) {
      if (!nonfinite_latched_) events_.add(t_s_, EventCode::kNonFiniteOutput);
      nonfinite_latched_ = true;
      out_.tau.setZero();
      out_.valid = false;
    } else {
      nonfinite_latched_ = false;
    }
  }
  mark(Task::kControl);

  alloc_ = allocator_.allocate(out_.tau);
  mark(Task::kAllocate);

  std::array<double, hal::kThrusterCount> u{};
  const bool drive = mode_ == Mode::kArmed && out_.valid;
  for (int i = 0; i < hal::kThrusterCount; ++i) u[static_cast<std::size_t>(i)] = drive ? alloc_.u(i) : 0.0;
  if (drive) {
    (void)dev_.thrusters->write(u);
  } else {
    dev_.thrusters->neutral();
    alloc_.u.setZero();
  }
  mark(Task::kOutput);

  LogRecord rec;
  rec.t_s = t_s_;
  rec.eta = state_.eta;
  rec.nu = state_.nu;
  rec.eta_d = sp_.eta_d;
  rec.tau = out_.tau;
  rec.u = alloc_.u;
  rec.eta_true.setConstant(std::numeric_limits<double>::quiet_NaN());
  rec.mode = static_cast<uint8_t>(mode_);
  rec.saturated = alloc_.saturated;
  rec.step_us = static_cast<float>(static_cast<double>(stopwatch_.now_ns() - step_start_ns) * 1e-3);
  (void)log_.push(rec);
  mark(Task::kLog);
}

void Loop::shutdown() noexcept {
  dev_.thrusters->neutral();
  dev_.thrusters->disarm();
  if (mode_ == Mode::kArmed) events_.add(t_s_, EventCode::kDisarmed);
  mode_ = Mode::kDisarmed;
}

}  // namespace firmware
