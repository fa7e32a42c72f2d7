#include "control/pid/pid_model_based.hpp"

namespace control {

PidModelBasedParams report_pid_model_based_params() noexcept {
  PidModelBasedParams p;
  p.pid.kp << 1, 1, 1.2, 0.3, 0.3, 0.3;
  p.pid.ki = Vec6::Constant(0.001);
  p.pid.kd << 0, 0, 0, 0.3, 0.3, 0.3;
  p.pid.derivative_cutoff_hz = 5.0;
  p.pid.derivative_source = DerivativeSource::kMeasurement;
  p.pid.integrator_limit << 20, 20, 20, 5, 5, 5;
  p.lambda_per_s = Vec6::Constant(0.5);
  return p;
}

PidModelBased::PidModelBased(const PidModelBasedParams& p, const VehicleParams& model_params) noexcept
    : p_(p), model_(model_params) {
  m_rb_sym_ = 0.5 * (model_.M_rb() + model_.M_rb().transpose());
  m_a_sym_ = 0.5 * (model_.M_a() + model_.M_a().transpose());
}

Wrench PidModelBased::model_force(const ControlInput& in, const Setpoint& sp, const BodyErrorMap& map,
                                  const Vec6& e_b) const noexcept {
  const Vec6& nu = in.state.nu;
  const Vec6 nu_ref = sp.nu_d + p_.lambda_per_s.cwiseProduct(e_b);
  const Vec6 nu_ref_dot = sp.nu_dot_d + p_.lambda_per_s.cwiseProduct(sp.nu_d - nu);
  Vec6 nu_ref_rel = nu_ref;
  nu_ref_rel.head<3>() -= map.r.transpose() * in.current_ned_mps;  // ν_c: irrotational current in body
  return model_.M() * nu_ref_dot + coriolis_force(m_rb_sym_, nu) + coriolis_force(m_a_sym_, nu_ref_rel) +
         model_.damping_force(nu_ref_rel) + model_.g(in.state.eta);
}

ControlOutput PidModelBased::step(const ControlInput& in, const Setpoint& sp, State& s) const noexcept {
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
  s.tau_pid = t.tau;
  s.tau_model = model_force(in, sp, map, t.e_b);
  out.tau = s.tau_model + s.tau_pid;
  return out;
}

void PidModelBased::reset(State& s, const ControlInput& in, const Setpoint& sp) const noexcept {
  s = State{};
  if (!input_usable(in, sp)) return;
  const BodyErrorMap map = body_error_map(in.state.eta);
  const Vec6 e = world_error(sp.eta_d, in.state.eta);
  pid_core_reset(s.core, map, e, in.state.eta, Vec6::Zero());
  s.e_b = to_body(map, e);
}

void PidModelBased::reset_bumpless(State& s, const ControlInput& in, const Setpoint& sp,
                                   const Wrench& tau_prev) const noexcept {
  reset(s, in, sp);
  if (!input_usable(in, sp) || !tau_prev.allFinite()) return;
  const BodyErrorMap map = body_error_map(in.state.eta);
  const Wrench tau_m = model_force(in, sp, map, s.e_b);
  s.core.integral = clamp_integral(p_.pid, tau_prev - tau_m - p_.pid.kp.cwiseProduct(s.e_b));
}

}  // namespace control
