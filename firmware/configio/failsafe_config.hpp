#pragma once
/// The `[failsafe]` table: one schema for scenarios (host_sim/scenarios) and the vehicle (its hardware file,
/// read by rov-fw). Keys and defaults: docs/failsafes.md.
#include <string>

#include "firmware/configio/toml_doc.hpp"
#include "firmware/loop/failsafe_config.hpp"

namespace firmware::config {

/// Reads table `table` (absent: f unchanged) into f; unknown keys and out-of-range values are ConfigErrors
/// naming file, key and value.
void parse_failsafe(const TomlDoc& d, const std::string& table, FailsafeConfig& f);

}  // namespace firmware::config
