#include "control/allocation/allocator.hpp"

// The per-step part of the allocator (noexcept, no heap, no SVD). Construction is in allocator_setup.cpp so
// that this translation unit holds only loop-path code.

#include <algorithm>
#include <cmath>

namespace control {

double feasible_scale(const Vec8& a, const Vec8& b) noexcept {
  // The common case, nothing near saturation: all of b fits, without the eight divisions.
  if ((a + b).cwiseAbs().maxCoeff() <= 1.0) return 1.0;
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
  r.u = u.cwiseProduct(scale_.sign);
  return r;
}

}  // namespace control
