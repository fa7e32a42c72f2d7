#include "control/lqr/lqr_stability.hpp"

#include "control/linalg/decompositions.hpp"

namespace control {

void augment_integral(const Mat12& a, const Mat12x6& b, Eigen::MatrixXd& a_aug, Eigen::MatrixXd& b_aug) {
  a_aug = Eigen::MatrixXd::Zero(18, 18);
  a_aug.topLeftCorner(12, 12) = a;
  a_aug.block(12, 0, 6, 6).setIdentity();
  b_aug = Eigen::MatrixXd::Zero(18, 6);
  b_aug.topRows(12) = b;
}

namespace {
/// A_d, B_d of the zero-order-hold discretisation at period T: exp([A B; 0 0]·T) = [A_d B_d; 0 I].
void zero_order_hold(const Mat12& a, const Mat12x6& b, double period_s, Mat12& a_d, Mat12x6& b_d) {
  const linalg::ZeroOrderHold zoh = linalg::zero_order_hold(a, b, period_s);
  a_d = zoh.phi;
  b_d = zoh.gamma;
}

std::complex<double> largest_real(const Eigen::VectorXcd& ev) {
  Eigen::Index i = 0;
  for (Eigen::Index j = 1; j < ev.size(); ++j)
    if (ev(j).real() > ev(i).real()) i = j;
  return ev(i);
}

std::complex<double> largest_modulus(const Eigen::VectorXcd& ev) {
  Eigen::Index i = 0;
  for (Eigen::Index j = 1; j < ev.size(); ++j)
    if (std::abs(ev(j)) > std::abs(ev(i))) i = j;
  return ev(i);
}
}  // namespace

ClosedLoopStability lqr_closed_loop_stability(const Linearization& lin, const Mat6x12& k, double period_s) {
  ClosedLoopStability s;
  const Eigen::MatrixXd a_cl = lin.a - lin.b * k;
  s.slowest_pole = largest_real(linalg::eigenvalues(a_cl));
  Mat12 a_d;
  Mat12x6 b_d;
  zero_order_hold(lin.a, lin.b, period_s, a_d, b_d);
  const Eigen::MatrixXd phi = a_d - b_d * k;
  s.largest_sampled_pole = largest_modulus(linalg::eigenvalues(phi));
  return s;
}

ClosedLoopStability lqi_closed_loop_stability(const Linearization& lin, const Mat6x18& k, double period_s) {
  ClosedLoopStability s;
  Eigen::MatrixXd a_aug, b_aug;
  augment_integral(lin.a, lin.b, a_aug, b_aug);
  const Eigen::MatrixXd a_cl = a_aug - b_aug * k;
  s.slowest_pole = largest_real(linalg::eigenvalues(a_cl));
  // z_k = [δx_k; ξ_{k−1}]: ξ_k = ξ_{k−1} + T C δx_k, τ_k = −(K_x + T K_ξ C) δx_k − K_ξ ξ_{k−1}.
  Mat12 a_d;
  Mat12x6 b_d;
  zero_order_hold(lin.a, lin.b, period_s, a_d, b_d);
  const Mat6x12 k_x = k.leftCols<12>();
  const Mat6 k_xi = k.rightCols<6>();
  Mat6x12 k_eff = k_x;
  k_eff.leftCols<6>() += period_s * k_xi;  // T K_ξ C with C = [I₆ 0]
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(18, 18);
  phi.topLeftCorner(12, 12) = a_d - b_d * k_eff;
  phi.topRightCorner(12, 6) = -b_d * k_xi;
  phi.block(12, 0, 6, 6) = period_s * Mat6::Identity();
  phi.bottomRightCorner(6, 6).setIdentity();
  s.largest_sampled_pole = largest_modulus(linalg::eigenvalues(phi));
  return s;
}

}  // namespace control
