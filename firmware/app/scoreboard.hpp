#pragma once
/// The scoreboard (docs/scoreboard.md): every controller — the report's and the tuned ones — over
/// the same scenarios (host_sim/scenarios/scoreboard/*.toml), scored against the commanded target from the
/// command time (not against the trajectory's moving η_d) and against the time-optimal bound of the move
/// (control::move_bound). Offline code: allocates, throws config::ConfigError for bad input.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"

namespace firmware::scoreboard {

/// One controller configuration on the board.
struct Entry {
  std::string label;            ///< e.g. "report LQR Q=I"
  std::string controller_file;  ///< resolved path
  bool trajectory = false;      ///< set-point steps smoothed by the trajectory generator
  bool ours = false;            ///< tuned here (false: the report's gains or the earlier default)
  /// The vehicle file (stem) it flies: its gains are that vehicle's (a PID file flies any, listed per board).
  std::string vehicle = "bluerov2_heavy";
};

/// One scenario on the board.
struct Case {
  std::string name;  ///< file stem
  std::string file;  ///< resolved path
  config::Scenario scenario;
  double hold_from_s = 0;  ///< hold_max_err_m is taken from this time on
  std::string vehicle;     ///< stem of the scenario's vehicle file: the entries of that vehicle fly it
  std::string only_entry;  ///< non-empty: only the entry with this label flies it (a long case)
};

/// Whether entry `e` flies case `c` on the board.
[[nodiscard]] bool flies(const Entry& e, const Case& c);

struct Score {
  std::string entry, scenario;
  double bound_s = 0.0;                  ///< control::move_bound of the commanded move (0: a hold)
  std::optional<double> settling_s;      ///< 2 % (floor 1 cm / 0.01 rad), slowest moving DoF; none if never
  std::optional<double> settling_ratio;  ///< settling / bound
  double overshoot_pct = 0.0;            ///< largest over the moving DoFs
  double ss_err_m = 0.0, ss_err_rad = 0.0;  ///< |mean error| over the last second, largest position / angle
  double hold_max_err_m = 0.0;              ///< largest position error from hold_from_s on
  double iae_m_s = 0.0, iae_rad_s = 0.0;  ///< ∫|target − η| dt, summed over x y z / φ θ ψ, while armed
  double energy = 0.0;                    ///< ∑ over thrusters of ∫u² dt (s)
  double saturated_s = 0.0;               ///< time the allocation had to scale the wrench
  uint64_t heap_allocations_after_start = 0;
  bool armed_to_end = true;  ///< false: a failsafe took over (the row says so)
  bool moved = false;        ///< the case commands a move (false: a hold, no settling time)
  /// A vehicle with a battery (T200 + battery cases): the pack's terminal voltage (truth) at the start, its
  /// lowest and at the end, the charge drawn, and the trajectory's acceleration limit (heave, m/s²) of the
  /// first and the last move as planned (it follows the capacity at the measured voltage).
  bool has_pack = false;
  double pack_v_first = 0.0, pack_v_min = 0.0, pack_v_last = 0.0, pack_used_mah = 0.0;
  double first_move_heave_acc = 0.0, last_move_heave_acc = 0.0;
};

/// The board's controllers, paths relative to the repository root `root`.
[[nodiscard]] std::vector<Entry> standard_entries(const std::string& root);
/// The board's scenarios (every host_sim/scenarios/scoreboard/*.toml, in a fixed order).
[[nodiscard]] std::vector<Case> standard_cases(const std::string& root);

/// One DoF of a finished run against the case's last commanded set-point (the definitions of Score's
/// columns).
struct AxisScore {
  bool moved = false;                ///< the commanded move changes this DoF (else no settling or overshoot)
  std::optional<double> settling_s;  ///< into the 2 % band (floor 1 cm / 0.01 rad) for good; none if never
  double overshoot_pct = 0.0;        ///< beyond the target, % of the commanded step
  double ss_err = 0.0;               ///< |mean error| over the last second (m or rad)
  double hold_max_err = 0.0;         ///< largest |error| from the case's hold_from_s on (m or rad)
};
[[nodiscard]] std::array<AxisScore, 6> score_axes(const SimRun& run, const Case& c);
/// Where the scored move starts: the previous set-point, or the start pose when there is one set-point.
[[nodiscard]] control::Vec6 scored_move_start(const config::Scenario& sc);

/// Score a finished run against the case's last commanded set-point (score_axes, the slowest / largest DoF).
[[nodiscard]] Score score_run(const SimRun& run, const Case& c, double bound_s);
/// The same with the run's score_axes already at hand.
[[nodiscard]] Score score_run(const SimRun& run, const Case& c, double bound_s,
                              const std::array<AxisScore, 6>& axes);
/// Run one entry on one case; `keep` (optional) receives the run (for traces).
[[nodiscard]] Score run_one(const Entry& e, const Case& c, SimRun* keep = nullptr);

[[nodiscard]] std::string markdown(const std::vector<Entry>& entries, const std::vector<Case>& cases,
                                   const std::vector<Score>& scores, const std::string& command,
                                   const std::string& extra_sections = "");
[[nodiscard]] std::string json(const std::vector<Score>& scores);

}  // namespace firmware::scoreboard
