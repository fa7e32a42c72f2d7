#pragma once
/// Continuous algebraic Riccati equation  AᵀS + SA − SBR⁻¹BᵀS + Q = 0  and the LQR gain K = R⁻¹BᵀS.
/// Offline design code (dynamic sizes, allocates); never called from the control loop.
///
/// Method: matrix sign function of the Hamiltonian H = [A −BR⁻¹Bᵀ; −Q −Aᵀ] (Roberts 1971; determinant-scaled
/// Newton iteration, Byers 1987), S from the stable invariant subspace by least squares, then Newton–Kleinman
/// refinement steps (Kleinman 1968; each a Lyapunov solve) to push the residual to rounding level.
/// Preconditions are checked, not assumed: R = Rᵀ > 0, Q = Qᵀ ≥ 0, (A, B) stabilisable and (A, Q^½)
/// detectable (PBH rank tests on the eigenvalues with Re λ ≥ 0); the result is refused when the residual is
/// not small.
#include <Eigen/Dense>
#include <string>

namespace control {

enum class CareStatus {
  kOk,
  kBadDimensions,
  kNonFinite,
  kRNotSymmetric,
  kRNotPositiveDefinite,
  kQNotSymmetric,
  kQNotPositiveSemidefinite,
  kNotStabilizable,
  kNotDetectable,
  kNoConvergence,
};

struct CareResult {
  CareStatus status = CareStatus::kNoConvergence;
  std::string message;        ///< why it failed (empty on success)
  Eigen::MatrixXd s;          ///< stabilising solution S = Sᵀ ≥ 0
  Eigen::MatrixXd k;          ///< K = R⁻¹BᵀS
  double residual_rel = 0.0;  ///< ‖AᵀS + SA − SBR⁻¹BᵀS + Q‖_F / (‖AᵀS‖_F + ‖SA‖_F + ‖SBR⁻¹BᵀS‖_F + ‖Q‖_F)
  int sign_iterations = 0;
  int newton_steps = 0;
  [[nodiscard]] bool ok() const noexcept { return status == CareStatus::kOk; }
};

/// Relative residual as defined in CareResult.
[[nodiscard]] double care_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                   const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                   const Eigen::MatrixXd& s);

/// PBH: rank [A − λI, B] = n for every eigenvalue λ of A with Re λ ≥ −tol.
[[nodiscard]] bool is_stabilizable(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                   std::string* why = nullptr);
/// PBH: rank [A − λI; C] = n for every eigenvalue λ of A with Re λ ≥ −tol.
[[nodiscard]] bool is_detectable(const Eigen::MatrixXd& a, const Eigen::MatrixXd& c,
                                 std::string* why = nullptr);

/// Q^½ of a symmetric positive semidefinite Q (symmetric square root).
[[nodiscard]] Eigen::MatrixXd psd_sqrt(const Eigen::MatrixXd& q);

/// Solve AᵀX + XA = −C for a stable A (every eigenvalue in the open left half plane) by the matrix sign
/// function (Roberts' iteration, O(n³) per step); NaN when A is not stable or the iteration does not
/// converge.
[[nodiscard]] Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& c);

/// Solve the CARE and form K. Never throws; check status.
[[nodiscard]] CareResult solve_care(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                    const Eigen::MatrixXd& q, const Eigen::MatrixXd& r);

}  // namespace control
