#pragma once
/// Linearisation of Fossen's model about an operating point, for LQR/LQI design (offline; not on the loop
/// path).
///
///   x = [η; ν] (12), input τ (6):  ẋ = f(x, τ) = [J(η)ν; M⁻¹(τ − C(ν)ν − D(ν)ν − g(η))]
///   about η₀, ν₀ = 0, τ₀ = g(η₀) (the trim that holds η₀):  δẋ = A δx + B δτ.
/// At ν₀ = 0 the Coriolis and quadratic-damping terms are second order, so analytically
///   A = [0  J(η₀); −M⁻¹ ∂g/∂η(η₀)  −M⁻¹ D_l],  B = [0; M⁻¹].
#include "control/model/model.hpp"
#include "control/types.hpp"

namespace control {

using Mat12x6 = Eigen::Matrix<double, 12, 6>;

struct Linearization {
  Mat12 a = Mat12::Zero();
  Mat12x6 b = Mat12x6::Zero();
  Wrench tau0 = Wrench::Zero();  ///< trim τ₀ = g(η₀)
};

/// ∂g/∂η at η (only φ and θ enter g).
[[nodiscard]] Mat6 restoring_jacobian(const Model& m, const Vec6& eta) noexcept;

/// Closed-form A, B at (η₀, ν₀ = 0), no current.
[[nodiscard]] Linearization linearize_analytic(const Model& m, const Vec6& eta0) noexcept;

/// Central differences of the full nonlinear f at (η₀, ν₀, τ₀ = g(η₀)) with step h (per state/input).
/// Valid for any ν₀ and current; used to check the closed form.
[[nodiscard]] Linearization linearize_numeric(const Model& m, const Vec6& eta0,
                                              const Vec6& nu0 = Vec6::Zero(),
                                              const Vec3& current_ned_mps = Vec3::Zero(),
                                              double h = 1e-7) noexcept;

/// x ↦ f(x, τ) of the full nonlinear model (η̇ from J(η)ν, ν̇ from Model::nu_dot).
[[nodiscard]] Vec12 state_derivative(const Model& m, const Vec12& x, const Wrench& tau,
                                     const Vec3& current_ned_mps = Vec3::Zero()) noexcept;

}  // namespace control
