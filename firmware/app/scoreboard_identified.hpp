#pragma once
/// The scoreboard's "identified vehicle" section (docs/scoreboard.md; docs/identification.md, "Identified vs
/// shipped on the mismatched plant"): issue 22's closed loop at scoreboard time. The identification manoeuvre
/// (host_sim/scenarios/identify/identification.toml) flies once on the plant of
/// host_sim/scenarios/scoreboard/step_identified.toml (sensors mode, the simulated sensors' noise), its
/// flight log is fitted as `rov-design identify --keep K_p,M_q` fits it, the tuned LQI is designed on the
/// identified vehicle file as `rov-design lqr` designs it, and the case's step is flown on that plant by the
/// tuned LQI of the shipped file and of the identified one. Offline code (design library, flight-log reader):
/// allocates, throws config::ConfigError for bad input and std::runtime_error when the identification refuses
/// its flight.
#include <array>
#include <string>
#include <vector>

#include "control/ident/identify.hpp"
#include "firmware/app/scoreboard.hpp"

namespace firmware::scoreboard {

struct IdentifiedRow {
  std::string label;        ///< e.g. "LQI tuned, identified file + trajectory"
  bool identified = false;  ///< designed on the identified file (false: the shipped file's gains)
  bool trajectory = false;
  Score score;
  std::array<AxisScore, 6> axes{};
};

struct IdentifiedBoard {
  Case c;                               ///< step_identified
  std::string shipped_vehicle_file;     ///< the case's vehicle file (the prior and the plant's base)
  std::string shipped_controller_file;  ///< firmware/config/lqi_tuned.toml
  /// Written into the work folder: the identified vehicle file, a copy of the controller file and the gains
  /// rov-design lqr designs for the two (the file the copy names).
  std::string vehicle_file, controller_file, gains_file;
  control::VehicleParams shipped, plant;
  control::ident::Result fit;
  double bound_s = 0.0;        ///< control::move_bound of the step on the plant
  double ident_cpu_s = 0.0;    ///< CPU time of the identification flight, its log and the fit
  double flights_cpu_s = 0.0;  ///< CPU time of the design and the scored flights
  std::vector<IdentifiedRow> rows;
};

/// The identified board, files and the identification flight's log under `work_dir` (created; its flight log
/// folder is emptied first).
[[nodiscard]] IdentifiedBoard identified_board(const std::string& root, const std::string& work_dir);

/// The section of docs/scoreboard.md: the identified values against the file's and the plant's, and the rows.
[[nodiscard]] std::string identified_markdown(const IdentifiedBoard& b);

/// The rows as scoreboard.json scores (scenario step_identified, controller the row's label).
[[nodiscard]] std::vector<Score> identified_scores(const IdentifiedBoard& b);

}  // namespace firmware::scoreboard
