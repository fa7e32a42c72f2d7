#pragma once
/// The report's nonlinear model-based PID ("Non-Linear Model"): a predictive force from the controller's own
/// copy of Fossen's model, evaluated on a virtual reference velocity, plus the corrective PID of
/// pid_core.hpp:
///   ν_ρ  = ν_d + Λ e_b                     (virtual reference, body frame)
///   ν̇_ρ  = ν̇_d + Λ (ν_d − ν)               (its derivative with ė_b ≈ ν_d − ν: measured ν, no
///   differentiation) τ_m  = M ν̇_ρ + C_RB(ν) ν + C_A(ν_ρ − ν_c)(ν_ρ − ν_c) + D(ν_ρ − ν_c)(ν_ρ − ν_c) + g(η)
///   τ    = τ_m + K_P e_b + I + K_D d
/// with ν_c = [Rᵀ(Θ) v_c; 0] the known current in body. Derivation and every symbol: docs/controllers.md.
#include "control/model/model.hpp"
#include "control/pid/pid_core.hpp"
#include "control/types.hpp"
#include "control/vehicle_params.hpp"

namespace control {

struct PidModelBasedParams {
  PidGains pid{};
  Vec6 lambda_per_s = Vec6::Constant(0.5);  ///< Λ = diag(λ): bandwidth of the virtual reference (1/s)
};

/// The report's gains (firmware/config/pid_model_based.toml), with its filter, limits and λ.
[[nodiscard]] PidModelBasedParams report_pid_model_based_params() noexcept;

class PidModelBased {
 public:
  struct State {
    PidCoreState core{};
    Vec6 e_b = Vec6::Zero();
    Wrench tau_model = Wrench::Zero();  ///< last predictive force τ_m (for logs and tests)
    Wrench tau_pid = Wrench::Zero();    ///< last corrective force
  };

  /// `model_params`: the controller's own vehicle model (may differ from the plant's truth).
  PidModelBased(const PidModelBasedParams& p, const VehicleParams& model_params) noexcept;

  [[nodiscard]] const PidModelBasedParams& params() const noexcept { return p_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }

  /// One control step. Non-finite input or dt_s ≤ 0: {0, valid = false} and the state is left unchanged.
  [[nodiscard]] ControlOutput step(const ControlInput& in, const Setpoint& sp, State& s) const noexcept;
  /// The predictive force alone, τ_m(η, ν, set-point, current).
  [[nodiscard]] Wrench model_force(const ControlInput& in, const Setpoint& sp, const BodyErrorMap& map,
                                   const Vec6& e_b) const noexcept;

  /// Enable from rest: integral 0, derivative 0, the present sample becomes the previous one (no D kick).
  void reset(State& s, const ControlInput& in, const Setpoint& sp) const noexcept;
  /// Bumpless transfer: the integral takes what τ_m + K_P e_b leaves of `tau_prev` (within the limits).
  void reset_bumpless(State& s, const ControlInput& in, const Setpoint& sp,
                      const Wrench& tau_prev) const noexcept;

 private:
  PidModelBasedParams p_;
  Model model_;
  Mat6 m_rb_sym_, m_a_sym_;  ///< symmetric parts for coriolis_force()
};

}  // namespace control
