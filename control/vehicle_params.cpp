#include "control/vehicle_params.hpp"

namespace control {

VehicleParams bluerov2_heavy_defaults() noexcept {
  VehicleParams p;
  constexpr double s = 0.7071068;
  const std::array<Vec3, kThrusters> pos = {Vec3(0.156, 0.111, 0.085),  Vec3(0.156, -0.111, 0.085),
                                             Vec3(-0.156, 0.111, 0.085), Vec3(-0.156, -0.111, 0.085),
                                             Vec3(0.12, 0.218, 0.0),     Vec3(0.12, -0.218, 0.0),
                                             Vec3(-0.12, 0.218, 0.0),    Vec3(-0.12, -0.218, 0.0)};
  const std::array<Vec3, kThrusters> dir = {Vec3(s, -s, 0.0), Vec3(s, s, 0.0),   Vec3(-s, -s, 0.0),
                                             Vec3(-s, s, 0.0), Vec3(0, 0, -1.0), Vec3(0, 0, 1.0),
                                             Vec3(0, 0, 1.0),  Vec3(0, 0, -1.0)};
  for (int i = 0; i < kThrusters; ++i) {
    p.thrusters[static_cast<std::size_t>(i)].position_m = pos[static_cast<std::size_t>(i)];
    p.thrusters[static_cast<std::size_t>(i)].direction = dir[static_cast<std::size_t>(i)];
  }
  return p;
}

}  // namespace control
