#pragma once
/// The flight-log side of `rov-design identify` (docs/identification.md): the samples of control::ident from
/// the logs' state records (through the one flight-log reader), and the identified vehicle file.
#include <string>
#include <vector>

#include "control/ident/identify.hpp"
#include "control/vehicle_params.hpp"
#include "firmware/flightlog/log_reader.hpp"

namespace firmware::design {

/// One sample per state record: the estimate, and τ = T·f for the commands as written: each thruster's force
/// by the thruster model the plant applies (thrusters::command_thrust_n with the allocator's and the plant's
/// thruster scale; a T200 vehicle's at the battery record's voltage, the latest valid one at or before the
/// step, the vehicle's nominal pack voltage before the first or without any). A step is usable when the
/// output reports itself armed with no failed thruster. Throws config::ConfigError naming the log when it has
/// no state records or misses a field. `warning`, when given, is set when a T200 vehicle's log has no valid
/// battery record.
[[nodiscard]] std::vector<control::ident::Sample> identification_samples(
    const flightlog::LogFile& log, const control::VehicleParams& vehicle, std::string* warning = nullptr);

/// The vehicle file `vehicle_path` with the [vehicle] keys identification sets replaced by `v`'s (added_mass,
/// linear_damping, quadratic_damping, buoyancy_n, cg_m, thruster_time_constant_s); every other line kept. The
/// text is parsed and validated as a vehicle before it is returned.
[[nodiscard]] std::string identified_vehicle_toml(const std::string& vehicle_path,
                                                  const control::VehicleParams& v,
                                                  const std::string& comment);

}  // namespace firmware::design
