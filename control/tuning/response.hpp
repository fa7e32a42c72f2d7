#pragma once
/// A recorded response of a P-only closed loop and what the Ziegler–Nichols search reads from it. Offline
/// design code (rov-design zn): allocates freely, never runs in the control loop.
#include <cstddef>
#include <string>
#include <vector>

namespace control::tuning {

/// Uniformly sampled output of one experiment.
struct Response {
  double dt_s = 0.0;       ///< sample spacing
  std::vector<double> y;   ///< output samples, y[k] at t = k·dt_s
  bool diverged = false;   ///< stopped early: |y − y₀| exceeded the divergence bound
  bool saturated = false;  ///< an actuator limit was hit (the loop was not linear during the experiment)
};

enum class OscillationKind {
  kNone,      ///< fewer than two full swings before the response settled: no oscillation to speak of
  kDecaying,  ///< oscillation whose swings shrink: the loop is stable at this gain
  kGrowing,   ///< oscillation whose swings grow: the loop is unstable at this gain
};

struct OscillationAnalysis {
  OscillationKind kind = OscillationKind::kNone;
  double growth_per_period = 0.0;  ///< ln(swing_{j+2}/swing_j), averaged over the later half of the record
  double period_s = 0.0;           ///< mean time between extrema two apart (0 when kind == kNone)
  std::size_t extrema = 0;         ///< extrema found (after dropping those at noise level)
};

/// Find the extrema (parabolic interpolation), drop those at round-off level, classify by swing growth.
[[nodiscard]] OscillationAnalysis analyse_oscillation(const Response& r);

[[nodiscard]] const char* to_string(OscillationKind k) noexcept;

}  // namespace control::tuning
