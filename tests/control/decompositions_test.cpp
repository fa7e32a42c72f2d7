#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "control/linalg/decompositions.hpp"

using control::linalg::eigenvalues;
using control::linalg::least_squares;
using control::linalg::singular_values;
using control::linalg::symmetric_eigen;
using control::linalg::symmetric_eigenvalues;
using control::linalg::zero_order_hold;

TEST(Decompositions, EigenvaluesOfARotationGeneratorAndATriangularMatrix) {
  Eigen::MatrixXd a(3, 3);
  a << -1, 2, 0, -2, -1, 0, 0, 0, -3;  // −1 ± 2i and −3
  const Eigen::VectorXcd ev = eigenvalues(a);
  ASSERT_EQ(ev.size(), 3);
  std::vector<std::complex<double>> want{{-1, 2}, {-1, -2}, {-3, 0}};
  for (const auto& w : want) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < ev.size(); ++i) best = std::min(best, std::abs(ev(i) - w));
    EXPECT_LT(best, 1e-12) << w;
  }
}

TEST(Decompositions, SymmetricEigenSymmetrisesAndSortsAscending) {
  Eigen::MatrixXd a(2, 2);
  a << 2, 1.5, 0.5, 2;  // ½(a + aᵀ) = [[2, 1], [1, 2]]: eigenvalues 1 and 3
  const Eigen::VectorXd v = symmetric_eigenvalues(a);
  ASSERT_EQ(v.size(), 2);
  EXPECT_NEAR(v(0), 1.0, 1e-12);
  EXPECT_NEAR(v(1), 3.0, 1e-12);
  const control::linalg::SymmetricEigen e = symmetric_eigen(a);
  const Eigen::MatrixXd s = 0.5 * (a + a.transpose());
  EXPECT_LT((e.vectors * e.values.asDiagonal() * e.vectors.transpose() - s).norm(), 1e-12);
  EXPECT_LT((e.vectors.transpose() * e.vectors - Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-12);
}

TEST(Decompositions, SingularValuesOfAWideMatrixDescend) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2, 3);
  a(0, 1) = -4.0;
  a(1, 2) = 0.5;
  const Eigen::VectorXd s = singular_values(a);
  ASSERT_EQ(s.size(), 2);
  EXPECT_NEAR(s(0), 4.0, 1e-12);
  EXPECT_NEAR(s(1), 0.5, 1e-12);
}

TEST(Decompositions, LeastSquaresFitsALineAndReportsTheRank) {
  // y = 2 + 3t at t = 0 … 3, the last sample 1 high: the least-squares line is 1.8 + 3.3t (mean and slope by
  // hand), and the residual is orthogonal to the columns.
  Eigen::MatrixXd a(4, 2);
  a << 1, 0, 1, 1, 1, 2, 1, 3;
  Eigen::VectorXd y(4);
  y << 2, 5, 8, 12;
  const control::linalg::LeastSquares ls = least_squares(a, y);
  ASSERT_EQ(ls.x.rows(), 2);
  ASSERT_EQ(ls.x.cols(), 1);
  EXPECT_EQ(ls.rank, 2);
  EXPECT_LT((a.transpose() * (a * ls.x - y)).norm(), 1e-12);
  EXPECT_NEAR(ls.x(0), 1.8, 1e-12);
  EXPECT_NEAR(ls.x(1), 3.3, 1e-12);
  // A repeated column: rank 1, and the basic solution still fits as well as any.
  Eigen::MatrixXd d(4, 2);
  d << a.col(1), a.col(1);
  const control::linalg::LeastSquares ld = least_squares(d, y);
  EXPECT_EQ(ld.rank, 1);
  EXPECT_LT((d.transpose() * (d * ld.x - y)).norm(), 1e-10);
}

TEST(Decompositions, ZeroOrderHoldOfADoubleIntegratorAndAFirstOrderLag) {
  // ẍ = u held over h: Φ = [[1, h], [0, 1]], Γ = [h²/2, h].
  const double h = 0.1;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2, 2), b = Eigen::MatrixXd::Zero(2, 1);
  a(0, 1) = 1.0;
  b(1, 0) = 1.0;
  const control::linalg::ZeroOrderHold d = zero_order_hold(a, b, h);
  Eigen::MatrixXd phi(2, 2), gamma(2, 1);
  phi << 1, h, 0, 1;
  gamma << 0.5 * h * h, h;
  EXPECT_LT((d.phi - phi).norm(), 1e-15);
  EXPECT_LT((d.gamma - gamma).norm(), 1e-15);
  // ẋ = −2x + 3u: Φ = e^(−2h), Γ = 3(1 − e^(−2h))/2.
  const control::linalg::ZeroOrderHold l =
      zero_order_hold(Eigen::MatrixXd::Constant(1, 1, -2.0), Eigen::MatrixXd::Constant(1, 1, 3.0), h);
  EXPECT_NEAR(l.phi(0, 0), std::exp(-2.0 * h), 1e-15);
  EXPECT_NEAR(l.gamma(0, 0), 1.5 * (1.0 - std::exp(-2.0 * h)), 1e-15);
}
