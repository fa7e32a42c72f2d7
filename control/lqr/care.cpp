#include "control/lqr/care.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>

#include "control/linalg/decompositions.hpp"

namespace control {

namespace {
using Eigen::MatrixXd;

constexpr double kSymTol = 1e-9;  // relative asymmetry accepted in Q and R (rounding of a config file)

double rel_asymmetry(const MatrixXd& m) {
  const double n = m.norm();
  return n == 0.0 ? 0.0 : (m - m.transpose()).norm() / n;
}

// The PBH rank test for one λ: the smallest singular value of the complex matrix X + iY, relative to the
// largest column scale. Computed on its real embedding [[X, −Y], [Y, X]], whose singular values are those of
// X + iY, each twice: the real SVD of linalg is instantiated once, a complex one costs this unit most of its
// compile time. A real λ (Y = 0) needs only X's (an eighth of the work).
bool full_row_rank(const MatrixXd& x, const MatrixXd& y, double scale) {
  const Eigen::Index r = x.rows(), c = x.cols();
  Eigen::VectorXd s;
  if (y.isZero(0.0)) {
    s = linalg::singular_values(x);
  } else {
    MatrixXd e(2 * r, 2 * c);
    e << x, -y, y, x;
    s = linalg::singular_values(e);
  }
  return s(s.size() - 1) > 1e-9 * std::max(1.0, scale);
}

// A complex pair's second member (EigenSolver lists λ before its conjugate): [A − λ̄I, B] is the conjugate of
// [A − λI, B], with the same singular values, so the pair is tested once.
bool second_of_a_pair(const std::complex<double> l) {
  return l.imag() < 0.0;
}

// One determinant-scaled Newton step of the matrix sign function, Z ← ½(cZ + Z⁻¹/c) with c = |det Z|^(−1/k)
// (k × k): the CARE's on its Hamiltonian, the Lyapunov solver's on the closed loop.
struct SignStep {
  MatrixXd next, inverse;
  double scale = 1.0;   ///< c
  double change = 0.0;  ///< ‖next − Z‖ / ‖next‖
};
SignStep sign_step(const MatrixXd& z) {
  const Eigen::PartialPivLU<MatrixXd> lu(z);
  SignStep s;
  s.inverse = lu.inverse();
  const double logdet = lu.matrixLU().diagonal().array().abs().log().sum();
  s.scale = std::exp(-logdet / static_cast<double>(z.rows()));
  s.next = 0.5 * (s.scale * z + s.inverse / s.scale);
  s.change = (s.next - z).norm() / s.next.norm();
  return s;
}

std::string fmt_lambda(std::complex<double> l) {
  std::ostringstream o;
  o.precision(6);
  o << l.real() << (l.imag() < 0 ? " - " : " + ") << std::abs(l.imag()) << "i";
  return o.str();
}
}  // namespace

double care_residual(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r,
                     const MatrixXd& s) {
  const MatrixXd g = b * r.llt().solve(b.transpose());
  const MatrixXd ats = a.transpose() * s, sa = s * a, sgs = s * g * s;
  const MatrixXd res = ats + sa - sgs + q;
  const double den = ats.norm() + sa.norm() + sgs.norm() + q.norm();
  return den == 0.0 ? res.norm() : res.norm() / den;
}

bool is_stabilizable(const MatrixXd& a, const MatrixXd& b, std::string* why) {
  const Eigen::Index n = a.rows(), m = b.cols();
  const Eigen::VectorXcd ev = linalg::eigenvalues(a);
  const double scale = a.norm() + b.norm();
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> l = ev(i);
    if (l.real() < -1e-9 * std::max(1.0, scale) || second_of_a_pair(l)) continue;
    // [A − λI, B] = X + iY
    MatrixXd x(n, n + m), y = MatrixXd::Zero(n, n + m);
    x << a - l.real() * MatrixXd::Identity(n, n), b;
    y.leftCols(n) = -l.imag() * MatrixXd::Identity(n, n);
    if (!full_row_rank(x, y, scale)) {
      if (why) *why = "the mode at lambda = " + fmt_lambda(l) + " is not stabilisable by the inputs";
      return false;
    }
  }
  return true;
}

