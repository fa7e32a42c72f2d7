#pragma once
/// LQR and LQI set-point controllers in the loop (gains designed offline by `rov-design lqr`; nothing here
/// solves anything). Both are allocation-free and noexcept.
///
///   LQR: τ = g(η_d) + τ_ff − K_x δx,              δx = [Pᵀ(η − η_d); ν − ν_d]
///   LQI: τ = g(η_d) + τ_ff − K_x δx − K_ξ ξ,      ξ̇ = Pᵀ(η − η_d)   (frozen while the allocation saturates)
///   τ_ff = M ν̇_d + C_RB(ν_d)ν_d + C_A(ν_d)ν_d + D(ν_d)ν_d   (the model's force along a moving reference; 0 for
///          a set-point hold, so the report's set-point experiments are unchanged)
/// with angle errors wrapped to (−π, π] and P = diag(R_z(ψ_d), I): the position error in the set-point's
/// heading frame. The model is invariant to heading (ψ enters only through R_z in η̇ = J(η)ν), so A(ψ₀) = P
/// A(0) Pᵀ and B(ψ₀) = P B(0); K(0)·Pᵀ is then the exact design at ψ₀ and no gain schedule over heading is
/// needed. Roll and pitch do change A (restoring moments, J): the design point nearest to (φ_d, θ_d) is used.
#include "control/lqr/lqr_gains.hpp"
#include "control/model/model.hpp"
#include "control/types.hpp"
#include "control/vehicle_params.hpp"

namespace control {

/// Shared part of LQR and LQI: the error state and the trim.
class LqrCore {
 public:
  LqrCore(const LqrGains& gains, const VehicleParams& nominal) noexcept;
  [[nodiscard]] const LqrGains& gains() const noexcept { return gains_; }
  /// Index of the design point used by the last step.
  [[nodiscard]] int active_point() const noexcept { return active_; }

 protected:
  /// δx and the trim for this set-point; false when the input is not finite or attitude is not valid.
  bool error_state(const Setpoint& sp, const ControlInput& in, Vec12& dx) noexcept;
  /// τ_ff of a moving reference (zero when ν_d = ν̇_d = 0).
  [[nodiscard]] Wrench feed_forward(const Setpoint& sp) const noexcept;
  LqrGains gains_;
  Model model_;
  int active_ = 0;
  Vec6 cached_eta_d_ = Vec6::Constant(std::numeric_limits<double>::quiet_NaN());
  Wrench trim_ = Wrench::Zero();
  double cos_psi_d_ = 1.0, sin_psi_d_ = 0.0;
};

class Lqr : public LqrCore {
 public:
  using LqrCore::LqrCore;
  [[nodiscard]] ControlOutput step(const Setpoint& sp, const ControlInput& in) noexcept;
  void reset() noexcept {}
};

class Lqi : public LqrCore {
 public:
  /// gains.has_lqi must be true; otherwise step() reports valid = false.
  using LqrCore::LqrCore;
  [[nodiscard]] ControlOutput step(const Setpoint& sp, const ControlInput& in) noexcept;
  void reset() noexcept { xi_.setZero(); }
  [[nodiscard]] const Vec6& integral() const noexcept { return xi_; }

 private:
  Vec6 xi_ = Vec6::Zero();
};

}  // namespace control
