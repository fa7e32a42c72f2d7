#pragma once
/// Step-response metrics of a run, per DoF, measured on the plant's truth against the last set-point change.
#include <array>
#include <optional>
#include <vector>

#include "firmware/loop/log_ring.hpp"

namespace firmware {

struct DofMetrics {
  double final = 0.0;              ///< value at the end of the run
  double target = 0.0;             ///< last set-point
  double steady_state_error = 0.0; ///< |mean(y) − target| over the last second
  double overshoot_pct = 0.0;      ///< beyond the target, in % of the last step (0 when the step is < 1 mm/mrad)
  std::optional<double> settling_time_s;  ///< from the last set-point change to the last entry into the 2 % band
  double iae = 0.0;                ///< ∫|target(t) − y(t)| dt while armed
};

struct ThrusterMetrics {
  double final = 0.0;
  double max_abs = 0.0;
};

/// Band of the 2 % settling criterion: 2 % of the step, but not below 1 cm / 0.01 rad (a hold with no step).
inline constexpr double kSettlingBandFloor = 0.01;

[[nodiscard]] std::array<DofMetrics, 6> dof_metrics(const std::vector<LogRecord>& rec);
[[nodiscard]] std::array<ThrusterMetrics, 8> thruster_metrics(const std::vector<LogRecord>& rec);

}  // namespace firmware
