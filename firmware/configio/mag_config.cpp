#include "firmware/configio/mag_config.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "control/linalg/decompositions.hpp"
#include "firmware/configio/vehicle_config.hpp"

namespace firmware::config {

constexpr double kDeg = std::numbers::pi / 180.0;

control::Mat3 parse_mat3(const TomlDoc& d, const std::string& key) {
  const Eigen::MatrixXd m = d.matrix(key, 3, 3);
  control::Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return r;
}

/// A soft-iron matrix must be a plausible distortion: symmetric, positive definite, not far from a scaled
/// identity.
void check_soft_iron(const TomlDoc& d, const std::string& key, const control::Mat3& m) {
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-6 * m.cwiseAbs().maxCoeff())
    d.fail(key, "must be symmetric (an ellipsoid's shape; magcal writes it so)");
  const Eigen::VectorXd ev = control::linalg::symmetric_eigenvalues(m);
  if (!(ev.minCoeff() > 0)) d.fail(key, "must be positive definite");
  if (ev.maxCoeff() / ev.minCoeff() > 5.0)
    d.fail(key, "axis ratio over 5: that is not soft iron, recalibrate");
}

double number_in_range(const TomlDoc& d, const std::string& key, double fallback, double lo, double hi) {
  const double v = d.number_or(key, fallback);
  if (!(v >= lo && v <= hi)) {
    char rule[96];
    std::snprintf(rule, sizeof rule, "must be within [%g, %g]", lo, hi);
    d.fail(key, rule);
  }
  return v;
}
VehicleMagnetometer parse_vehicle_magnetometer(const TomlDoc& d) {
  VehicleMagnetometer v;
  if (!d.has("magnetometer")) return v;
  v.present = true;
  d.check_known("magnetometer", {"enabled", "hard_iron_ut", "soft_iron", "declination_deg", "field_ut",
                                 "inclination_deg", "fit_residual_pct", "samples", "kp_heading", "ki_bias",
                                 "norm_tolerance", "inclination_tolerance_deg", "timeout_s"});
  auto& f = v.fusion;
  f.enabled = d.boolean_or("magnetometer.enabled", true);
  if (d.has("magnetometer.hard_iron_ut")) {
    f.calibration.hard_iron_ut = d.vec<3>("magnetometer.hard_iron_ut");
    if (f.calibration.hard_iron_ut.norm() > 2000.0)
      d.fail("magnetometer.hard_iron_ut", "an offset over 2000 µT saturates every sensor: recalibrate");
  }
  if (d.has("magnetometer.soft_iron")) {
    f.calibration.soft_iron = parse_mat3(d, "magnetometer.soft_iron");
    check_soft_iron(d, "magnetometer.soft_iron", f.calibration.soft_iron);
  }
  f.declination_rad = number_in_range(d, "magnetometer.declination_deg", 0.0, -180.0, 180.0) * kDeg;
  f.expected_norm_ut = d.number_or("magnetometer.field_ut", 0.0);
  if (f.expected_norm_ut != 0.0 && !(f.expected_norm_ut >= 10.0 && f.expected_norm_ut <= 100.0))
    d.fail("magnetometer.field_ut", "must be 0 (learn at run time) or an Earth field in [10, 100] µT");
  if (d.has("magnetometer.inclination_deg"))
    f.expected_inclination_rad = number_in_range(d, "magnetometer.inclination_deg", 0.0, -90.0, 90.0) * kDeg;
  (void)d.number_or("magnetometer.fit_residual_pct", 0.0);
  (void)d.integer_or("magnetometer.samples", 0);
  f.kp_heading = number_in_range(d, "magnetometer.kp_heading", f.kp_heading, 0.0, 10.0);
  f.ki_bias = number_in_range(d, "magnetometer.ki_bias", f.ki_bias, 0.0, 10.0);
  f.norm_tolerance = number_in_range(d, "magnetometer.norm_tolerance", f.norm_tolerance, 0.005, 1.0);
  f.inclination_tolerance_rad =
      number_in_range(d, "magnetometer.inclination_tolerance_deg", f.inclination_tolerance_rad / kDeg, 0.1, 90.0) *
      kDeg;
  f.timeout_s = number_in_range(d, "magnetometer.timeout_s", f.timeout_s, 0.1, 3600.0);
  return v;
}

VehicleMagnetometer load_vehicle_magnetometer(const std::string& path) {
  return parse_vehicle_magnetometer(TomlDoc::load(path));
}

std::string magnetometer_table_toml(const MagCalibrationRecord& r) {
  std::ostringstream o;
  char buf[160];
  o << "[magnetometer]  # written by rov-design magcal (docs/magnetometer.md)\n";
  const control::Vec3& b = r.calibration.hard_iron_ut;
  std::snprintf(buf, sizeof buf, "hard_iron_ut = [%.4f, %.4f, %.4f]\n", b(0), b(1), b(2));
  o << buf << "soft_iron = [";
  for (int i = 0; i < 3; ++i) {
    const auto& s = r.calibration.soft_iron;
    std::snprintf(buf, sizeof buf, "%s[%.6f, %.6f, %.6f]", i ? ", " : "", s(i, 0), s(i, 1), s(i, 2));
    o << buf;
  }
  o << "]\n";
  std::snprintf(buf, sizeof buf, "declination_deg = %.3f\nfield_ut = %.3f\n", r.declination_deg, r.field_ut);
  o << buf;
  if (std::isfinite(r.inclination_deg)) {
    std::snprintf(buf, sizeof buf, "inclination_deg = %.3f\n", r.inclination_deg);
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "fit_residual_pct = %.4f\nsamples = %zu\n", r.fit_residual_pct, r.samples);
  o << buf;
  return o.str();
}

void write_vehicle_magnetometer(const std::string& path, const MagCalibrationRecord& r) {
  std::istringstream in(read_input_file(path, kMaxConfigBytes));
  std::string line, kept;
  bool skipping = false;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    const bool header = first != std::string::npos && line[first] == '[';
    if (header) skipping = line.compare(first, 14, "[magnetometer]") == 0;
    if (!skipping) kept += line + "\n";
  }
  while (kept.size() >= 2 && kept[kept.size() - 1] == '\n' && kept[kept.size() - 2] == '\n') kept.pop_back();
  const std::string text = kept + "\n" + magnetometer_table_toml(r);
  // The new file must still be a valid vehicle with a valid [magnetometer] before it replaces the old one.
  const TomlDoc doc = TomlDoc::parse(text, path);
  (void)parse_vehicle(doc);
  (void)parse_vehicle_magnetometer(doc);
  const std::string tmp = path + ".magcal.tmp";
  {
    std::ofstream out(tmp);
    if (!out || !(out << text) || !out.flush()) throw ConfigError(path + ": cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace firmware::config
