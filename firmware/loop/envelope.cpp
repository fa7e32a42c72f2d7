#include "firmware/loop/envelope.hpp"

#include <cmath>
#include <cstdio>

namespace firmware {

const char* to_string(EnvelopeViolation v) noexcept {
  switch (v) {
    case EnvelopeViolation::kNone:
      return "none";
    case EnvelopeViolation::kNonFinite:
      return "non_finite";
    case EnvelopeViolation::kAboveMinDepth:
      return "above_min_depth";
    case EnvelopeViolation::kBelowMaxDepth:
      return "below_max_depth";
    case EnvelopeViolation::kRoll:
      return "roll";
    case EnvelopeViolation::kPitch:
      return "pitch";
    case EnvelopeViolation::kStep:
      return "step";
    case EnvelopeViolation::kSpeed:
      return "speed";
    case EnvelopeViolation::kRate:
      return "rate";
  }
  return "?";
}

EnvelopeCheck check_setpoint(const control::Setpoint& sp, const control::Vec6& eta,
                             const Envelope& e) noexcept {
  const auto bad = [](EnvelopeViolation v, double value, double limit) {
    return EnvelopeCheck{v, value, limit};
  };
  if (!sp.eta_d.allFinite() || !sp.nu_d.allFinite() || !sp.nu_dot_d.allFinite())
    return bad(EnvelopeViolation::kNonFinite, 0.0, 0.0);
  const double z = sp.eta_d(2);
  if (z < e.min_depth_m) return bad(EnvelopeViolation::kAboveMinDepth, z, e.min_depth_m);
  if (z > e.max_depth_m) return bad(EnvelopeViolation::kBelowMaxDepth, z, e.max_depth_m);
  const double roll = std::abs(control::wrap_angle(sp.eta_d(3)));
  if (roll > e.max_roll_rad) return bad(EnvelopeViolation::kRoll, sp.eta_d(3), e.max_roll_rad);
  const double pitch = std::abs(control::wrap_angle(sp.eta_d(4)));
  if (pitch > e.max_pitch_rad) return bad(EnvelopeViolation::kPitch, sp.eta_d(4), e.max_pitch_rad);
  // A pose estimate that is not finite gives no step to judge; the loop's own checks handle that estimate.
  if (eta.head<3>().allFinite()) {
    const control::Vec3 d = sp.eta_d.head<3>() - eta.head<3>();
    const double step = std::hypot(d(0), d(1), d(2));  // no overflow for a 1e308 set-point
    if (step > e.max_step_m) return bad(EnvelopeViolation::kStep, step, e.max_step_m);
  }
  const double speed = sp.nu_d.head<3>().norm();
  if (speed > e.max_speed_mps) return bad(EnvelopeViolation::kSpeed, speed, e.max_speed_mps);
  const double rate = sp.nu_d.tail<3>().norm();
  if (rate > e.max_rate_radps) return bad(EnvelopeViolation::kRate, rate, e.max_rate_radps);
  return {};
}

const char* describe(const EnvelopeCheck& c, char* buf, std::size_t cap) noexcept {
  if (cap == 0) return buf;
  const char* unit = "";
  switch (c.violation) {
    case EnvelopeViolation::kAboveMinDepth:
    case EnvelopeViolation::kBelowMaxDepth:
    case EnvelopeViolation::kStep:
      unit = "m";
      break;
    case EnvelopeViolation::kRoll:
    case EnvelopeViolation::kPitch:
      unit = "rad";
      break;
    case EnvelopeViolation::kSpeed:
      unit = "m/s";
      break;
    case EnvelopeViolation::kRate:
      unit = "rad/s";
      break;
    case EnvelopeViolation::kNone:
    case EnvelopeViolation::kNonFinite:
      std::snprintf(buf, cap, "%s", to_string(c.violation));
      return buf;
  }
  std::snprintf(buf, cap, "%s %.4g %s beyond %.4g", to_string(c.violation), c.value, unit, c.limit);
  return buf;
}

}  // namespace firmware
