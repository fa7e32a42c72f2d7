#include "control/model/kinematics.hpp"

#include <cmath>
#include <numbers>

namespace control {

Mat3 skew(const Vec3& a) noexcept {
  Mat3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

Mat3 rotation_zyx(double phi, double theta, double psi) noexcept {
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double cth = std::cos(theta), sth = std::sin(theta);
  const double cpsi = std::cos(psi), spsi = std::sin(psi);
  Mat3 r;
  r << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
      spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,   //
      -sth, cth * sphi, cth * cphi;
  return r;
}

EulerRateMap euler_rate_map(double phi, double theta) noexcept {
  EulerRateMap out;
  constexpr double kPole = std::numbers::pi / 2.0 - kGimbalMarginRad;
  if (std::abs(theta) > kPole) {
    out.singular = true;
    theta = std::copysign(kPole, theta);
  }
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double cth = std::cos(theta), tth = std::tan(theta);
  out.t << 1.0, sphi * tth, cphi * tth,  //
      0.0, cphi, -sphi,                  //
      0.0, sphi / cth, cphi / cth;
  return out;
}

Jacobian jacobian(const Vec6& eta) noexcept {
  Jacobian out;
  out.j.setZero();
  out.j.topLeftCorner<3, 3>() = rotation_zyx(eta(3), eta(4), eta(5));
  const EulerRateMap t = euler_rate_map(eta(3), eta(4));
  out.j.bottomRightCorner<3, 3>() = t.t;
  out.singular = t.singular;
  return out;
}

}  // namespace control
