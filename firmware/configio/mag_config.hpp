#pragma once
/// Magnetometer configuration: the vehicle file's [magnetometer] table (calibration from `rov-design magcal`,
/// declination, reference field, fusion gains). Keys in
/// docs/config.md, the law in docs/magnetometer.md.
#include <string>

#include "control/estimation/estimator.hpp"
#include "firmware/configio/toml_doc.hpp"

namespace firmware::config {

struct VehicleMagnetometer {
  bool present = false;               ///< the file has a [magnetometer] table
  control::MagFusionParams fusion{};  ///< defaults when absent (identity calibration, zero declination)
};

[[nodiscard]] VehicleMagnetometer parse_vehicle_magnetometer(const TomlDoc& doc);
[[nodiscard]] VehicleMagnetometer load_vehicle_magnetometer(const std::string& vehicle_path);

/// Checked readers shared with the scenario's simulated iron: a 3×3 matrix (three rows of three), a
/// soft-iron matrix (symmetric positive definite, well conditioned), a number within [lo, hi].
[[nodiscard]] control::Mat3 parse_mat3(const TomlDoc& d, const std::string& key);
void check_soft_iron(const TomlDoc& d, const std::string& key, const control::Mat3& m);
[[nodiscard]] double number_in_range(const TomlDoc& d, const std::string& key, double fallback, double lo, double hi);

/// What magcal writes: a [magnetometer] table.
struct MagCalibrationRecord {
  control::MagCalibration calibration{};
  double declination_deg = 0.0;
  double field_ut = 0.0;         ///< reference |B| (the fit's radius)
  double inclination_deg = 0.0;  ///< NaN: not written (learned at run time)
  double fit_residual_pct = 0.0;
  std::size_t samples = 0;
};
[[nodiscard]] std::string magnetometer_table_toml(const MagCalibrationRecord& r);
/// Replace (or append) the [magnetometer] table of a vehicle file, keeping every other line as it was. The
/// result is parsed again before the file is replaced (written to a temporary file, then renamed).
void write_vehicle_magnetometer(const std::string& vehicle_path, const MagCalibrationRecord& r);

}  // namespace firmware::config
