#pragma once
/// One step of the firmware loop, as data:
///   read sensors → estimate state → select set-point → controller → allocation → thruster output → log record.
/// Everything is built before start(); step() is noexcept and allocation-free (tests count heap calls).
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

#include "control/allocation/allocator.hpp"
#include "firmware/loop/arm_refusal.hpp"
#include "firmware/loop/battery_monitor.hpp"
#include "control/estimation/estimator.hpp"
#include "control/estimation/ins.hpp"
#include "firmware/loop/controller_slot.hpp"
#include "firmware/loop/events.hpp"
#include "firmware/loop/envelope.hpp"
#include "firmware/loop/failsafe_config.hpp"
#include "firmware/loop/log_ring.hpp"
#include "firmware/loop/sensor_front_end.hpp"
#include "firmware/loop/setpoint_source.hpp"
#include "firmware/loop/supervisor.hpp"
#include "firmware/loop/timing_stats.hpp"
#include "hal/clock.hpp"
#include "hal/devices.hpp"

namespace firmware {


enum class EstimatorMode : uint8_t { kTruth, kSensors };
/// Sensors mode's filter (vehicle file [navigation] filter): the inertial navigation filter, or the complementary
/// attitude filter with DVL dead reckoning it replaces (docs/navigation.md).
enum class NavFilter : uint8_t { kIns, kComplementary };

/// Tasks of one step, each timed separately (ArduPilot-style {task, budget}).
enum class Task : uint8_t { kSensors = 0, kEstimate, kSetpoint, kControl, kAllocate, kOutput, kLog, kCount };
[[nodiscard]] const char* to_string(Task t) noexcept;

struct LoopConfig {
  double rate_hz = 100.0;
  EstimatorMode estimator = EstimatorMode::kTruth;
  control::EstimatorParams estimator_params{};
  NavFilter nav_filter = NavFilter::kIns;
  control::InsParams ins_params{};
  /// Sensors mode, before arming (vehicle still, at start_depth_m): surface pressure and gyro bias are averaged over
  /// this long (ArduSub also calibrates the gyro at boot). Yaw has no absolute reference until a magnetometer is
  /// fused, so the residual gyro-z bias sets the heading drift: 2 s keeps it near 1e-4 rad/s with the sim IMU.
  double calibration_s = 2.0;
  /// A gyro mean above this during calibration means the vehicle was turning: the bias is not taken (event).
  double max_gyro_bias_radps = 0.02;
  double start_depth_m = 0.0;     ///< depth of the vehicle during calibration (0 = at the surface)
  /// Sensors mode: the start pose (the dead-reckoning origin and, with no magnetometer, the initial heading).
  control::Vec6 initial_eta = control::Vec6::Zero();
  double fluid_density_kgm3 = 1000.0;
  uint32_t overrun_limit = 5;     ///< consecutive deadline misses → failsafe (thrusters neutral)
  /// Per-task budgets in µs; a task over budget counts an overrun of that task.
  std::array<double, static_cast<std::size_t>(Task::kCount)> budget_us{20, 40, 5, 20, 5, 20, 5};
  FailsafeConfig failsafe{};
  /// Every set-point the loop flies is inside it; one outside is refused (event setpoint_refused) and the last
  /// accepted one (or a hold of the pose) is flown instead.
  Envelope envelope{};
  /// The pack's capacity (remaining charge and the mAh failsafes); 0 = unknown.
  double battery_capacity_mah = 0.0;
};

struct LoopDevices {
  hal::ThrusterOutput* thrusters = nullptr;  ///< required
  hal::NavigationSource* nav = nullptr;      ///< truth mode
  hal::Imu* imu = nullptr;                   ///< sensors mode
  hal::DepthSensor* depth = nullptr;
  hal::Dvl* dvl = nullptr;
  hal::LeakSensor* leak = nullptr;
  hal::Magnetometer* mag = nullptr;          ///< sensors mode, optional: absolute heading (docs/magnetometer.md)
  hal::AuxOutput* aux = nullptr;  ///< lights and camera tilt (the vehicle program drives it, not the step)
  hal::PowerMonitor* power = nullptr;  ///< battery voltage and current (optional; docs/thrusters-and-power.md)
  /// Topside heartbeat time (monotonic ns of the loop clock), written by the link thread; null = no link failsafe.
  const std::atomic<int64_t>* heartbeat_ns = nullptr;
};

class Loop {
 public:
  static constexpr std::size_t kLogCapacity = 8192;

  /// The loop keeps its own copy of the allocator (it switches failure masks).
  Loop(const LoopConfig& cfg, const LoopDevices& dev, std::unique_ptr<ControllerSlot> controller,
       const control::Allocator& allocator, SetpointSource& setpoints, hal::Clock& stopwatch);

