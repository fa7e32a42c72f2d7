#pragma once
/// rov-log: reads flight logs (docs/flight-log.md). info (files, duration, schema, drops, events), csv
/// (selected fields of one record type), plot (rov-sim's figures: its log.csv layout fed to
/// host_sim/plot_run.py), summary (rov-sim's summary.json metrics, firmware/app/metrics, of the logged run).
#include <iosfwd>
#include <string>
#include <vector>

#include "firmware/app/sim_runner.hpp"
#include "firmware/flightlog/log_reader.hpp"
#include "firmware/flightlog/rov_log_program.hpp"

namespace firmware::flightlog {

/// The logged run as rov-sim's SimRun: records (the plant's truth when logged, else the estimate, as
/// `measured_on` says), moves, events, step timing; what a log does not hold stays unknown (NaN → null in
/// JSON). At most max_records records kept, evenly spaced, as rov-sim does.
struct LoggedRun {
  SimRun run;
  std::string measured_on;  ///< "truth" (rov-sim) or "estimate" (a vehicle)
};
[[nodiscard]] LoggedRun logged_run(const LogFile& f, uint64_t max_records = 200000);

/// The state records in rov-sim's log.csv layout (kLogCsvHeader, format_log_row) into `path`. Returns the
/// rows written; throws OutputError when a write fails.
std::size_t write_sim_csv(const LogFile& f, const std::string& path);

}  // namespace firmware::flightlog
