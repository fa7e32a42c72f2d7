#pragma once
/// Fossen's 6-DoF vehicle model (Fossen 2011, ch. 6–8):
///   M ν̇ + C_RB(ν)ν + C_A(ν_r)ν_r + D(ν_r)ν_r + g(η) = τ,   η̇ = J(η)ν,   ν_r = ν − ν_c.
/// All members are fixed-size and noexcept; building a Model is the only place M is inverted.
#include "control/model/kinematics.hpp"
#include "control/types.hpp"
#include "control/vehicle_params.hpp"

namespace control {

/// Thruster configuration matrix T (6×8): column i = [eᵢ; rᵢ × eᵢ]. τ = T·f with f the thrust of each thruster (N).
[[nodiscard]] Mat68 thruster_matrix(const VehicleParams& p) noexcept;

/// Fossen's m2c: the Coriolis–centripetal matrix of a symmetric 6×6 mass matrix (Fossen 2011 eq. 3.46, 6.43).
[[nodiscard]] Mat6 coriolis_from_mass(const Mat6& m, const Vec6& nu) noexcept;
/// C(ν)ν of the same construction without forming C: [−(M₁₁ν₁+M₁₂ν₂)×ν₂; −(M₁₁ν₁+M₁₂ν₂)×ν₁ − (M₂₁ν₁+M₂₂ν₂)×ν₂].
[[nodiscard]] Vec6 coriolis_force(const Mat6& m_sym, const Vec6& nu) noexcept;
/// coriolis_force of the diagonal mass matrix diag(m) (the added mass): M ν as six products instead of a 6×6
/// product of mostly zeros, the same values.
[[nodiscard]] Vec6 coriolis_force_diagonal(const Vec6& m_diag, const Vec6& nu) noexcept;

/// State derivative of the full model (η̇, ν̇), with the trigonometry of η evaluated once.
struct StateDerivative {
  Vec6 eta_dot;
  Vec6 nu_dot;
  bool singular = false;  ///< θ at ±90°: η̇'s Euler rates are computed with θ clamped off the pole
};

class Model {
 public:
  explicit Model(const VehicleParams& p) noexcept;

  [[nodiscard]] const VehicleParams& params() const noexcept { return p_; }
  [[nodiscard]] const Mat6& M_rb() const noexcept { return m_rb_; }
  [[nodiscard]] const Mat6& M_a() const noexcept { return m_a_; }
  [[nodiscard]] const Mat6& M() const noexcept { return m_; }
  [[nodiscard]] const Mat6& M_inv() const noexcept { return m_inv_; }
  [[nodiscard]] const Mat68& T() const noexcept { return t_; }

  [[nodiscard]] Mat6 C_rb(const Vec6& nu) const noexcept { return coriolis_from_mass(m_rb_, nu); }
  [[nodiscard]] Mat6 C_a(const Vec6& nu_r) const noexcept { return coriolis_from_mass(m_a_, nu_r); }
  /// D(ν_r) = D_l + diag(D_q ⊙ |ν_r|).
  [[nodiscard]] Mat6 D(const Vec6& nu_r) const noexcept;
  /// D(ν_r)ν_r without forming the matrix.
  [[nodiscard]] Vec6 damping_force(const Vec6& nu_r) const noexcept;
  /// Restoring forces g(η) (Fossen 2011 eq. 4.6).
  [[nodiscard]] Vec6 g(const Vec6& eta) const noexcept;

  /// ν_c in the body frame for an irrotational world-frame (NED) current v_c.
  [[nodiscard]] static Vec6 current_in_body(const Vec6& eta, const Vec3& current_ned_mps) noexcept;

  /// ν̇ = M⁻¹(τ − C_RB(ν)ν − C_A(ν_r)ν_r − D(ν_r)ν_r − g(η)).
  [[nodiscard]] Vec6 nu_dot(const Vec6& eta, const Vec6& nu, const Wrench& tau,
                            const Vec3& current_ned_mps = Vec3::Zero()) const noexcept;
  /// (η̇, ν̇) in one pass: what the plant integrates.
  [[nodiscard]] StateDerivative derivative(const Vec6& eta, const Vec6& nu, const Wrench& tau,
                                           const Vec3& current_ned_mps) const noexcept;

 private:
  [[nodiscard]] Vec6 g_trig(double sphi, double cphi, double sth, double cth) const noexcept;
  VehicleParams p_;
  Mat6 m_rb_, m_a_, m_, m_inv_;
  Mat68 t_;
};

}  // namespace control
