#include "control/types.hpp"

#include <cmath>
#include <numbers>

namespace control {

double wrap_angle(double a) noexcept {
  // Nearly every angle the loop wraps (errors of a vehicle near its set-point, Euler angles) is already in range:
  // return it as it is, exactly, instead of paying for fmod (docs/timing.md, "Benchmarks").
  if (a > -std::numbers::pi && a <= std::numbers::pi) return a;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double w = std::fmod(a + std::numbers::pi, kTwoPi);
  if (w < 0.0) w += kTwoPi;
  w -= std::numbers::pi;  // now in [−π, π)
  if (w <= -std::numbers::pi) w += kTwoPi;
  return w;
}

}  // namespace control
