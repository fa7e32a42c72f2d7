#pragma once
/// Subcommands of `rov-design`, the home of every offline design tool. Each file cmd_<name>.cpp adds one.
#include <string>
#include <vector>

#include "control/lqr/lqr_design.hpp"
#include "control/vehicle_params.hpp"
#include "firmware/configio/lqr_config.hpp"

namespace firmware::cli {
class App;
}

namespace firmware::design {

void add_model_command(cli::App& app);
void add_allocation_command(cli::App& app);
void add_lqr_command(cli::App& app);
void add_zn_command(cli::App& app);
void add_magcal_command(cli::App& app);
void add_bound_command(cli::App& app);
void add_identify_command(cli::App& app);

/// `rov-design lqr`'s design: every design point of the controller file for vehicle `p` (loaded from
/// `vehicle_path`, W/B possibly overridden) and the gains file for it (hashes of both files). Throws
/// config::ConfigError naming the controller file's key for a design it refuses.
struct LqrDesign {
  std::vector<control::LqrPointDesign> designs;
  config::LqrGainsFile file;
};
[[nodiscard]] LqrDesign design_lqr_gains_file(const control::VehicleParams& p,
                                              const std::string& vehicle_path,
                                              const std::string& controller_path, bool added_mass);

}  // namespace firmware::design
