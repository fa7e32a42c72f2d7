#pragma once
/// The report's linear PID ("Linear Model"): τ = K_P e_b + K_I ∫e_b + K_D ė_b with e_b = Jᵀ(η)(η_d − η), made
/// real-world: filtered derivative on the measurement, clamped integrator frozen while the allocation
/// saturates, bumpless enable. Law and symbols: docs/controllers.md.
#include "control/pid/pid_core.hpp"
#include "control/types.hpp"

namespace control {

struct PidLinearParams {
  PidGains pid{};
};

/// The report's gains (firmware/config/pid_linear.toml), with its filter and integrator limits.
[[nodiscard]] PidLinearParams report_pid_linear_params() noexcept;

class PidLinear {
 public:
  struct State {
    PidCoreState core{};
    Vec6 e_b = Vec6::Zero();      ///< last body error (for logs)
    Wrench tau = Wrench::Zero();  ///< last output
  };

  explicit PidLinear(const PidLinearParams& p) noexcept : p_(p) {}

  [[nodiscard]] const PidLinearParams& params() const noexcept { return p_; }

  /// One control step. Non-finite input or dt_s ≤ 0: {0, valid = false} and the state is left unchanged.
  [[nodiscard]] ControlOutput step(const ControlInput& in, const Setpoint& sp, State& s) const noexcept;

  /// Enable from rest: integral 0, derivative 0, the present sample becomes the previous one (no D kick).
  void reset(State& s, const ControlInput& in, const Setpoint& sp) const noexcept;
  /// Bumpless transfer: as reset(), with the integral chosen so that the first output continues `tau_prev`
  /// (within the integrator limits; DoFs with K_I = 0 cannot carry an offset).
  void reset_bumpless(State& s, const ControlInput& in, const Setpoint& sp,
                      const Wrench& tau_prev) const noexcept;

 private:
  PidLinearParams p_;
};

}  // namespace control
