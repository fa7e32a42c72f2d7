#include "host_sim/magnetic_field.hpp"

#include <cmath>
#include <numbers>

#include "control/model/kinematics.hpp"

namespace host_sim {

control::Vec3 earth_field_ned_ut(const MagFieldParams& p) noexcept {
  const double inc = p.inclination_deg * std::numbers::pi / 180.0;
  const double dec = p.declination_deg * std::numbers::pi / 180.0;
  return p.strength_ut *
         control::Vec3(std::cos(inc) * std::cos(dec), std::cos(inc) * std::sin(dec), std::sin(inc));
}

control::Vec3 raw_field_ut(const MagFieldParams& p, double phi, double theta, double psi,
                           const control::Vec3& disturbance_ned_ut, std::mt19937_64* rng) noexcept {
  const control::Mat3 r = control::rotation_zyx(phi, theta, psi);
  const control::Vec3 b_body = r.transpose() * (earth_field_ned_ut(p) + disturbance_ned_ut);
  control::Vec3 raw = p.soft_iron * b_body + p.hard_iron_ut;
  if (rng != nullptr && p.noise_std_ut > 0.0) {
    std::normal_distribution<double> n01(0.0, 1.0);
    for (int i = 0; i < 3; ++i) raw(i) += p.noise_std_ut * n01(*rng);
  }
  return raw;
}

}  // namespace host_sim