  /// Arm at the next step (waits while arm_blocker() names a reason; a thruster output that refuses is an
  /// arm_refused event with last_arm_refusal()).
  void request_arm() noexcept { arm_requested_ = true; }
  /// What keeps the loop from arming now (kNone: nothing; the thruster output may still refuse).
  [[nodiscard]] ArmRefusal arm_blocker() const noexcept;
  /// The last refusal by the thruster output (kNone after an arm) and its own detail ("" when none), e.g.
  /// "ESC index 3 used by nodes 23, 42".
  [[nodiscard]] ArmRefusal last_arm_refusal() const noexcept { return last_refusal_; }
  [[nodiscard]] const char* arm_refusal_detail() const noexcept { return refusal_detail_.data(); }
  void request_disarm() noexcept { disarm_requested_ = true; }
  /// A bench check of one thruster's direction while disarmed (MAV_CMD_DO_MOTOR_TEST): thruster 0…7 at
  /// command u (|u| ≤ kMaxMotorTestCommand, before the thruster's `reversed` flip, so + is thrust along its
  /// vehicle-file direction) for duration_s (≤ kMaxMotorTestS); only that thruster, the others neutral. Null
  /// when it starts (next step), else why not. An arm or disarm request, a failsafe or the time running out ends it.
  [[nodiscard]] const char* request_motor_test(int thruster, double u, double duration_s) noexcept;
  [[nodiscard]] bool motor_test_active() const noexcept { return test_s_ > 0.0; }
  static constexpr double kMaxMotorTestCommand = 0.5;  ///< out of the water a thruster is not cooled
  static constexpr double kMaxMotorTestS = 10.0;

  /// One control step at (deadline) time t_ns. consecutive_misses comes from the scheduler (supervisor input).
  void step(int64_t t_ns, uint32_t consecutive_misses = 0) noexcept;
  /// Thrusters neutral and disarmed: for every exit path.
  void shutdown() noexcept;

  [[nodiscard]] Mode mode() const noexcept { return mode_of(sup_); }
  [[nodiscard]] SupervisorState supervisor_state() const noexcept { return sup_; }
  [[nodiscard]] const control::VehicleState& state() const noexcept { return state_; }
  [[nodiscard]] const control::Setpoint& setpoint() const noexcept { return sp_; }
  [[nodiscard]] const control::AllocationResult& allocation() const noexcept { return alloc_; }
  /// This step's sensor samples (the last valid ones: the pilot link reports them as measured).
  [[nodiscard]] const SensorSamples& samples() const noexcept { return s_; }
  [[nodiscard]] LogRing<kLogCapacity>& log() noexcept { return log_; }
  [[nodiscard]] const EventLog<256>& events() const noexcept { return events_; }
  [[nodiscard]] const TimingStats& task_time(Task t) const noexcept {
    return task_stats_[static_cast<std::size_t>(t)];
  }
  [[nodiscard]] uint64_t task_overruns(Task t) const noexcept { return task_overruns_[static_cast<std::size_t>(t)]; }
  /// The last step's time of each task (the flight log's timing record).
  [[nodiscard]] double task_last_us(Task t) const noexcept { return task_last_us_[static_cast<std::size_t>(t)]; }
  /// The thruster output's own armed state (feedback, beside the supervisor's).
  [[nodiscard]] bool thrusters_armed() const noexcept { return dev_.thrusters->armed(); }
  [[nodiscard]] const char* controller_name() const noexcept { return controller_->name(); }
  [[nodiscard]] bool estimator_ready() const noexcept { return cal_.ready; }
  [[nodiscard]] double surface_pressure_pa() const noexcept { return cal_.surface_pa; }
  [[nodiscard]] FailsafeAction failsafe_action() const noexcept { return action_of(sup_); }
  [[nodiscard]] uint8_t failed_thrusters() const noexcept { return failed_mask_; }
  /// Thruster i's ESC telemetry from the thruster backend (invalid without one: PWM ESCs).
  [[nodiscard]] hal::EscTelemetry esc_telemetry(int thruster) const noexcept {
    return dev_.thrusters != nullptr ? dev_.thrusters->esc_telemetry(thruster) : hal::EscTelemetry{};
  }
  /// The battery monitor's state (present = false without a power monitor).
  [[nodiscard]] const BatteryState& battery() const noexcept { return battery_; }
  /// Sensors mode: the estimator's internals (magnetometer acceptance, gyro bias) for reports and tests.
  [[nodiscard]] const control::EstimatorState& estimator_state() const noexcept { return est_state_; }
  [[nodiscard]] const control::InsState& ins_state() const noexcept { return ins_state_; }
  /// The inertial filter runs when it is configured and a magnetometer is fitted: without one it could never
  /// drive (its heading has no reference), so the complementary filter alone estimates.
  [[nodiscard]] bool runs_inertial_filter() const noexcept {
    return cfg_.nav_filter == NavFilter::kIns && dev_.mag != nullptr;
  }
  /// The filter in use: magnetometer samples accepted and rejected, and the gyro bias estimate.
  /// The filter driving the estimate now: the inertial filter (true) or the complementary one.
  [[nodiscard]] bool inertial_navigation() const noexcept { return using_ins_; }
  [[nodiscard]] uint32_t mag_accepted() const noexcept {
    return using_ins_ ? ins_state_.mag_accepted : est_state_.mag_accepted;
  }
  [[nodiscard]] uint32_t mag_rejections() const noexcept {
    return using_ins_ ? ins_state_.mag_rejections : est_state_.mag_rejections;
  }
  [[nodiscard]] control::Vec3 gyro_bias() const noexcept {
    return using_ins_ ? ins_state_.gyro_bias : est_state_.gyro_bias;
  }

