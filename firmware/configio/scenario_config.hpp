#pragma once
/// Missions for rov-sim (host_sim/scenarios/*.toml; keys in docs/config.md, "Scenario").
#include <string>
#include <vector>

#include "control/types.hpp"
#include "control/vehicle_params.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/loop/loop.hpp"
#include "host_sim/environment.hpp"
#include "host_sim/sim_devices.hpp"

namespace firmware::config {

struct TimedSetpoint {
  double t_s = 0.0;
  control::Setpoint sp{};
};

/// Plant ("truth") parameters that differ from the controller's vehicle file.
struct TruthOverrides {
  double weight_n = 0.0, buoyancy_n = 0.0;  ///< 0 = same as the vehicle file
  double mass_scale = 1.0, added_mass_scale = 1.0, damping_scale = 1.0, inertia_scale = 1.0;
  double thruster_time_constant_s = -1.0;   ///< < 0 = same as the vehicle file
  double free_surface_hull_m = 0.0;         ///< > 0: the plant has a free surface at z = 0 (hull this tall)
};

/// A fault injected at t_s (issue "Failsafes, fault injection"). kind names a host_sim::Faults field or an action.
struct FaultEvent {
  double t_s = 0.0;
  std::string kind;   ///< leak, imu_dropout, depth_dropout, dvl_dropout, imu_nan, depth_nan, imu_stuck, depth_stuck,
                      ///< thruster_dead, thruster_stuck, buoyancy_n, current_ned_mps, link_loss,
                      ///< mag_dropout, mag_disturbance_ned_ut, gyro_bias_radps
  int thruster = -1;  ///< 1…8 for thruster faults
  bool active = true; ///< false clears a fault
  std::vector<double> value;  ///< buoyancy_n: [N]; current_ned_mps, mag_disturbance_ned_ut, gyro_bias_radps: [x, y, z]
};

struct Scenario {
  std::string file;
  std::string name;
  double duration_s = 30.0;
  std::vector<std::string> controller_files;  ///< resolved paths; >1 = variants, each run into DIR/<stem>/
  std::string vehicle_file;                   ///< resolved path
  double rate_hz = 100.0;
  double plant_rate_hz = 1000.0;
  std::string estimator = "truth";            ///< truth | sensors
  double arm_at_s = 0.0;
  uint64_t seed = 1;
  control::Vec6 eta0 = control::Vec6::Zero();
  control::Vec6 nu0 = control::Vec6::Zero();
  std::vector<TimedSetpoint> setpoints;
  /// [setpoints]: trajectory = true smooths every set-point step into a trajectory (firmware/loop/
  /// trajectory_setpoints.hpp) with limits from the allocation: margin of the capacity, jerk time (docs/trajectory.md).
  bool trajectory = false;
  double trajectory_margin = 0.8;
  double trajectory_jerk_time_s = 0.15;
  host_sim::EnvironmentParams environment{};
  TruthOverrides truth{};
  bool dvl = true;
  host_sim::ImuNoise imu_noise{};
  host_sim::DepthNoise depth_noise{};
  host_sim::DvlNoise dvl_noise{};
  /// [sensors] magnetometer keys (docs/config.md): off unless `magnetometer = true`; Earth field, iron, noise.
  bool magnetometer = false;
  host_sim::MagFieldParams mag_field{};
  std::string mag_chip = "mmc5983ma";  ///< --devices chips: the fitted chip, "mmc5983ma" (SPI) or "ak09915" (I²C)
  std::string record_mag;              ///< raw magnetometer samples CSV written by rov-sim ("" = none)
  std::vector<FaultEvent> faults;
  FailsafeConfig failsafe{};  ///< [failsafe]: actions and limits (defaults in docs/failsafes.md)
};


[[nodiscard]] Scenario parse_scenario(const TomlDoc& doc);
/// [sensors] magnetometer keys of a scenario (called by parse_scenario).
void parse_scenario_magnetometer(const TomlDoc& d, Scenario& s);
[[nodiscard]] Scenario load_scenario(const std::string& path);

/// The plant's vehicle: the controller's vehicle with the scenario's truth overrides applied.
[[nodiscard]] control::VehicleParams apply_truth(control::VehicleParams p, const TruthOverrides& t);

}  // namespace firmware::config
