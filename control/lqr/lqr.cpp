#include "control/lqr/lqr.hpp"

#include <cmath>

namespace control {

LqrCore::LqrCore(const LqrGains& gains, const VehicleParams& nominal) noexcept
    : gains_(gains), model_(nominal) {
  if (gains_.count < 1 || gains_.count > kMaxLqrDesignPoints) gains_.count = 0;
}

bool LqrCore::error_state(const Setpoint& sp, const ControlInput& in, Vec12& dx) noexcept {
  const VehicleState& st = in.state;
  if (gains_.count == 0 || !st.health.attitude_valid || !st.eta.allFinite() || !st.nu.allFinite() ||
      !sp.eta_d.allFinite() || !sp.nu_d.allFinite() || !sp.nu_dot_d.allFinite())
    return false;
  if (!(sp.eta_d == cached_eta_d_)) {
    // Set-points change rarely: trim, heading rotation and design point only when they do.
    cached_eta_d_ = sp.eta_d;
    trim_ = model_.g(sp.eta_d);
    cos_psi_d_ = std::cos(sp.eta_d(kYaw));
    sin_psi_d_ = std::sin(sp.eta_d(kYaw));
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < gains_.count; ++i) {
      const auto& p = gains_.points[static_cast<std::size_t>(i)];
      const double d =
          std::hypot(wrap_angle(sp.eta_d(kRoll) - p.roll_rad), wrap_angle(sp.eta_d(kPitch) - p.pitch_rad));
      if (d < best) {
        best = d;
        active_ = i;
      }
    }
  }
  const Vec6 e = st.eta - sp.eta_d;
  // World position error into the set-point's heading frame: R_z(ψ_d)ᵀ e.
  dx(0) = cos_psi_d_ * e(0) + sin_psi_d_ * e(1);
  dx(1) = -sin_psi_d_ * e(0) + cos_psi_d_ * e(1);
  dx(2) = e(2);
  for (int i = 3; i < 6; ++i) dx(i) = wrap_angle(e(i));
  dx.tail<6>() = st.nu - sp.nu_d;
  // Without a horizontal position (no DVL fix) or velocity, hold what is known and leave the rest free.
  if (!st.health.xy_valid) dx.head<2>().setZero();
  if (!st.health.depth_valid) dx(2) = 0.0;
  if (!st.health.velocity_valid) dx.segment<2>(6).setZero();
  return true;
}

Wrench LqrCore::feed_forward(const Setpoint& sp) const noexcept {
  if (sp.nu_d.isZero(0.0) && sp.nu_dot_d.isZero(0.0)) return Wrench::Zero();
  // Inverse dynamics along the reference (no current: the integral and feedback take what the model misses).
  return model_.M() * sp.nu_dot_d + coriolis_force(model_.M_rb(), sp.nu_d) +
         coriolis_force_diagonal(model_.params().added_mass, sp.nu_d) + model_.damping_force(sp.nu_d);
}

ControlOutput Lqr::step(const Setpoint& sp, const ControlInput& in) noexcept {
  ControlOutput out;
  Vec12 dx;
  if (!error_state(sp, in, dx)) {
    out.valid = false;
    return out;
  }
  out.tau = trim_ + feed_forward(sp) - gains_.points[static_cast<std::size_t>(active_)].k * dx;
  return out;
}

ControlOutput Lqi::step(const Setpoint& sp, const ControlInput& in) noexcept {
  ControlOutput out;
  Vec12 dx;
  const double c_old = cos_psi_d_, s_old = sin_psi_d_;
  if (!gains_.has_lqi || !(in.dt_s >= 0.0) || !std::isfinite(in.dt_s) || !error_state(sp, in, dx)) {
    out.valid = false;
    return out;
  }
  if (c_old != cos_psi_d_ || s_old != sin_psi_d_) {
    // New heading set-point: carry the horizontal integral over into the new heading frame.
    const double c = cos_psi_d_ * c_old + sin_psi_d_ * s_old;  // cos(ψ_new − ψ_old)
    const double s = sin_psi_d_ * c_old - cos_psi_d_ * s_old;  // sin(ψ_new − ψ_old)
    const double x = xi_(0), y = xi_(1);
    xi_(0) = c * x + s * y;
    xi_(1) = -s * x + c * y;
  }
  // Anti-windup: integrate only while the thrusters can still deliver (conditional integration), and clamp.
  if (!in.saturated) {
    xi_ += in.dt_s * dx.head<6>();
    xi_ = xi_.cwiseMax(-gains_.integral_limit).cwiseMin(gains_.integral_limit);
  }
  if (!in.state.health.xy_valid) xi_.head<2>().setZero();
  if (!in.state.health.depth_valid) xi_(2) = 0.0;
  const Mat6x18& k = gains_.points[static_cast<std::size_t>(active_)].k_lqi;
  out.tau = trim_ + feed_forward(sp) - k.leftCols<12>() * dx - k.rightCols<6>() * xi_;
  return out;
}

}  // namespace control
