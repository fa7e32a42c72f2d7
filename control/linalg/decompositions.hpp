#pragma once
// The dense decompositions (and the matrix exponential) the checks and the design tools need, each
// instantiated once in decompositions.cpp. Eigen's solvers are heavy templates (6–9 s of compile per solver
// type and translation unit); the callers use them through these plain functions on dynamic-size matrices
// instead of instantiating their own. Not for the loop path: they allocate.
#include <Eigen/Core>
#include <complex>

namespace control::linalg {

/// Eigenvalues of a real square matrix (Eigen::EigenSolver, values only), in Eigen's order.
[[nodiscard]] Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& a);

/// Eigenvalues of the symmetric matrix ½(a + aᵀ), ascending.
[[nodiscard]] Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& a);

/// Eigenvalues (ascending) and orthonormal eigenvectors (columns) of the symmetric matrix ½(a + aᵀ).
struct SymmetricEigen {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
};
[[nodiscard]] SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& a);

/// Singular values of a real matrix (Eigen::JacobiSVD), descending.
[[nodiscard]] Eigen::VectorXd singular_values(const Eigen::MatrixXd& a);

/// The least-squares solution x of a x ≈ b (Eigen::ColPivHouseholderQR, the decomposition JacobiSVD takes a
/// rectangular matrix through: a basic solution when a is rank deficient) and a's numerical rank.
struct LeastSquares {
  Eigen::MatrixXd x;
  Eigen::Index rank = 0;
};
[[nodiscard]] LeastSquares least_squares(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// The exact zero-order-hold discretisation of ẋ = A x + B u at period h: [Φ Γ; 0 I] = exp([A B; 0 0]·h)
/// (Eigen's matrix exponential: Padé approximant with scaling and squaring).
struct ZeroOrderHold {
  Eigen::MatrixXd phi, gamma;
};
[[nodiscard]] ZeroOrderHold zero_order_hold(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double h);

}  // namespace control::linalg
