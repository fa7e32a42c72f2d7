#pragma once
/// What a magnetometer on the vehicle reads: the Earth field (strength, inclination, declination) rotated
/// into the body by the plant's attitude, plus an external disturbance (steel, thruster currents: a NED
/// vector from the fault timeline), distorted by the vehicle's iron, raw = A·b_body + hard_iron, and noise. A
/// is the soft-iron matrix (symmetric, near identity); `rov-design magcal` estimates hard_iron and S ≈ A⁻¹.
#include <random>

#include "control/types.hpp"

namespace host_sim {

struct MagFieldParams {
  double strength_ut = 50.0;
  double inclination_deg = 60.0;  ///< dip, positive down (northern hemisphere)
  double declination_deg = 0.0;   ///< magnetic north east of true north
  control::Vec3 hard_iron_ut = control::Vec3::Zero();
  control::Mat3 soft_iron = control::Mat3::Identity();  ///< A: raw = A·b + hard_iron
  double noise_std_ut = 0.2;
  double rate_hz = 50.0;  ///< ideal sim magnetometer output rate
};

/// The Earth field in NED (µT).
[[nodiscard]] control::Vec3 earth_field_ned_ut(const MagFieldParams& p) noexcept;

/// Raw body-axis reading for an attitude (φ, θ, ψ) and an external disturbance in NED; noise drawn from `rng`
/// when given.
[[nodiscard]] control::Vec3 raw_field_ut(const MagFieldParams& p, double phi, double theta, double psi,
                                         const control::Vec3& disturbance_ned_ut,
                                         std::mt19937_64* rng) noexcept;

}  // namespace host_sim
