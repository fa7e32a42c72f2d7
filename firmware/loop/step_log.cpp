#include "firmware/loop/step_log.hpp"

#include "firmware/loop/loop.hpp"

namespace firmware {

namespace {
template <class V>
void put(float* dst, const V& v, int n) noexcept {
  for (int i = 0; i < n; ++i) dst[i] = static_cast<float>(v[i]);
}
}  // namespace

void StepLogger::events_and_mode(const Loop& loop, uint8_t flight_mode, double t_s) noexcept {
  const auto& ev = loop.events();
  for (; events_logged_ < ev.size(); ++events_logged_) {
    const Event& e = ev[events_logged_];
    flightlog::EventRecord er{};
    er.t_s = e.t_s;
    er.code = static_cast<uint8_t>(e.code);
    er.detail = e.detail;
    er.value = e.value;
    (void)q_.push(er);
  }
  const auto mode = static_cast<uint8_t>(loop.mode());
  const auto sup = static_cast<uint8_t>(loop.supervisor_state());
  if (!have_mode_ || mode != mode_ || sup != supervisor_ || flight_mode != flight_mode_) {
    const bool disarmed_now = have_mode_ && mode_ != static_cast<uint8_t>(Mode::kDisarmed) &&
                              mode == static_cast<uint8_t>(Mode::kDisarmed);
    have_mode_ = true;
    mode_ = mode;
    supervisor_ = sup;
    flight_mode_ = flight_mode;
    flightlog::ModeRecord m{};
    m.t_s = t_s;
    m.mode = mode;
    m.supervisor = sup;
    m.flight_mode = flight_mode;
    (void)q_.push(m);
    if (disarmed_now) q_.request_flush();  // a disarm is where a pilot expects the log to be on disk
  }
}

void StepLogger::log_step(const Loop& loop, const LogRecord& r, uint8_t flight_mode,
                          const StepTiming& timing) noexcept {
  const double t = r.t_s;
  flightlog::StateRecord s{};
  s.t_s = t;
  put(s.eta, r.eta, 6);
  put(s.nu, r.nu, 6);
  put(s.eta_d, r.eta_d, 6);
  put(s.nu_d, loop.setpoint().nu_d, 6);
  put(s.tau, r.tau, 6);
  put(s.cmd, r.u, 8);
  s.mode = r.mode;
  s.supervisor = static_cast<uint8_t>(loop.supervisor_state());
  s.saturated = r.saturated ? 1 : 0;
  s.failed_mask = loop.failed_thrusters();
  s.thrusters_armed = loop.thrusters_armed() ? 1 : 0;
  (void)q_.push(s);

  flightlog::TimingRecord tr{};
  tr.t_s = t;
  tr.step_us = static_cast<float>(timing.step_us);
  tr.jitter_us = static_cast<float>(timing.jitter_us);
  for (int k = 0; k < static_cast<int>(Task::kCount); ++k)
    tr.task_us[k] = static_cast<float>(loop.task_last_us(static_cast<Task>(k)));
  tr.consecutive_misses = timing.consecutive_misses;
  tr.deadline_misses = static_cast<uint32_t>(timing.deadline_misses);
  (void)q_.push(tr);

  const SensorSamples& x = loop.samples();
  if (x.imu_fresh) {
    flightlog::ImuRecord m{};
    m.t_s = t;
    m.timestamp_ns = x.imu.timestamp_ns;
    put(m.gyro_radps, x.imu.gyro_radps, 3);
    put(m.accel_mps2, x.imu.accel_mps2, 3);
    m.temperature_c = static_cast<float>(x.imu.temperature_c);
    m.valid = x.imu.valid ? 1 : 0;
    (void)q_.push(m);
  }
  if (x.depth_fresh) {
    flightlog::DepthRecord m{};
    m.t_s = t;
    m.timestamp_ns = x.depth.timestamp_ns;
    m.pressure_pa = static_cast<float>(x.depth.pressure_pa);
    m.temperature_c = static_cast<float>(x.depth.temperature_c);
    m.valid = x.depth.valid ? 1 : 0;
    (void)q_.push(m);
  }
  if (x.dvl_fresh && x.dvl.timestamp_ns != dvl_ts_) {
    dvl_ts_ = x.dvl.timestamp_ns;
    flightlog::DvlRecord m{};
    m.t_s = t;
    m.timestamp_ns = x.dvl.timestamp_ns;
    put(m.velocity_mps, x.dvl.velocity_mps, 3);
    m.figure_of_merit = static_cast<float>(x.dvl.figure_of_merit);
    m.altitude_m = static_cast<float>(x.dvl.altitude_m);
    m.velocity_valid = x.dvl.velocity_valid ? 1 : 0;
    (void)q_.push(m);
  }
  if (x.mag_fresh && x.mag.timestamp_ns != mag_ts_) {
    mag_ts_ = x.mag.timestamp_ns;
    flightlog::MagRecord m{};
    m.t_s = t;
    m.timestamp_ns = x.mag.timestamp_ns;
    put(m.field_ut, x.mag.field_ut, 3);
    m.temperature_c = static_cast<float>(x.mag.temperature_c);
    m.valid = x.mag.valid ? 1 : 0;
    (void)q_.push(m);
  }
  if (x.nav_fresh && x.nav.timestamp_ns != nav_ts_) {
    nav_ts_ = x.nav.timestamp_ns;
    flightlog::NavRecord m{};
    m.t_s = t;
    m.timestamp_ns = x.nav.timestamp_ns;
    put(m.eta, x.nav.eta, 6);
    put(m.nu, x.nav.nu, 6);
    m.valid = x.nav.valid ? 1 : 0;
    (void)q_.push(m);
  }
  // The battery monitor's state after each new power sample it used (the monitor's rate: 10 Hz on the
  // Power Sense Module), else once a second: valid = 0 and zeros without a monitor, the last values with
  // valid = 0 while its samples are missing.
  const BatteryState& bat = loop.battery();
  const bool new_sample = bat.present && bat.last_ns >= 0 && bat.last_ns != battery_ns_;
  if (new_sample || t >= next_battery_s_) {
    next_battery_s_ = t + 1.0;
    battery_ns_ = bat.last_ns;
    flightlog::BatteryRecord b{};
    b.t_s = t;
    if (bat.present) {
      b.voltage_v = static_cast<float>(bat.voltage_v);
      b.current_a = static_cast<float>(bat.current_a);
      b.consumed_mah = static_cast<float>(bat.consumed_mah);
      b.remaining_pct = static_cast<float>(bat.remaining_pct);
      b.valid = bat.valid ? 1 : 0;
    }
    (void)q_.push(b);
  }
  for (int i = 0; i < hal::kThrusterCount; ++i) {  // each new ESC report (none from PWM ESCs)
    const hal::EscTelemetry e = loop.esc_telemetry(i);
    auto& last = esc_reports_[static_cast<std::size_t>(i)];
    if (!e.valid || (last.logged && last.reports == e.reports)) continue;
    last.logged = true;
    last.reports = e.reports;
    flightlog::EscRecord m{};
    m.t_s = t;
    m.thruster = static_cast<uint8_t>(i + 1);
    m.node_id = e.node_id;
    m.voltage_v = e.voltage_v;
    m.current_a = e.current_a;
    m.temperature_c = e.temperature_c;
    m.rpm = e.rpm;
    m.power_rating_pct = e.power_rating_pct;
    m.error_count = e.error_count;
    m.reports = e.reports;
    (void)q_.push(m);
  }
  events_and_mode(loop, flight_mode, t);
}

void StepLogger::finish(const Loop& loop, uint8_t flight_mode, double t_s) noexcept {
  events_and_mode(loop, flight_mode, t_s);
  q_.request_flush();
}

}  // namespace firmware
