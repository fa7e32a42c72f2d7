#pragma once
/// Physical constants and the hydrostatic relation, defined once for the loop, the drivers and the simulator.
namespace control {

/// Standard gravity (ISO 80000-3), m/s²: the g of the model, the estimator, depth from pressure and the IMU's
/// g units.
inline constexpr double kStandardGravityMps2 = 9.80665;

/// Depth below the surface (m, NED z) of an absolute pressure, for a fluid of density rho (kg/m³).
[[nodiscard]] constexpr double depth_from_pressure_m(double pressure_pa, double surface_pa,
                                                     double rho_kgm3) noexcept {
  return (pressure_pa - surface_pa) / (rho_kgm3 * kStandardGravityMps2);
}
/// The absolute pressure at a depth (inverse of depth_from_pressure_m).
[[nodiscard]] constexpr double pressure_at_depth_pa(double depth_m, double surface_pa,
                                                    double rho_kgm3) noexcept {
  return surface_pa + rho_kgm3 * kStandardGravityMps2 * depth_m;
}

}  // namespace control
