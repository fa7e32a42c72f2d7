// Allocator construction: every pseudo-inverse is computed here, before the loop (start-up code).
#include <Eigen/SVD>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"

namespace control {

namespace {
using Mat8 = Eigen::Matrix<double, kThrusters, kThrusters>;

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
  // (least-squares allocation of what is still reachable). The SVD is of the square [T_m; 0]: it has T_m's
  // singular values (and two zeros), its pseudo-inverse is [T_m⁺ 0], and a square matrix needs no QR
  // preconditioner (for the 6×8 T_m itself, a QR of T_mᵀ: two thirds of this unit's compile time). The
  // products are coefficient-based: Eigen's blocked product kernels are as much again to compile.
  Mat8 a = Mat8::Zero();
  a.topRows<kDof>() = tm;
  Eigen::JacobiSVD<Mat8, Eigen::NoQRPreconditioner> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec8 s = svd.singularValues();
  Vec8 sinv = Vec8::Zero();
  int rank = 0;
  for (int i = 0; i < kDof; ++i) {
    if (s(i) > kRankTol * s(0)) {
      sinv(i) = 1.0 / s(i);
      ++rank;
    }
  }
  const Mat8 v_sinv = svd.matrixV() * sinv.asDiagonal();
  const Mat86 t_pinv = v_sinv.lazyProduct(svd.matrixU().topRows<kDof>().transpose());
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

ThrusterScale thruster_scale(const VehicleParams& p) noexcept {
  ThrusterScale s;
  for (int i = 0; i < kThrusters; ++i) {
    // A T200's unit command is the table's largest thrust, so |u| ≤ 1 at every voltage.
    s.max_thrust_n(i) = p.thruster_type == thrusters::ThrusterType::kT200
                            ? thrusters::t200_reference_thrust_n()
                            : p.thrusters[static_cast<std::size_t>(i)].max_thrust_n;
    s.sign(i) = p.thrusters[static_cast<std::size_t>(i)].reversed ? -1.0 : 1.0;
  }
  return s;
}

ThrusterCapacity thruster_capacity(const VehicleParams& p, double supply_v) noexcept {
  const ThrusterScale s = thruster_scale(p);
  if (p.thruster_type == thrusters::ThrusterType::kT200) return t200_capacity(s.sign, supply_v);
  return ThrusterCapacity{s.max_thrust_n, s.max_thrust_n};
}

Allocator::Allocator(const VehicleParams& p) noexcept
    : t_(thruster_matrix(p)), scale_(thruster_scale(p)), type_(p.thruster_type) {
  set_supply_voltage(14.8);  // a 4S pack's nominal voltage until the loop measures it
  const Vec8& k = scale_.max_thrust_n;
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

}  // namespace control