bool is_detectable(const MatrixXd& a, const MatrixXd& c, std::string* why) {
  const Eigen::Index n = a.rows(), p = c.rows();
  const Eigen::VectorXcd ev = linalg::eigenvalues(a);
  const double scale = a.norm() + c.norm();
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> l = ev(i);
    if (l.real() < -1e-9 * std::max(1.0, scale) || second_of_a_pair(l)) continue;
    // [A − λI; C] = X + iY: full column rank n, that is its transpose's full row rank
    MatrixXd x(n + p, n), y = MatrixXd::Zero(n + p, n);
    x << a - l.real() * MatrixXd::Identity(n, n), c;
    y.topRows(n) = -l.imag() * MatrixXd::Identity(n, n);
    if (!full_row_rank(x.transpose(), y.transpose(), scale)) {
      if (why)
        *why = "the mode at lambda = " + fmt_lambda(l) +
               " has no weight in q (unstable or marginal and not penalised: (A, Q^1/2) not detectable)";
      return false;
    }
  }
  return true;
}

MatrixXd psd_sqrt(const MatrixXd& q) {
  const linalg::SymmetricEigen es = linalg::symmetric_eigen(q);
  const Eigen::VectorXd d = es.values.cwiseMax(0.0).cwiseSqrt();
  return es.vectors * d.asDiagonal() * es.vectors.transpose();
}

MatrixXd solve_lyapunov(const MatrixXd& a, const MatrixXd& c) {
  // sign([Aᵀ C; 0 −A]) by Newton's iteration on its blocks: A_k → sign(A) = −I and C_k → 2X (the CARE's
  // scaled step on A_k, the same scale on C_k). O(n³) per step, where the Kronecker form is an n² × n² solve
  // (324 × 324 for the LQI).
  const Eigen::Index n = a.rows();
  MatrixXd ak = a, ck = 0.5 * (c + c.transpose());
  int after_converged = -1;  // quadratic convergence: one step past a change of 1e-10 is at rounding level
  for (int it = 0; it < 100; ++it) {
    const SignStep st = sign_step(ak);
    ck = 0.5 * (st.scale * ck + st.inverse.transpose() * ck * st.inverse / st.scale);
    ak = st.next;
    if (!ak.allFinite() || !ck.allFinite()) break;
    if (after_converged < 0 && st.change < 1e-10) after_converged = it;
    if (after_converged >= 0 && it > after_converged) {
      // sign(A) = −I exactly when A is stable; otherwise C_k is not 2X.
      if ((ak + MatrixXd::Identity(n, n)).norm() > 1e-8 * std::sqrt(static_cast<double>(n))) break;
      return 0.25 * (ck + ck.transpose());
    }
  }
  return MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
}