 private:
  void estimate(double dt_s) noexcept;
  /// Raise a failsafe with an action; the most severe action wins (disarm > surface > hold > warn).
  void trigger(FailsafeAction a, EventCode why, int32_t detail) noexcept;
  /// Moves the supervisor by its table and applies the row's effects.
  void apply(SupervisorEvent e, EventCode why = EventCode::kFailsafe) noexcept;
  void supervise(double dt_s) noexcept;
  /// The power monitor's sample → the battery state, the supply voltage of the output stage and the
  /// allocator's capacity, and the battery failsafe levels.
  void watch_power(double dt_s) noexcept;
  void apply_failsafe_setpoint() noexcept;
  // The stages of step() after the estimate.
  void select_setpoint() noexcept;
  void handle_requests(const control::ControlInput& in, uint32_t consecutive_misses) noexcept;
  /// The controller's wrench into out_ when the vehicle flies; returns whether it does.
  bool run_controller(const control::ControlInput& in) noexcept;
  void output(bool flying) noexcept;
  void log_step(int64_t step_start_ns) noexcept;
  void mark(Task t) noexcept;

  LoopConfig cfg_;
  LoopDevices dev_;
  std::unique_ptr<ControllerSlot> controller_;
  control::Allocator allocator_;
  SetpointSource& setpoints_;
  hal::Clock& stopwatch_;
  control::Estimator estimator_;
  control::EstimatorState est_state_{};
  control::InsFilter ins_;
  control::InsState ins_state_{};
  static constexpr double kInsRejoinS = 2.0;  ///< after a restart, the inertial filter converges this long first
  bool using_ins_ = false, ins_restart_pending_ = false;
  double ins_restart_t_s_ = -1e9;

  SupervisorState sup_ = SupervisorState::kDisarmed;
  bool arm_requested_ = false, disarm_requested_ = false;
  int test_thruster_ = 0;
  double test_u_ = 0.0, test_s_ = 0.0;  ///< motor test: command and time left (0: none)
  bool test_started_ = false;
  void end_motor_test(int why) noexcept;
  /// The thruster output refused arm(): an arm_refused event (detail: ArmRefusal, value: 1 for a motor test).
  void refuse_arm(hal::Status st, int motor_test) noexcept;
  ArmRefusal last_refusal_ = ArmRefusal::kNone;
  std::array<char, 64> refusal_detail_{};
  bool xy_hold_disabled_ = false;
  bool nonfinite_latched_ = false;
  int64_t last_t_ns_ = -1;
  double t_s_ = 0.0;

  // The sensor front end: this step's samples and the calibration at rest.
  SensorSamples s_{};
  Calibration cal_{};
  bool heading_valid_ = false;

  control::VehicleState state_{};
  control::Setpoint sp_{};
  uint8_t free_mask_ = 0;  ///< DoFs sp_ leaves uncontrolled (SetpointSource::free_mask), flown as τ_j = 0
  control::ControlOutput out_{};
  control::AllocationResult alloc_{};

  // Failsafe state.
  control::Vec6 fs_hold_eta_ = control::Vec6::Zero();
  bool leak_latched_ = false;
  double imu_bad_s_ = 0.0, depth_bad_s_ = 0.0, nav_bad_s_ = 0.0, crash_s_ = 0.0;
  double rate_s_ = 0.0, speed_s_ = 0.0, fault_s_ = 0.0;  ///< runaway timers; non-finite output while holding
  double gravity_s_ = 0.0;  ///< crash: the accelerometer's gravity disagrees with the estimated attitude
  bool runaway_ = false;
  control::Setpoint last_ok_sp_{};  ///< the last set-point inside the envelope
  bool have_ok_sp_ = false;
  EnvelopeViolation refused_ = EnvelopeViolation::kNone;  ///< logged once per refused run
  uint32_t imu_same_ = 0, depth_same_ = 0;
  std::array<double, 3> imu_prev_gyro_{};
  double depth_prev_pa_ = 0.0;
  bool imu_lost_ = false, depth_lost_ = false, nav_lost_ = false, depth_limit_ = false, crashed_ = false;
  bool link_lost_ = false, link_surfacing_ = false;
  uint8_t failed_mask_ = 0;
  BatteryState battery_{};
  /// The allocator's limits when the set-point source was last told of the capacity (watch_power).
  control::Vec8 reported_lo_ = control::Vec8::Zero(), reported_hi_ = control::Vec8::Zero();

  LogRing<kLogCapacity> log_;
  EventLog<256> events_;
  std::array<TimingStats, static_cast<std::size_t>(Task::kCount)> task_stats_{};
  std::array<uint64_t, static_cast<std::size_t>(Task::kCount)> task_overruns_{};
  std::array<double, static_cast<std::size_t>(Task::kCount)> task_last_us_{};
  int64_t mark_ns_ = 0;
};

}  // namespace firmware
