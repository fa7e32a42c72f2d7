#include "control/allocation/allocator.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "control/model/model.hpp"

namespace control {

namespace {
// Singular values below this fraction of the largest count as zero (T is O(1); its smallest healthy singular
// value is ~0.2 for the BlueROV2 Heavy, a lost DoF gives ~1e-17).
constexpr double kRankTol = 1e-9;

AllocationEntry make_entry(const Mat68& t, const Vec8& k, FailureMask mask) noexcept {
  AllocationEntry e;
  e.mask = mask;
  Mat68 tm = t;
  for (int i = 0; i < kThrusters; ++i)
    if (mask & (1u << i)) tm.col(i).setZero();
  // Moore–Penrose pseudo-inverse by SVD; a rank-deficient T_m keeps only its non-zero singular values
  // (least-squares allocation of what is still reachable).
  Eigen::JacobiSVD<Mat68> svd(tm, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec6 s = svd.singularValues();
  Eigen::Matrix<double, 8, 6> sinv = Eigen::Matrix<double, 8, 6>::Zero();
  int rank = 0;
  for (int i = 0; i < kDof; ++i) {
    if (s(i) > kRankTol * s(0)) {
      sinv(i, i) = 1.0 / s(i);
      ++rank;
    }
  }
  const Mat86 t_pinv = svd.matrixV() * sinv * svd.matrixU().transpose();
  e.rank = rank;
  e.controllable = rank == kDof;
  e.a_u = k.cwiseInverse().asDiagonal() * t_pinv;  // K⁻¹T⁺ (the report's u = K⁻¹T⁻¹τ)
  // A failed thruster's row is zero in exact arithmetic; make it exactly zero so it is never commanded.
  for (int i = 0; i < kThrusters; ++i)
    if (mask & (1u << i)) e.a_u.row(i).setZero();
  e.tk = tm * k.asDiagonal();
  return e;
}
}  // namespace

double feasible_scale(const Vec8& a, const Vec8& b) noexcept {
  double alpha = 1.0;
  for (int i = 0; i < kThrusters; ++i) {
    // |a_i + α b_i| ≤ 1 with |a_i| ≤ 1: the bound is on the side b_i pushes towards.
    if (b(i) > 0.0) {
      alpha = std::min(alpha, (1.0 - a(i)) / b(i));
    } else if (b(i) < 0.0) {
      alpha = std::min(alpha, (1.0 + a(i)) / -b(i));
    }
  }
  return std::clamp(alpha, 0.0, 1.0);
}

Allocator::Allocator(const VehicleParams& p) noexcept : t_(thruster_matrix(p)) {
  Vec8 k;
  for (int i = 0; i < kThrusters; ++i) {
    k(i) = p.thrusters[static_cast<std::size_t>(i)].max_thrust_n;
    sign_(i) = p.thrusters[static_cast<std::size_t>(i)].reversed ? -1.0 : 1.0;
  }
  index_.fill(-1);
  int n = 0;
  auto add = [&](FailureMask m) {
    entries_[static_cast<std::size_t>(n)] = make_entry(t_, k, m);
    index_[m] = static_cast<std::int8_t>(n);
    ++n;
  };
  add(0);
  for (int i = 0; i < kThrusters; ++i) add(static_cast<FailureMask>(1u << i));
  for (int i = 0; i < kThrusters; ++i)
    for (int j = i + 1; j < kThrusters; ++j) add(static_cast<FailureMask>((1u << i) | (1u << j)));
}

const AllocationEntry* Allocator::entry(FailureMask mask) const noexcept {
  const int i = index_[mask];
  return i < 0 ? nullptr : &entries_[static_cast<std::size_t>(i)];
}

bool Allocator::set_failure_mask(FailureMask mask) noexcept {
  const int i = index_[mask];
  if (i < 0) return false;
  active_ = i;
  return true;
}

AllocationResult Allocator::allocate(const Wrench& tau) const noexcept {
  AllocationResult r;
  if (!tau.allFinite()) return r;
  const AllocationEntry& e = entries_[static_cast<std::size_t>(active_)];
  const Mat86& a = e.a_u;
  // Group 1: heave, roll, pitch (Z, K, M). If even that does not fit, scale it alone.
  Vec8 u = a.col(kHeave) * tau(kHeave) + a.col(kRoll) * tau(kRoll) + a.col(kPitch) * tau(kPitch);
  const double peak = u.cwiseAbs().maxCoeff();
  if (peak > 1.0) {
    u /= peak;
    r.scale = {1.0 / peak, 0.0, 0.0};
  } else {
    // Group 2: yaw (N), as much as still fits; then group 3: surge and sway (X, Y).
    const Vec8 u_yaw = a.col(kYaw) * tau(kYaw);
    const double s_yaw = feasible_scale(u, u_yaw);
    u += s_yaw * u_yaw;
    const Vec8 u_xy = a.col(kSurge) * tau(kSurge) + a.col(kSway) * tau(kSway);
    const double s_xy = feasible_scale(u, u_xy);
    u += s_xy * u_xy;
    r.scale = {1.0, s_yaw, s_xy};
  }
  r.saturated = r.scale[0] < 1.0 || r.scale[1] < 1.0 || r.scale[2] < 1.0;
  // Guard the ±1 contract against rounding in the scale factors.
  u = u.cwiseMax(-1.0).cwiseMin(1.0);
  r.achieved = e.tk * u;
  r.u = u.cwiseProduct(sign_);
  return r;
}

}  // namespace control
