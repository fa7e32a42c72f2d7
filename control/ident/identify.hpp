#pragma once
/// System identification of the Fossen model from a flight (docs/identification.md): per degree of freedom j
///   M_jj ν̇_j + D_l,j ν_j + D_q,j |ν_j| ν_j + g_j(η) = τ_j − Σ_{k≠j} M_RB,jk ν̇_k − (C_RB(ν)ν + C_A(ν)ν)_j
/// integrated over short windows (no differentiation of the estimate's velocity):
///   M_jj Δν_j + D_l,j ∫ν_j + D_q,j ∫|ν_j|ν_j + ∫g_j = ∫τ_j − known_j,
/// solved by linear least squares for M_jj (rigid-body + added), D_l,j, D_q,j and the restoring terms
/// (W − B in heave, r_g·W − r_b·B in roll and pitch). τ is what the thrusters give for the logged commands,
/// through a first-order lag whose time constant is chosen by the least residual over a grid. Design-time
/// (dynamic-size Eigen); the flight program does not link it.
#include <array>
#include <string>
#include <vector>

#include "control/types.hpp"
#include "control/vehicle_params.hpp"

namespace control::ident {

/// One control step of the log: the estimate and the thrusters' wrench for the commands written at that step
/// (held until the next step).
struct Sample {
  double t_s = 0.0;
  Vec6 eta = Vec6::Zero();
  Vec6 nu = Vec6::Zero();
  Vec6 tau_cmd = Vec6::Zero();  ///< T·f(u), without the lag
  double supply_v = 0.0;        ///< the supply voltage f(u) was taken at (V; the log's battery voltage)
  /// How far the attitude in eta leads the rates in nu in time (s). The sensors-mode estimators integrate
  /// each step's gyro sample over the step that ends at it, so their attitude leads their rate by half a
  /// step; for the restoring moment that lead would read as a damping of −z_gW·lead (−11 mN·m·s/rad at 100
  /// Hz, a sixth of roll's linear damping). The fit takes the attitude back by it.
  double attitude_lead_s = 0.0;
  bool usable = true;  ///< armed, no failed thruster: windows never span an unusable step
};

struct Options {
  std::array<bool, 6> dofs{{true, true, true, true, true, true}};  ///< which DoFs to fit (others: the file's)
  double window_s = 0.5;  ///< integration window; windows do not overlap
  /// Each window's weight rises from 0 over this at its start and falls to 0 over this at its end (0: plain
  /// integral; at most half the window).
  double ramp_s = 0.1;
  double max_time_constant_s = 0.3;  ///< the thruster lag grid: 0 … this
  double time_constant_step_s = 0.005;
  bool fit_time_constant = true;   ///< false: keep the vehicle file's
  double max_rel_ci = 0.2;         ///< a coefficient whose 95 % half-width exceeds this share is not excited
  double max_buoyancy_ci_n = 0.5;  ///< W − B: 95 % half-width at most this
  double max_cg_ci_m = 0.005;      ///< CG offset: 95 % half-width at most this
  double max_time_constant_ci_s = 0.05;  ///< thruster lag: 95 % interval at most this wide on either side
  /// Coefficients kept at the vehicle file's value, by their short name (X_udot, K_p, Z_w|w|, W-B, rho_z, …).
  std::vector<std::string> keep;
};

/// One estimate: value, 95 % confidence half-width (normal approximation on the least-squares covariance).
struct Estimate {
  std::string name;  ///< e.g. "added mass surge (X_udot)"
  std::string unit;
  double value = 0.0, ci95 = 0.0, prior = 0.0;  ///< prior: the vehicle file's value
  bool fitted = false;                          ///< false: the DoF was not asked for (prior kept)
  bool excited = true;                          ///< false: the data cannot tell this parameter (why says so)
  std::string why;
};

struct DofFit {
  bool fitted = false;
  std::size_t windows = 0;
  double peak_rate = 0.0;     ///< max |ν_j| in the used windows
  double residual_rms = 0.0;  ///< of the window equation, as a mean force/torque over the window (N or N·m)
  double residual_pct = 0.0;  ///< residual_rms / rms(∫τ_j / window) · 100
};

struct Result {
  VehicleParams vehicle;  ///< the prior with every fitted value replaced
  std::vector<Estimate> estimates;
  std::array<DofFit, 6> dofs{};
  double time_constant_s = 0.0, time_constant_lo_s = 0.0, time_constant_hi_s = 0.0;
  std::size_t samples = 0;
  /// The parameters the data does not excite (their Estimate::why), empty when all fitted ones are.
  std::vector<std::string> not_excited;
};

/// Fit. Throws std::invalid_argument for unusable input (too few samples, a non-uniform log rate).
[[nodiscard]] Result identify(const std::vector<Sample>& samples, const VehicleParams& prior,
                              const Options& opt);

using RestoringRegressors = Eigen::Matrix<double, 6, 4>;

/// The restoring regressors G(η): g(η) = G(η) ρ, with ρ = [W − B, x_gW − x_bB, y_gW − y_bB, z_gW − z_bB]
/// (Fossen 2011 eq. 4.6).
[[nodiscard]] RestoringRegressors restoring_regressors(const Vec6& eta) noexcept;

}  // namespace control::ident
