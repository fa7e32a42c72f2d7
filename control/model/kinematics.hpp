#pragma once
/// Kinematics η̇ = J(η)ν (Fossen 2011, "Handbook of Marine Craft Hydrodynamics and Motion Control", ch. 2):
/// R_zyx(φ,θ,ψ) rotates body vectors into NED; T_Θ(φ,θ) maps body rates [p q r] to Euler rates.
#include "control/types.hpp"

namespace control {

/// S(a) with S(a)b = a × b.
[[nodiscard]] Mat3 skew(const Vec3& a) noexcept;

/// R_b^n (Fossen 2011 eq. 2.18): body → NED.
[[nodiscard]] Mat3 rotation_zyx(double phi, double theta, double psi) noexcept;

/// |θ| closer than this to π/2 is the Euler singularity: T_Θ is not defined there.
inline constexpr double kGimbalMarginRad = 1e-3;

struct EulerRateMap {
  Mat3 t = Mat3::Identity();
  bool singular = false;  ///< θ within kGimbalMarginRad of ±90°: t is computed with θ clamped off the pole
};

/// T_Θ (Fossen 2011 eq. 2.28). Near θ = ±90° reports `singular` instead of dividing by cos θ ≈ 0.
[[nodiscard]] EulerRateMap euler_rate_map(double phi, double theta) noexcept;

struct Jacobian {
  Mat6 j = Mat6::Identity();
  bool singular = false;
};

/// J(η) = diag(R_zyx, T_Θ) (Fossen 2011 eq. 2.40).
[[nodiscard]] Jacobian jacobian(const Vec6& eta) noexcept;

}  // namespace control