CareResult solve_care(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r) {
  CareResult out;
  const Eigen::Index n = a.rows(), m = b.cols();
  if (a.cols() != n || b.rows() != n || q.rows() != n || q.cols() != n || r.rows() != m || r.cols() != m ||
      m == 0) {
    out.status = CareStatus::kBadDimensions;
    out.message = "dimensions do not match: A " + std::to_string(a.rows()) + "x" + std::to_string(a.cols()) +
                  ", B " + std::to_string(b.rows()) + "x" + std::to_string(b.cols()) + ", Q " +
                  std::to_string(q.rows()) + "x" + std::to_string(q.cols()) + ", R " +
                  std::to_string(r.rows()) + "x" + std::to_string(r.cols());
    return out;
  }
  if (!a.allFinite() || !b.allFinite() || !q.allFinite() || !r.allFinite()) {
    out.status = CareStatus::kNonFinite;
    out.message = "A, B, Q and R must be finite";
    return out;
  }
  if (rel_asymmetry(r) > kSymTol) {
    out.status = CareStatus::kRNotSymmetric;
    out.message = "R must be symmetric";
    return out;
  }
  if (rel_asymmetry(q) > kSymTol) {
    out.status = CareStatus::kQNotSymmetric;
    out.message = "Q must be symmetric";
    return out;
  }
  const MatrixXd rs = 0.5 * (r + r.transpose()), qs = 0.5 * (q + q.transpose());
  {
    const Eigen::VectorXd er = linalg::symmetric_eigenvalues(rs);
    const double lo = er.minCoeff(), hi = er.maxCoeff();
    if (!(lo > 1e-12 * std::max(1.0, hi))) {
      out.status = CareStatus::kRNotPositiveDefinite;
      out.message = "R must be positive definite (smallest eigenvalue " + std::to_string(lo) + ")";
      return out;
    }
    const Eigen::VectorXd eq = linalg::symmetric_eigenvalues(qs);
    const double qlo = eq.minCoeff(), qhi = std::max(1.0, eq.cwiseAbs().maxCoeff());
    if (qlo < -1e-12 * qhi) {
      out.status = CareStatus::kQNotPositiveSemidefinite;
      out.message = "Q must be positive semidefinite (smallest eigenvalue " + std::to_string(qlo) + ")";
      return out;
    }
  }
  std::string why;
  if (!is_stabilizable(a, b, &why)) {
    out.status = CareStatus::kNotStabilizable;
    out.message = "(A, B) is not stabilisable: " + why;
    return out;
  }
  if (!is_detectable(a, psd_sqrt(qs), &why)) {
    out.status = CareStatus::kNotDetectable;
    out.message = "(A, Q^1/2) is not detectable: " + why;
    return out;
  }

  const Eigen::LLT<MatrixXd> rllt(rs);
  const MatrixXd g = b * rllt.solve(b.transpose());
  MatrixXd h(2 * n, 2 * n);
  h << a, -g, -qs, -a.transpose();

  // Newton iteration for sign(H) with determinant scaling.
  MatrixXd z = h;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    const SignStep st = sign_step(z);
    z = st.next;
    out.sign_iterations = it + 1;
    if (!z.allFinite()) break;
    if (st.change < 1e-13) {
      converged = true;
      break;
    }
  }
  if (!z.allFinite()) {
    out.status = CareStatus::kNoConvergence;
    out.message = "sign-function iteration diverged (Hamiltonian has eigenvalues on the imaginary axis?)";
    return out;
  }
  (void)converged;  // a few more digits are recovered by the Newton–Kleinman steps below either way
  // Stable subspace [I; S]: W [I; S] = −[I; S] ⇒ [W12; W22 + I] S = −[W11 + I; W21].
  MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << z.topRightCorner(n, n), z.bottomRightCorner(n, n) + MatrixXd::Identity(n, n);
  rhs << -(z.topLeftCorner(n, n) + MatrixXd::Identity(n, n)), -z.bottomLeftCorner(n, n);
  MatrixXd s = linalg::least_squares(lhs, rhs).x;  // 2n equations in n unknowns, consistent at the solution
  s = 0.5 * (s + s.transpose());
  double res = care_residual(a, b, qs, rs, s);

  // Newton–Kleinman refinement: S ← solution of (A − BK)ᵀS + S(A − BK) = −(Q + KᵀRK), K = R⁻¹BᵀS.
  for (int step = 0; step < 6 && s.allFinite(); ++step) {
    const MatrixXd k = rllt.solve(b.transpose() * s);
    const MatrixXd ac = a - b * k;
    const MatrixXd sn = solve_lyapunov(ac, qs + k.transpose() * rs * k);
    const double rn = care_residual(a, b, qs, rs, sn);
    if (!sn.allFinite() || !(rn < res)) break;
    s = sn;
    res = rn;
    out.newton_steps = step + 1;
    if (res < 1e-15) break;
  }
  out.s = s;
  out.k = rllt.solve(b.transpose() * s);
  out.residual_rel = res;
  // The solution must stabilise: eig(A − BK) strictly in the left half plane.
  const double max_re = linalg::eigenvalues(a - b * out.k).real().maxCoeff();
  if (!(res < 1e-8) || !(max_re < 0.0)) {
    out.status = CareStatus::kNoConvergence;
    std::ostringstream o;
    o << "no stabilising solution found (relative residual " << res << ", largest closed-loop real part "
      << max_re << ")";
    out.message = o.str();
    return out;
  }
  out.status = CareStatus::kOk;
  return out;
}

}  // namespace control
