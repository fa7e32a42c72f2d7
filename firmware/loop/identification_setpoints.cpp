#include "firmware/loop/identification_setpoints.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace firmware {

namespace {

constexpr double kTaper = 0.15;  ///< share of a chirp's length tapered in and out (Tukey window)

/// Raised-cosine step 0 → 1 over r seconds: value, its integral and its derivative at t.
void smooth_step(double t, double r, double& s, double& integral, double& ds) noexcept {
  if (t <= 0.0) {
    s = integral = ds = 0.0;
  } else if (t < r) {
    s = 0.5 * (1.0 - std::cos(std::numbers::pi * t / r));
    integral = 0.5 * (t - r / std::numbers::pi * std::sin(std::numbers::pi * t / r));
    ds = 0.5 * std::numbers::pi / r * std::sin(std::numbers::pi * t / r);
  } else {
    s = 1.0;
    integral = t - 0.5 * r;
    ds = 0.0;
  }
}

/// Smooth 0 → 1 over r seconds (the descent to the hold depth).
double blend(double t, double r) noexcept {
  if (t <= 0.0) return 0.0;
  if (t >= r) return 1.0;
  return 0.5 * (1.0 - std::cos(std::numbers::pi * t / r));
}

}  // namespace

void ExciteSegment::at(double t, double& pos, double& vel, double& acc) const noexcept {
  pos = vel = acc = 0.0;
  if (t < 0.0 || t > duration_s()) return;
  if (kind == ExciteKind::kFree) {
    // Tilt smoothly (raised cosine over ramp_s) and hold it; from ramp_s + hold_s the DoF is free.
    if (t >= ramp_s + hold_s) return;
    if (t >= ramp_s) {
      pos = amplitude;
      return;
    }
    pos = amplitude * 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp_s));
    vel = amplitude * 0.5 * std::numbers::pi / ramp_s * std::sin(std::numbers::pi * t / ramp_s);
    acc = amplitude * 0.5 * std::numbers::pi * std::numbers::pi / (ramp_s * ramp_s) *
          std::cos(std::numbers::pi * t / ramp_s);
    return;
  }
  if (kind == ExciteKind::kDoublet) {
    // v = V·(S(t) − 2·S(t − h) + S(t − 2h)): up to +V, through to −V, back to 0; the position returns to 0.
    const double offs[3] = {0.0, hold_s, 2 * hold_s}, w[3] = {1.0, -2.0, 1.0};
    for (int i = 0; i < 3; ++i) {
      double s = 0, in = 0, ds = 0;
      smooth_step(t - offs[i], ramp_s, s, in, ds);
      pos += w[i] * amplitude * in;
      vel += w[i] * amplitude * s;
      acc += w[i] * amplitude * ds;
    }
    return;
  }
  const double d = chirp_s, k = (f1_hz - f0_hz) / d, tw = kTaper * d;
  const double ph = 2 * std::numbers::pi * (f0_hz * t + 0.5 * k * t * t),
               dph = 2 * std::numbers::pi * (f0_hz + k * t), ddph = 2 * std::numbers::pi * k;
  double w = 1.0, dw = 0.0, ddw = 0.0;
  if (t < tw || t > d - tw) {
    const double s = t < tw ? t : d - t, sign = t < tw ? 1.0 : -1.0;
    w = 0.5 * (1.0 - std::cos(std::numbers::pi * s / tw));
    dw = sign * 0.5 * std::numbers::pi / tw * std::sin(std::numbers::pi * s / tw);
    ddw = 0.5 * std::numbers::pi * std::numbers::pi / (tw * tw) * std::cos(std::numbers::pi * s / tw);
  }
  const double sp = std::sin(ph), cp = std::cos(ph);
  pos = amplitude * w * sp;
  vel = amplitude * (dw * sp + w * dph * cp);
  acc = amplitude * (ddw * sp + 2 * dw * dph * cp + w * ddph * cp - w * dph * dph * sp);
}

double IdentPlan::schedule() noexcept {
  double t = start_s;
  for (std::size_t i = 0; i < n; ++i) {
    seg[i].t0_s = t;
    t += seg[i].duration_s() + gap_s;
  }
  return end_s();
}

bool IdentificationSetpoints::setpoint_at(double t_s, const control::VehicleState& state,
                                          control::Setpoint& out) noexcept {
  if (!started_) {
    started_ = true;
    t_start_s_ = t_s;
    start_ = state.eta;
  }
  const double t = t_s - t_start_s_;
  // The hold pose: where the manoeuvre started, level, at depth_m, reached smoothly between 30 % and 70 % of
  // the lead-in (after the sensors-mode calibration at rest, with time to settle before the first segment).
  control::Vec6 hold = start_;
  hold(3) = hold(4) = 0.0;
  hold(2) = std::max(hold(2), 0.0);  // a vehicle at the surface reads a few mm above it: hold at the surface
  if (plan_.depth_m >= 0.0)
    hold(2) += (plan_.depth_m - hold(2)) * blend(t - 0.3 * plan_.start_s, 0.4 * plan_.start_s);
  out = control::hold_setpoint(hold);
  free_mask_ = 0;
  for (std::size_t i = 0; i < plan_.n; ++i) {
    const ExciteSegment& s = plan_.seg[i];
    if (t < s.t0_s || t > s.t0_s + s.duration_s()) continue;
    if (s.free_at(t - s.t0_s)) {
      // Uncontrolled: the loop zeroes τ in this DoF; the set-point follows the estimate there so the
      // controller's other outputs and its integrator see no error in it.
      out.eta_d(s.dof) = state.eta(s.dof);
      out.nu_d(s.dof) = state.nu(s.dof);
      free_mask_ = static_cast<uint8_t>(1U << static_cast<unsigned>(s.dof));
      break;
    }
    double p = 0, v = 0, a = 0;
    s.at(t - s.t0_s, p, v, a);
    if (s.dof < 2) {
      // Along the body axis at the hold heading (held), so body and world offsets differ by the yaw only.
      const double c = std::cos(hold(5)), sn = std::sin(hold(5));
      const double bx = s.dof == 0 ? p : 0.0, by = s.dof == 1 ? p : 0.0;
      out.eta_d(0) += c * bx - sn * by;
      out.eta_d(1) += sn * bx + c * by;
    } else {
      out.eta_d(s.dof) += p;
    }
    // Single-axis motion about a level pose: the body rate is the Euler rate of the excited angle.
    out.nu_d(s.dof) = v;
    out.nu_dot_d(s.dof) = a;
    break;
  }
  return true;
}

}  // namespace firmware
