#include "control/lqr/linearize.hpp"

#include <cmath>

#include "control/model/kinematics.hpp"

namespace control {

Mat6 restoring_jacobian(const Model& m, const Vec6& eta) noexcept {
  // Derivatives of Model::g (Fossen 2011 eq. 4.6) with respect to φ and θ; x, y, z, ψ do not enter g.
  const VehicleParams& p = m.params();
  const double W = p.weight_n, B = p.buoyancy_n;
  const double sphi = std::sin(eta(3)), cphi = std::cos(eta(3));
  const double sth = std::sin(eta(4)), cth = std::cos(eta(4));
  const double dx = p.cg_m.x() * W - p.cb_m.x() * B;
  const double dy = p.cg_m.y() * W - p.cb_m.y() * B;
  const double dz = p.cg_m.z() * W - p.cb_m.z() * B;
  Mat6 j = Mat6::Zero();
  // column φ
  j(1, 3) = -(W - B) * cth * cphi;
  j(2, 3) = (W - B) * cth * sphi;
  j(3, 3) = dy * cth * sphi + dz * cth * cphi;
  j(4, 3) = -dx * cth * sphi;
  j(5, 3) = -dx * cth * cphi;
  // column θ
  j(0, 4) = (W - B) * cth;
  j(1, 4) = (W - B) * sth * sphi;
  j(2, 4) = (W - B) * sth * cphi;
  j(3, 4) = dy * sth * cphi - dz * sth * sphi;
  j(4, 4) = dz * cth - dx * sth * cphi;
  j(5, 4) = dx * sth * sphi - dy * cth;
  return j;
}

Linearization linearize_analytic(const Model& m, const Vec6& eta0) noexcept {
  Linearization l;
  l.tau0 = m.g(eta0);
  l.a.topRightCorner<6, 6>() = jacobian(eta0).j;
  l.a.bottomLeftCorner<6, 6>() = -m.M_inv() * restoring_jacobian(m, eta0);
  l.a.bottomRightCorner<6, 6>() = -m.M_inv() * Mat6(m.params().linear_damping.asDiagonal());
  l.b.bottomRows<6>() = m.M_inv();
  return l;
}

Vec12 state_derivative(const Model& m, const Vec12& x, const Wrench& tau,
                       const Vec3& current_ned_mps) noexcept {
  const Vec6 eta = x.head<6>(), nu = x.tail<6>();
  Vec12 f;
  f.head<6>() = jacobian(eta).j * nu;
  f.tail<6>() = m.nu_dot(eta, nu, tau, current_ned_mps);
  return f;
}

Linearization linearize_numeric(const Model& m, const Vec6& eta0, const Vec6& nu0,
                                const Vec3& current_ned_mps, double h) noexcept {
  Linearization l;
  l.tau0 = m.g(eta0);
  Vec12 x0;
  x0 << eta0, nu0;
  for (int i = 0; i < 12; ++i) {
    Vec12 xp = x0, xm = x0;
    xp(i) += h;
    xm(i) -= h;
    l.a.col(i) = (state_derivative(m, xp, l.tau0, current_ned_mps) -
                  state_derivative(m, xm, l.tau0, current_ned_mps)) /
                 (2.0 * h);
  }
  for (int i = 0; i < 6; ++i) {
    Wrench tp = l.tau0, tm = l.tau0;
    tp(i) += h;
    tm(i) -= h;
    l.b.col(i) =
        (state_derivative(m, x0, tp, current_ned_mps) - state_derivative(m, x0, tm, current_ned_mps)) /
        (2.0 * h);
  }
  return l;
}

}  // namespace control
