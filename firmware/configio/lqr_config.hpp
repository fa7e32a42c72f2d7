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

/// What a gains file holds besides the gains: where they came from, so a stale file is refused.
struct LqrGainsFile {
  control::LqrGains gains;
  std::string vehicle_file;
  std::string vehicle_hash;  ///< file_hash(vehicle_file) at design time
  std::string controller_file;
  std::string controller_hash;  ///< file_hash(controller_file) at design time (its weights and design points)
  double weight_n = 0.0, buoyancy_n = 0.0;  ///< W and B of the design (after --weight-n/--buoyancy-n)
  bool added_mass = true;                   ///< false: designed with --no-added-mass
};

inline constexpr int kLqrGainsVersion = 2;

/// The gains file as TOML text (numbers round-trip exactly).
[[nodiscard]] std::string lqr_gains_toml(const LqrGainsFile& f);
/// The same gains as a C++ header defining `inline control::LqrGains <function_name>()`, for compiling in.
[[nodiscard]] std::string lqr_gains_header(const LqrGainsFile& f, const std::string& function_name);
void write_text_file(const std::string& path, const std::string& text);

/// The command that writes a gains file for this vehicle and controller file (quoted in refusals).
[[nodiscard]] std::string lqr_gains_command(const std::string& vehicle_path,
                                            const std::string& controller_path,
                                            const std::string& gains_path);

/// Parse a gains file. Non-empty `vehicle_path` / `controller_path`: refuse it unless it was designed from
/// those files (gains.vehicle_hash / gains.controller_hash equal their file_hash); the refusal names the key,
/// the hash found and the hash expected and quotes the rov-design command that regenerates it.
[[nodiscard]] LqrGainsFile parse_lqr_gains(const TomlDoc& doc, const std::string& vehicle_path,
                                           const std::string& controller_path);
[[nodiscard]] LqrGainsFile load_lqr_gains(const std::string& path, const std::string& vehicle_path,
                                          const std::string& controller_path);

/// Largest real part (1/s) an eigenvalue of a loaded gain's continuous closed loop A − B·K may have.
inline constexpr double kMaxClosedLoopRealPart = -1e-6;

/// Stability of one gain matrix of a gains file (k, or k_lqi when `lqi`) at its design point.
struct LqrGainStability {
  int point = 0;
  bool lqi = false;
  double roll_rad = 0.0, pitch_rad = 0.0;
  control::ClosedLoopStability s;
};

/// Every design point's k (and k_lqi when has_lqi) on the linearisation of vehicle p at that point
/// (control::linearize_analytic), with the loop sampled at loop_rate_hz (control::lqr_closed_loop_stability).
[[nodiscard]] std::vector<LqrGainStability> lqr_gains_stability(const control::LqrGains& g,
                                                                const control::VehicleParams& p,
                                                                double loop_rate_hz);

/// "closed loop unstable: eigenvalue … at design point roll=…, pitch=…" when `s` fails a check (continuous
/// real part ≥ kMaxClosedLoopRealPart, or sampled spectral radius ≥ exp(kMaxClosedLoopRealPart·T)); empty
/// when it passes.
[[nodiscard]] std::string lqr_instability(const LqrGainStability& s, double loop_rate_hz);

/// A gains file as the firmware flies it: parse_lqr_gains against both files, then the design's W and B must
/// equal `vehicle`'s and its added mass must have been on (a file made with --weight-n, --buoyancy-n or
/// --no-added-mass is refused: the controller would fly a model it does not have), and every gain's closed
/// loop on `vehicle`'s linearisation must be stable, continuous and sampled at loop_rate_hz (a hand-edited K,
/// e.g. negated or scaled up, is refused). Each refusal is a ConfigError naming the gains file, the key, the
/// value found and the value expected, and the rov-design command that regenerates the file.
[[nodiscard]] LqrGainsFile load_flight_gains(const std::string& gains_path,
                                             const std::string& controller_path,
                                             const std::string& vehicle_path,
                                             const control::VehicleParams& vehicle, double loop_rate_hz);

/// The vehicle the gains were designed for (W, B, added mass of the design), e.g. for the trim g(η_d).
[[nodiscard]] control::VehicleParams design_vehicle(control::VehicleParams p, const LqrGainsFile& f);

}  // namespace firmware::config
