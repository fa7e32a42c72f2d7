#pragma once
/// LQR/LQI controller configuration (`[lqr]`, `[lqi]` of a controller TOML; keys in docs/config.md) and the
/// gains file that `rov-design lqr` writes and the firmware loads. Start-up/offline code: allocates and
/// throws ConfigError.
#include <string>
#include <vector>

#include "control/lqr/lqr_design.hpp"
#include "control/lqr/lqr_gains.hpp"
#include "control/vehicle_params.hpp"
#include "firmware/configio/toml_doc.hpp"

namespace firmware::config {

struct LqrConfig {
  control::LqrWeights weights;  ///< q 12×12, r 6×6, q_integral 6×6 or empty
  std::vector<std::array<double, 2>> design_points_rad{{0.0, 0.0}};  ///< [roll, pitch] operating points
  control::Vec6 integral_limit = control::Vec6::Constant(5.0);
  bool lqi = false;  ///< an [lqi] table was given
};

/// Largest |pitch| of a design point: T_Θ (Euler rates) is singular at ±90°, and the linearisation degrades
/// well before.
inline constexpr double kMaxDesignPitchRad = 1.4;

/// A weight: n numbers (its diagonal) or n rows of n (a full matrix). Checked: finite, symmetric; `psd` true
/// demands positive semidefinite, false positive definite. The error names the key.
[[nodiscard]] Eigen::MatrixXd parse_weight(const TomlDoc& doc, const std::string& key, int n, bool psd);

[[nodiscard]] LqrConfig parse_lqr_config(const TomlDoc& doc);
[[nodiscard]] LqrConfig load_lqr_config(const std::string& path);

/// Design every point of the config for vehicle p; refuses (ConfigError naming the key of `doc`) operating
/// points the thrusters cannot hold, weights that make the problem ill-posed, or a CARE that does not solve.
[[nodiscard]] std::vector<control::LqrPointDesign> design_lqr(const control::VehicleParams& p,
                                                              const LqrConfig& cfg, const TomlDoc& doc);

/// What a gains file holds besides the gains: where they came from, so a stale file is refused.
struct LqrGainsFile {
  control::LqrGains gains;
  std::string vehicle_file;
  std::string vehicle_hash;  ///< file_hash(vehicle_file) at design time
  std::string controller_file;
  double weight_n = 0.0, buoyancy_n = 0.0;  ///< W and B of the design (after --weight-n/--buoyancy-n)
  bool added_mass = true;                   ///< false: designed with --no-added-mass
};

inline constexpr int kLqrGainsVersion = 1;

/// The gains file as TOML text (numbers round-trip exactly).
[[nodiscard]] std::string lqr_gains_toml(const LqrGainsFile& f);
/// The same gains as a C++ header defining `inline control::LqrGains <function_name>()`, for compiling in.
[[nodiscard]] std::string lqr_gains_header(const LqrGainsFile& f, const std::string& function_name);
void write_text_file(const std::string& path, const std::string& text);

/// Parse a gains file; when `vehicle_path` is non-empty, refuse it unless it was designed from that file
/// (hash).
[[nodiscard]] LqrGainsFile parse_lqr_gains(const TomlDoc& doc, const std::string& vehicle_path);
[[nodiscard]] LqrGainsFile load_lqr_gains(const std::string& path, const std::string& vehicle_path);

/// The vehicle the gains were designed for (W, B, added mass of the design), e.g. for the trim g(η_d).
[[nodiscard]] control::VehicleParams design_vehicle(control::VehicleParams p, const LqrGainsFile& f);

}  // namespace firmware::config
