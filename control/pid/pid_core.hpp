#pragma once
/// The PID part shared by PidLinear and PidModelBased (laws in docs/controllers.md):
///   e = η_d − η (angles wrapped to (−π, π]),  e_b = Jᵀ(η) e,
///   τ_PID = K_P e_b + I + K_D d,   I = clamp(∫ K_I e_b dt, ±integrator_limit) (frozen while the allocation
///   saturates),  d = first-order low-pass of ė_b (cut-off f_c; f_c = 0: unfiltered).
/// ė_b is a backward difference of e_b over the step: on the measurement (default: the set-point is held at
/// its current value for both samples, so a set-point step gives no derivative kick) or on the error
/// (textbook).
#include <cstdint>
#include <limits>

#include "control/types.hpp"

namespace control {

enum class DerivativeSource : std::uint8_t {
  kMeasurement = 0,  ///< ė_b from the change of the vehicle state only: no kick on set-point steps
  kError = 1,        ///< ė_b from the change of the whole error (set-point changes included)
};

/// Gains and limits of the PID part (per DoF: surge, sway, heave, roll, pitch, yaw).
struct PidGains {
  Vec6 kp = Vec6::Zero();             ///< N/m, N·m/rad
  Vec6 ki = Vec6::Zero();             ///< N/(m·s), N·m/(rad·s)
  Vec6 kd = Vec6::Zero();             ///< N·s/m, N·m·s/rad
  double derivative_cutoff_hz = 0.0;  ///< first-order filter on ė_b; 0 = unfiltered
  DerivativeSource derivative_source = DerivativeSource::kMeasurement;
  /// Bound on |I| = |∫K_I e_b dt| per DoF (N, N·m): the integrator can never ask for more than this.
  Vec6 integrator_limit = Vec6::Constant(std::numeric_limits<double>::infinity());
};

/// The map e ↦ e_b = Jᵀ(η)e, as the two 3×3 blocks of J(η) = diag(R_zyx, T_Θ), from one evaluation of the
/// trigonometry of η. Equal to control::jacobian(η) (same clamp at the Euler singularity).
struct BodyErrorMap {
  Mat3 r = Mat3::Identity();
  Mat3 t = Mat3::Identity();
  bool singular = false;
};
[[nodiscard]] BodyErrorMap body_error_map(const Vec6& eta) noexcept;
/// e_b = Jᵀ e.
[[nodiscard]] Vec6 to_body(const BodyErrorMap& m, const Vec6& e_world) noexcept;
/// e = η_d − η with the three angle errors wrapped to (−π, π].
[[nodiscard]] Vec6 world_error(const Vec6& eta_d, const Vec6& eta) noexcept;

/// Memory of the PID part between steps.
struct PidCoreState {
  Vec6 integral = Vec6::Zero();    ///< I (N, N·m)
  Vec6 derivative = Vec6::Zero();  ///< filtered ė_b
  Vec6 prev_eta = Vec6::Zero();
  Vec6 prev_e_world = Vec6::Zero();
  BodyErrorMap prev_map{};
  double alpha_dt_s = -1.0;  ///< dt for which `alpha` was computed (the loop's dt rarely changes: exp() once)
  double alpha = 1.0;
  bool primed = false;  ///< false: the next step has no previous sample and takes ė_b = 0
};

/// What one step of the PID part computes.
struct PidTerms {
  Vec6 e_b = Vec6::Zero();
  Wrench tau = Wrench::Zero();  ///< K_P e_b + I + K_D d
};

/// One step of the PID part. `map` and `e_world` belong to in.state.eta and sp.eta_d; dt_s > 0 and finite
/// (the callers check). Allocation-free.
[[nodiscard]] PidTerms pid_core_step(const PidGains& g, const BodyErrorMap& map, const Vec6& e_world,
                                     const Vec6& eta, const Vec6& nu_d, double dt_s, bool saturated,
                                     PidCoreState& s) noexcept;

/// Start from the present sample: I = `integral`, filtered derivative 0; the next step takes ė_b = 0.
void pid_core_reset(PidCoreState& s, const BodyErrorMap& map, const Vec6& e_world, const Vec6& eta,
                    const Vec6& integral) noexcept;

/// I clamped to ±limit, and 0 where K_I = 0 (a frozen offset there could never be integrated away).
[[nodiscard]] Vec6 clamp_integral(const PidGains& g, const Vec6& integral) noexcept;

/// True when every number a controller reads is finite and dt_s is positive.
[[nodiscard]] bool input_usable(const ControlInput& in, const Setpoint& sp) noexcept;

}  // namespace control
