#include "host_sim/plant.hpp"

#include <algorithm>
#include <cmath>

#include "control/allocation/allocator.hpp"

namespace host_sim {

using control::Vec6;

Plant::Plant(const control::VehicleParams& truth, double dt_s) noexcept : model_(truth), dt_s_(dt_s) {
  set_truth(truth);
  if (truth.has_battery) pack_.emplace(truth.battery);
}

void Plant::set_truth(const control::VehicleParams& truth) noexcept {
  model_ = control::Model(truth);
  const control::ThrusterScale s = control::thruster_scale(truth);
  sign_ = s.sign;
  max_n_ = s.max_thrust_n;
  t200_ = truth.thruster_type == thrusters::ThrusterType::kT200;
  const double tc = truth.thruster_time_constant_s;
  lag_alpha_ = tc > 0.0 ? 1.0 - std::exp(-dt_s_ / tc) : 1.0;
}

void Plant::set_state(const Vec6& eta, const Vec6& nu) noexcept {
  s_.eta = eta;
  s_.nu = nu;
}

void Plant::set_commands(const control::ThrusterCommands& u) noexcept {
  const double v = supply_v();
  // The thruster model (thrusters::command_thrust_n): a linear thruster's force now; a T200's pulse from the
  // ideal output stage, its force from the table at each step's voltage (step).
  constexpr auto kLinear = thrusters::ThrusterType::kLinear;
  for (int i = 0; i < control::kThrusters; ++i) {
    thrust_cmd_n_(i) = sign_(i) * thrusters::command_thrust_n(kLinear, u(i), max_n_(i), v);
    if (t200_) pulse_us_[static_cast<std::size_t>(i)] = thrusters::command_pulse_us(u(i), max_n_(i), v);
  }
}

void Plant::set_pulses_us(const std::array<double, control::kThrusters>& us) noexcept {
  for (std::size_t i = 0; i < us.size(); ++i)
    pulse_us_[i] = std::isfinite(us[i]) ? us[i] : thrusters::kT200NeutralUs;
}

void Plant::set_pack(const std::optional<power::PackParams>& p) noexcept {
  if (p) {
    pack_.emplace(*p);
  } else {
    pack_.reset();
  }
}

void Plant::step() noexcept {
  if (t200_) {
    // Thrust and current at the supply voltage the ESCs see now (the pack's terminal voltage at the last
    // step's load), then the pack gives up this step's charge.
    const double v = supply_v();
    double amps = 0.0;
    for (int i = 0; i < control::kThrusters; ++i) {
      const double us = pulse_us_[static_cast<std::size_t>(i)];
      thrust_cmd_n_(i) = sign_(i) * thrusters::t200_thrust_n(us, v);
      amps += thrusters::t200_current_a(us, v);
    }
    thruster_current_a_ = amps;
    if (pack_) pack_->step(amps + pack_->params().hotel_load_a, dt_s_);
  }
  // Thrust lag (the propeller's spin-up): exact discretisation of ḟ = (f_cmd − f)/T_c, then the wrench is held over the step.
  s_.thrust_n += lag_alpha_ * (thrust_cmd_n_ - s_.thrust_n);
  const control::Wrench tau = model_.T() * s_.thrust_n + tau_d_;
  const double buoyancy_n = model_.params().buoyancy_n;
  const auto f = [&](const Vec6& eta, const Vec6& nu, Vec6& eta_dot, Vec6& nu_dot) {
    control::Wrench t = tau;
    if (hull_height_m_ > 0.0 && eta(2) < 0.5 * hull_height_m_) {
      // Buoyancy lost above the surface acts downwards (NED +z) through the CB, expressed in body axes.
      const double dry = std::clamp(0.5 - eta(2) / hull_height_m_, 0.0, 1.0);
      const control::Vec3 f_body =
          control::rotation_zyx(eta(3), eta(4), eta(5)).transpose() * control::Vec3(0.0, 0.0, dry * buoyancy_n);
      t.head<3>() += f_body;
      t.tail<3>() += model_.params().cb_m.cross(f_body);
    }
    const control::StateDerivative d = model_.derivative(eta, nu, t, current_ned_);
    eta_dot = d.eta_dot;
    nu_dot = d.nu_dot;
  };
  const double h = dt_s_;
  Vec6 k1e, k1n, k2e, k2n, k3e, k3n, k4e, k4n;
  f(s_.eta, s_.nu, k1e, k1n);
  f(s_.eta + 0.5 * h * k1e, s_.nu + 0.5 * h * k1n, k2e, k2n);
  f(s_.eta + 0.5 * h * k2e, s_.nu + 0.5 * h * k2n, k3e, k3n);
  f(s_.eta + h * k3e, s_.nu + h * k3n, k4e, k4n);
  nu_dot_ = k1n;
  s_.eta += (h / 6.0) * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
  s_.nu += (h / 6.0) * (k1n + 2.0 * k2n + 2.0 * k3n + k4n);
  // Keep Euler angles φ, ψ in (−π, π]; θ stays in [−π/2, π/2] by the kinematics.
  s_.eta(3) = control::wrap_angle(s_.eta(3));
  s_.eta(5) = control::wrap_angle(s_.eta(5));
  s_.t_s += h;
}

}  // namespace host_sim
