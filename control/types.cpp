#include "control/types.hpp"

#include <cmath>
#include <numbers>

namespace control {

double wrap_angle_out_of_range(double a) noexcept {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double w = std::fmod(a + std::numbers::pi, kTwoPi);
  if (w < 0.0) w += kTwoPi;
  w -= std::numbers::pi;  // now in [−π, π)
  if (w <= -std::numbers::pi) w += kTwoPi;
  return w;
}

}  // namespace control
