#include "control/allocation/allocator.hpp"

#include <Eigen/SVD>

#include "control/model/model.hpp"

namespace control {

Allocator::Allocator(const VehicleParams& p) noexcept : t_(thruster_matrix(p)) {
  Vec8 k;
  for (int i = 0; i < kThrusters; ++i) {
    k(i) = p.thrusters[static_cast<std::size_t>(i)].max_thrust_n;
    sign_(i) = p.thrusters[static_cast<std::size_t>(i)].reversed ? -1.0 : 1.0;
  }
  tk_ = t_ * k.asDiagonal();
  // Moore–Penrose pseudo-inverse of T K by SVD (T has full row rank 6, checked by the config loader).
  Eigen::JacobiSVD<Mat68> svd(tk_, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec6 s = svd.singularValues();
  Eigen::Matrix<double, 8, 6> sinv = Eigen::Matrix<double, 8, 6>::Zero();
  for (int i = 0; i < 6; ++i) sinv(i, i) = s(i) > 1e-9 * s(0) ? 1.0 / s(i) : 0.0;
  a_u_ = svd.matrixV() * sinv * svd.matrixU().transpose();
}

AllocationResult Allocator::allocate(const Wrench& tau) const noexcept {
  AllocationResult r;
  if (!tau.allFinite()) return r;
  Vec8 u = a_u_ * tau;
  const double peak = u.cwiseAbs().maxCoeff();
  if (peak > 1.0) {
    u /= peak;  // uniform scaling keeps the wrench direction
    r.saturated = true;
  }
  r.achieved = tk_ * u;
  r.u = u.cwiseProduct(sign_);
  return r;
}

}  // namespace control
