#pragma once
/// LQR/LQI design from a controller file at start-up (rov-sim experiments, rov-design): the CARE, in the
/// design library. The flight program does not link this; it flies gains files (lqr_config.hpp,
/// load_flight_gains).
#include <string>
#include <vector>

#include "control/lqr/lqr_design.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/configio/lqr_config.hpp"

namespace firmware::config {

/// Design every point of the config for vehicle p; refuses (ConfigError naming the key of `doc`) operating
/// points the thrusters cannot hold, weights that make the problem ill-posed, or a CARE that does not solve.
[[nodiscard]] std::vector<control::LqrPointDesign> design_lqr(const control::VehicleParams& p,
                                                              const LqrConfig& cfg, const TomlDoc& doc);

/// design_lqr packed into the loop's fixed-size gains: the LqrDesigner of make_controller.
[[nodiscard]] control::LqrGains design_lqr_gains(const control::VehicleParams& p, const LqrConfig& cfg,
                                                 const TomlDoc& doc);

/// `rov-design lqr`'s design (and the scoreboard's identified vehicle's): every design point of the
/// controller file for vehicle `p` (loaded from `vehicle_path`, W/B possibly overridden) and the gains file
/// for it (hashes of both files). Throws ConfigError naming the controller file's key for a design it
/// refuses.
struct LqrDesign {
  std::vector<control::LqrPointDesign> designs;
  LqrGainsFile file;
};
[[nodiscard]] LqrDesign design_lqr_gains_file(const control::VehicleParams& p,
                                              const std::string& vehicle_path,
                                              const std::string& controller_path, bool added_mass);

}  // namespace firmware::config

namespace firmware {
/// make_controller may design LQR/LQI gains at start (the simulator, tools).
inline constexpr LqrDesigner kDesignAtStartAllowed = &config::design_lqr_gains;
}  // namespace firmware
