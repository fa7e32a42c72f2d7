#pragma once
/// The vehicle's set-point envelope (docs/failsafes.md, "Set-point envelope"): what any set-point source —
/// scenario, command channel, MAVLink targets, trajectory generator — may ask of the vehicle. One check, used
/// by the loop on every set-point it flies and by each source to give the sender its reason. Pure and
/// allocation-free.
#include <cstddef>
#include <cstdint>

#include "control/types.hpp"

namespace firmware {

/// Limits of the vehicle file's [envelope] table (config::parse_envelope).
struct Envelope {
  double min_depth_m = 0.0;       ///< z_d ≥ this (0: the surface)
  double max_depth_m = 100.0;     ///< z_d ≤ this (the vehicle's rated depth)
  double max_roll_rad = 0.7854;   ///< |φ_d| (45°)
  double max_pitch_rad = 0.7854;  ///< |θ_d| (45°; Euler angles are singular at 90°)
  double max_step_m = 100.0;   ///< |p_d − p| horizontal and vertical together, from the estimated position
  double max_speed_mps = 2.0;  ///< |(u_d, v_d, w_d)|
  double max_rate_radps = 2.0944;  ///< |(p_d, q_d, r_d)| (120°/s)
};

enum class EnvelopeViolation : uint8_t {
  kNone,
  kNonFinite,  ///< a field is NaN or infinite
  kAboveMinDepth,
  kBelowMaxDepth,
  kRoll,
  kPitch,
  kStep,
  kSpeed,
  kRate,
};
[[nodiscard]] const char* to_string(EnvelopeViolation v) noexcept;  ///< "above_min_depth", …

struct EnvelopeCheck {
  EnvelopeViolation violation = EnvelopeViolation::kNone;
  double value = 0.0;  ///< the offending value (m, rad, m/s, rad/s)
  double limit = 0.0;  ///< the limit it breaks
  [[nodiscard]] bool ok() const noexcept { return violation == EnvelopeViolation::kNone; }
};

/// The set-point against the envelope; `eta` is the estimated pose (for the step limit). The first violation
/// in the order of EnvelopeViolation.
[[nodiscard]] EnvelopeCheck check_setpoint(const control::Setpoint& sp, const control::Vec6& eta,
                                           const Envelope& e) noexcept;

/// "pitch 1.571 rad beyond 0.785": what was refused and why, for a reply or a STATUSTEXT (≤ 49 characters
/// fit a STATUSTEXT). Writes at most cap bytes, NUL-terminated; returns buf.
const char* describe(const EnvelopeCheck& c, char* buf, std::size_t cap) noexcept;

}  // namespace firmware
