#include "control/pid/pid_core.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "control/model/kinematics.hpp"

namespace control {

BodyErrorMap body_error_map(const Vec6& eta) noexcept {
  // Same formulas as rotation_zyx() and euler_rate_map(), with each sine/cosine evaluated once: this runs
  // every control step.
  BodyErrorMap m;
  const double sphi = std::sin(eta(3)), cphi = std::cos(eta(3));
  const double sth = std::sin(eta(4)), cth = std::cos(eta(4));
  const double spsi = std::sin(eta(5)), cpsi = std::cos(eta(5));
  m.r << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
      spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,     //
      -sth, cth * sphi, cth * cphi;
  double cth_t = cth, sth_t = sth;
  constexpr double kPole = std::numbers::pi / 2.0 - kGimbalMarginRad;
  if (std::abs(eta(4)) > kPole) {
    m.singular = true;
    const double th = std::copysign(kPole, eta(4));
    cth_t = std::cos(th);
    sth_t = std::sin(th);
  }
  const double tth = sth_t / cth_t;
  m.t << 1.0, sphi * tth, cphi * tth,  //
      0.0, cphi, -sphi,                //
      0.0, sphi / cth_t, cphi / cth_t;
  return m;
}

Vec6 to_body(const BodyErrorMap& m, const Vec6& e_world) noexcept {
  Vec6 e_b;
  e_b.head<3>() = m.r.transpose() * e_world.head<3>();
  e_b.tail<3>() = m.t.transpose() * e_world.tail<3>();
  return e_b;
}

Vec6 world_error(const Vec6& eta_d, const Vec6& eta) noexcept {
  Vec6 e = eta_d - eta;
  for (int i = 3; i < 6; ++i) e(i) = wrap_angle(e(i));
  return e;
}

Vec6 clamp_integral(const PidGains& g, const Vec6& integral) noexcept {
  Vec6 out;
  for (int i = 0; i < kDof; ++i) {
    const double lim = g.integrator_limit(i);
    out(i) = g.ki(i) > 0.0 ? std::clamp(integral(i), -lim, lim) : 0.0;
  }
  return out;
}

PidTerms pid_core_step(const PidGains& g, const BodyErrorMap& map, const Vec6& e_world, const Vec6& eta,
                       const Vec6& nu_d, double dt_s, bool saturated, PidCoreState& s) noexcept {
  PidTerms out;
  out.e_b = to_body(map, e_world);
  if (s.primed) {
    // The previous error, on the branch of the angles closest to the present one (no 2π jump when the vehicle
    // or the error crosses ±π).
    Vec6 e_prev;
    if (g.derivative_source == DerivativeSource::kMeasurement) {
      // The present set-point applied to the previous state: only the vehicle's motion counts.
      e_prev.head<3>() = e_world.head<3>() + (eta.head<3>() - s.prev_eta.head<3>());
      for (int i = 3; i < 6; ++i) e_prev(i) = e_world(i) + wrap_angle(eta(i) - s.prev_eta(i));
    } else {
      e_prev.head<3>() = s.prev_e_world.head<3>();
      for (int i = 3; i < 6; ++i) e_prev(i) = e_world(i) + wrap_angle(s.prev_e_world(i) - e_world(i));
    }
    Vec6 raw = (out.e_b - to_body(s.prev_map, e_prev)) / dt_s;
    if (g.derivative_source == DerivativeSource::kMeasurement) {
      // The set-point's planned motion η̇_d ≈ J(η)ν_d belongs to ė_b (else D brakes a tracked trajectory);
      // only its jumps are left out.
      raw.head<3>() += nu_d.head<3>();  // RᵀR = I
      raw.tail<3>() += map.t.transpose() * (map.t * nu_d.tail<3>());
    }
    if (dt_s != s.alpha_dt_s) {
      s.alpha = g.derivative_cutoff_hz > 0.0
                    ? 1.0 - std::exp(-2.0 * std::numbers::pi * g.derivative_cutoff_hz * dt_s)
                    : 1.0;
      s.alpha_dt_s = dt_s;
    }
    s.derivative += s.alpha * (raw - s.derivative);
  } else {
    s.derivative.setZero();
    s.primed = true;
  }
  // Anti-windup: while the thrusters could not deliver the last wrench, more integral only winds up.
  if (!saturated) s.integral = clamp_integral(g, s.integral + g.ki.cwiseProduct(out.e_b) * dt_s);
  out.tau = g.kp.cwiseProduct(out.e_b) + s.integral + g.kd.cwiseProduct(s.derivative);
  s.prev_eta = eta;
  s.prev_e_world = e_world;
  s.prev_map = map;
  return out;
}

void pid_core_reset(PidCoreState& s, const BodyErrorMap& map, const Vec6& e_world, const Vec6& eta,
                    const Vec6& integral) noexcept {
  s.integral = integral;
  s.derivative.setZero();
  s.prev_eta = eta;
  s.prev_e_world = e_world;
  s.prev_map = map;
  // The next step is usually this same sample: it takes ė_b = 0 (not the feed-forward rate alone) and primes.
  s.primed = false;
}

bool input_usable(const ControlInput& in, const Setpoint& sp) noexcept {
  return std::isfinite(in.dt_s) && in.dt_s > 0.0 && in.state.eta.allFinite() && in.state.nu.allFinite() &&
         in.current_ned_mps.allFinite() && sp.eta_d.allFinite() && sp.nu_d.allFinite() &&
         sp.nu_dot_d.allFinite();
}

}  // namespace control
