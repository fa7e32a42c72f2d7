#include "control/pid/pid_linear.hpp"

namespace control {

PidLinearParams report_pid_linear_params() noexcept {
  PidLinearParams p;
  p.pid.kp << 3, 3, 3, 4, 4, 2;
  p.pid.ki << 0.2, 0.2, 0.2, 0.3, 0.3, 0.1;
  p.pid.kd << 2.5, 2.5, 0.5, 0.5, 1, 0.5;
  p.pid.derivative_cutoff_hz = 5.0;
  p.pid.derivative_source = DerivativeSource::kMeasurement;
  p.pid.integrator_limit << 20, 20, 20, 5, 5, 5;
  return p;
}

ControlOutput PidLinear::step(const ControlInput& in, const Setpoint& sp, State& s) const noexcept {
  ControlOutput out;
  if (!input_usable(in, sp)) {
    out.valid = false;
    return out;
  }
  const Vec6& eta = in.state.eta;
  const BodyErrorMap map = body_error_map(eta);
  const PidTerms t =
      pid_core_step(p_.pid, map, world_error(sp.eta_d, eta), eta, sp.nu_d, in.dt_s, in.saturated, s.core);
  s.e_b = t.e_b;
  s.tau = t.tau;
  out.tau = t.tau;
  return out;
}

void PidLinear::reset(State& s, const ControlInput& in, const Setpoint& sp) const noexcept {
  s = State{};
  if (!input_usable(in, sp)) return;  // unprimed: the first usable step starts without a D kick
  const BodyErrorMap map = body_error_map(in.state.eta);
  const Vec6 e = world_error(sp.eta_d, in.state.eta);
  pid_core_reset(s.core, map, e, in.state.eta, Vec6::Zero());
  s.e_b = to_body(map, e);
}

void PidLinear::reset_bumpless(State& s, const ControlInput& in, const Setpoint& sp,
                               const Wrench& tau_prev) const noexcept {
  reset(s, in, sp);
  if (!input_usable(in, sp) || !tau_prev.allFinite()) return;
  s.core.integral = clamp_integral(p_.pid, tau_prev - p_.pid.kp.cwiseProduct(s.e_b));
}

}  // namespace control
