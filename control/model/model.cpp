#include "control/model/model.hpp"

#include <Eigen/LU>
#include <cmath>

namespace control {

Mat68 thruster_matrix(const VehicleParams& p) noexcept {
  Mat68 t;
  for (int i = 0; i < kThrusters; ++i) {
    const auto& th = p.thrusters[static_cast<std::size_t>(i)];
    t.col(i).head<3>() = th.direction;
    t.col(i).tail<3>() = th.position_m.cross(th.direction);
  }
  return t;
}

Mat6 coriolis_from_mass(const Mat6& m, const Vec6& nu) noexcept {
  // Use the symmetric part: Fossen's m2c is defined for M = Mᵀ > 0.
  const Mat6 ms = 0.5 * (m + m.transpose());
  const Vec3 nu1 = nu.head<3>(), nu2 = nu.tail<3>();
  const Vec3 dt_dnu1 = ms.topLeftCorner<3, 3>() * nu1 + ms.topRightCorner<3, 3>() * nu2;
  const Vec3 dt_dnu2 = ms.bottomLeftCorner<3, 3>() * nu1 + ms.bottomRightCorner<3, 3>() * nu2;
  Mat6 c = Mat6::Zero();
  c.topRightCorner<3, 3>() = -skew(dt_dnu1);
  c.bottomLeftCorner<3, 3>() = -skew(dt_dnu1);
  c.bottomRightCorner<3, 3>() = -skew(dt_dnu2);
  return c;
}

namespace {
/// C(ν)ν from the momentum [∂T/∂ν₁; ∂T/∂ν₂] = M ν.
Vec6 coriolis_from_momentum(const Vec6& dt_dnu, const Vec6& nu) noexcept {
  const Vec3 nu1 = nu.head<3>(), nu2 = nu.tail<3>();
  const Vec3 dt_dnu1 = dt_dnu.head<3>(), dt_dnu2 = dt_dnu.tail<3>();
  Vec6 out;
  out.head<3>() = -dt_dnu1.cross(nu2);
  out.tail<3>() = -dt_dnu1.cross(nu1) - dt_dnu2.cross(nu2);
  return out;
}
}  // namespace

Vec6 coriolis_force(const Mat6& ms, const Vec6& nu) noexcept {
  // M ν as one 6×6 product: GCC compiles four 3×3 block products of M as out-of-line calls
  return coriolis_from_momentum(ms * nu, nu);
}

Vec6 coriolis_force_diagonal(const Vec6& m_diag, const Vec6& nu) noexcept {
  return coriolis_from_momentum(m_diag.cwiseProduct(nu), nu);
}

Model::Model(const VehicleParams& p) noexcept : p_(p) {
  const double m = p.mass_kg;
  Mat3 io;
  const Vec3& d = p.inertia_kgm2;
  const Vec3& pr = p.inertia_products_kgm2;  // Ixy Ixz Iyz
  io << d.x(), -pr.x(), -pr.y(), -pr.x(), d.y(), -pr.z(), -pr.y(), -pr.z(), d.z();
  m_rb_.setZero();
  m_rb_.topLeftCorner<3, 3>() = m * Mat3::Identity();
  m_rb_.topRightCorner<3, 3>() = -m * skew(p.cg_m);
  m_rb_.bottomLeftCorner<3, 3>() = m * skew(p.cg_m);
  m_rb_.bottomRightCorner<3, 3>() = io;
  m_a_ = p.added_mass.asDiagonal();
  m_ = m_rb_ + m_a_;
  m_inv_ = m_.inverse();
  t_ = thruster_matrix(p);
}

Mat6 Model::D(const Vec6& nu_r) const noexcept {
  Mat6 d = Mat6::Zero();
  d.diagonal() = p_.linear_damping + p_.quadratic_damping.cwiseProduct(nu_r.cwiseAbs());
  return d;
}

Vec6 Model::damping_force(const Vec6& nu_r) const noexcept {
  return (p_.linear_damping + p_.quadratic_damping.cwiseProduct(nu_r.cwiseAbs())).cwiseProduct(nu_r);
}

Vec6 Model::g(const Vec6& eta) const noexcept {
  return g_trig(std::sin(eta(3)), std::cos(eta(3)), std::sin(eta(4)), std::cos(eta(4)));
}

Vec6 Model::g_trig(double sphi, double cphi, double sth, double cth) const noexcept {
  const double W = p_.weight_n, B = p_.buoyancy_n;
  const Vec3 &rg = p_.cg_m, &rb = p_.cb_m;
  Vec6 out;
  out(0) = (W - B) * sth;
  out(1) = -(W - B) * cth * sphi;
  out(2) = -(W - B) * cth * cphi;
  out(3) = -(rg.y() * W - rb.y() * B) * cth * cphi + (rg.z() * W - rb.z() * B) * cth * sphi;
  out(4) = (rg.z() * W - rb.z() * B) * sth + (rg.x() * W - rb.x() * B) * cth * cphi;
  out(5) = -(rg.x() * W - rb.x() * B) * cth * sphi - (rg.y() * W - rb.y() * B) * sth;
  return out;
}

Vec6 Model::current_in_body(const Vec6& eta, const Vec3& current_ned_mps) noexcept {
  Vec6 nu_c = Vec6::Zero();
  nu_c.head<3>() = rotation_zyx(eta(3), eta(4), eta(5)).transpose() * current_ned_mps;
  return nu_c;
}

Vec6 Model::nu_dot(const Vec6& eta, const Vec6& nu, const Wrench& tau,
                   const Vec3& current_ned_mps) const noexcept {
  const Vec6 nu_r = nu - current_in_body(eta, current_ned_mps);
  const Vec6 rhs = tau - C_rb(nu) * nu - C_a(nu_r) * nu_r - damping_force(nu_r) - g(eta);
  return m_inv_ * rhs;
}

StateDerivative Model::derivative(const Vec6& eta, const Vec6& nu, const Wrench& tau,
                                  const Vec3& current_ned_mps) const noexcept {
  // The plant's hot path: every sine and cosine of η once (they dominate the cost of an RK4 stage).
  StateDerivative d;
  const double sphi = std::sin(eta(3)), cphi = std::cos(eta(3));
  const double sth = std::sin(eta(4)), cth = std::cos(eta(4));
  const double spsi = std::sin(eta(5)), cpsi = std::cos(eta(5));
  Mat3 r;
  r << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
      spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,   //
      -sth, cth * sphi, cth * cphi;
  d.eta_dot.head<3>() = r * nu.head<3>();
  double cth_t = cth, sth_t = sth;
  if (std::abs(cth) < std::sin(kGimbalMarginRad)) {  // same clamp as euler_rate_map()
    d.singular = true;
    cth_t = std::copysign(std::sin(kGimbalMarginRad), cth);
    sth_t = std::copysign(std::cos(kGimbalMarginRad), sth);
  }
  const double p = nu(3), q = nu(4), rr = nu(5);
  const double tth = sth_t / cth_t;
  d.eta_dot(3) = p + (sphi * q + cphi * rr) * tth;
  d.eta_dot(4) = cphi * q - sphi * rr;
  d.eta_dot(5) = (sphi * q + cphi * rr) / cth_t;
  Vec6 nu_r = nu;
  nu_r.head<3>() -= r.transpose() * current_ned_mps;
  const Vec6 rhs = tau - coriolis_force(m_rb_, nu) - coriolis_force_diagonal(p_.added_mass, nu_r) -
                   damping_force(nu_r) - g_trig(sphi, cphi, sth, cth);
  d.nu_dot = m_inv_ * rhs;
  return d;
}

}  // namespace control
