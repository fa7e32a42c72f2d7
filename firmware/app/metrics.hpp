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

/// One commanded move of a mission: the scenario's set-point `to` at t_s, reached from the previous set-point
/// `from` (the first from the start pose), and the time-optimal bound of that rest-to-rest move
/// (control::move_bound, `rov-design bound`).
struct Move {
  double t_s = 0.0;
  control::Vec6 from = control::Vec6::Zero();
  control::Vec6 to = control::Vec6::Zero();
  double bound_s = 0.0;
};

/// How one move was flown, on the plant's truth against the commanded target (not a trajectory's moving
/// reference), from the command (or arming, when later) to the next command or the end of the run.
struct MoveMetrics {
  Move move;
  double start_s = 0.0;  ///< measured from: max(command, first armed record)
  double end_s = 0.0;    ///< next command or end of the run
  /// Per axis: from start_s to the last entry into the band max(2 % of that axis' commanded step, 1 cm /
  /// 0.01 rad); 0 when it never left it, nullopt when it is outside at end_s ("never").
  std::array<std::optional<double>, 6> settling_s{};
  std::optional<double> settled_s;  ///< the slowest axis; nullopt unless every axis settled
  double overshoot_pct = 0.0;  ///< largest over the axes commanded to move (≥ 1 mm / 1 mrad), % of their step
  double hold_max_err_m = 0.0;      ///< max |x, y, z error| over the last hold_window_s before end_s
  double hold_max_err_rad = 0.0;    ///< max |φ, θ, ψ error| over the same window
};

/// Length of the hold window of move_metrics.
inline constexpr double kHoldWindowS = 5.0;

[[nodiscard]] std::vector<MoveMetrics> move_metrics(const std::vector<LogRecord>& rec, const std::vector<Move>& moves);

}  // namespace firmware
