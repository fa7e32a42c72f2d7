// rov-design magcal: hard- and soft-iron calibration of the magnetometer from a recording of raw samples
// (rov-sim --record-mag, rov-fw --record-mag), by an ellipsoid least-squares fit
// (control/estimation/mag_fit.hpp). Refuses recordings that do not cover enough attitudes or do not fit an
// ellipsoid; otherwise writes the [magnetometer] table of the vehicle file (docs/magnetometer.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "control/estimation/mag_fit.hpp"
#include "firmware/configio/mag_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"
#include "firmware/util/json.hpp"

namespace firmware::design {

namespace {

struct MagcalArgs {
  std::string samples, vehicle;
  double declination_deg = std::nan("");
  double inclination_deg = std::nan("");
  double field_ut = 0.0;
  double min_coverage = 0.85, max_residual_pct = 5.0;
  std::size_t min_samples = 200;
  bool dry_run = false, json = false;
};

/// t_s,mx_ut,my_ut,mz_ut (header optional) or mx,my,mz; blank lines and # comments skipped.
std::vector<control::Vec3> read_samples(const std::string& path) {
  // A recording at 100 Hz for an hour is ~15 MB.
  std::istringstream in(config::read_input_file(path, std::size_t{64} << 20));
  std::vector<control::Vec3> out;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    bool numeric = true;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || !std::isfinite(x)) numeric = false;
      v.push_back(x);
    }
    if (!numeric) {
      if (line_no == 1) continue;  // header
      throw config::ConfigError(path + ": line " + std::to_string(line_no) + " = \"" + line +
                                "\": must be numbers t_s,mx_ut,my_ut,mz_ut (or mx_ut,my_ut,mz_ut)");
    }
    if (v.size() != 3 && v.size() != 4)
      throw config::ConfigError(path + ": line " + std::to_string(line_no) + " = \"" + line +
                                "\": must have 3 or 4 columns");
    const std::size_t o = v.size() - 3;
    out.emplace_back(v[o], v[o + 1], v[o + 2]);
  }
  return out;
}

void run_magcal(const MagcalArgs& a) {
  if (!(a.min_coverage > 0.0 && a.min_coverage <= 1.0))
    config::fail_value("magcal", "--min-coverage", std::to_string(a.min_coverage), "must be in (0, 1]");
  if (!(a.max_residual_pct > 0.0))
    config::fail_value("magcal", "--max-residual-pct", std::to_string(a.max_residual_pct), "must be > 0");
  if (a.field_ut != 0.0 && !(a.field_ut >= 10.0 && a.field_ut <= 100.0))
    config::fail_value("magcal", "--field-ut", std::to_string(a.field_ut),
                       "must be 0 (from the fit) or an Earth field in [10, 100] µT");
  if (std::isfinite(a.declination_deg) && std::abs(a.declination_deg) > 180.0)
    config::fail_value("magcal", "--declination-deg", std::to_string(a.declination_deg),
                       "must be within ±180");
  if (std::isfinite(a.inclination_deg) && std::abs(a.inclination_deg) > 90.0)
    config::fail_value("magcal", "--inclination-deg", std::to_string(a.inclination_deg),
                       "must be within ±90");
  if (a.vehicle.empty() && !a.dry_run)
    config::fail_value("magcal", "--vehicle", "", "required unless --dry-run (the file magcal writes into)");

  const std::vector<control::Vec3> raw = read_samples(a.samples);
  control::MagFitOptions opt;
  opt.field_ut = a.field_ut;
  opt.min_samples = a.min_samples;
  opt.min_coverage = a.min_coverage;
  opt.max_residual_pct = a.max_residual_pct;
  const control::MagFitResult r = control::fit_magnetometer(raw, opt);

  config::MagCalibrationRecord rec;
  rec.calibration = r.calibration;
  rec.field_ut = r.radius_ut;
  rec.fit_residual_pct = r.residual_pct;
  rec.samples = r.samples;
  rec.declination_deg = 0.0;
  rec.inclination_deg = a.inclination_deg;
  if (!a.vehicle.empty()) {
    // Declination (and inclination) from the vehicle file unless given: they are site data, not fit results.
    const config::VehicleMagnetometer old = config::load_vehicle_magnetometer(a.vehicle);
    rec.declination_deg = old.fusion.declination_rad * 180.0 / 3.14159265358979323846;
    if (!std::isfinite(rec.inclination_deg) && std::isfinite(old.fusion.expected_inclination_rad))
      rec.inclination_deg = old.fusion.expected_inclination_rad * 180.0 / 3.14159265358979323846;
  }
  if (std::isfinite(a.declination_deg)) rec.declination_deg = a.declination_deg;
  const bool ok = r.status == control::MagFitStatus::kOk;
  const bool written = ok && !a.dry_run;
  if (written) config::write_vehicle_magnetometer(a.vehicle, rec);

  if (a.json) {
    std::cout << json::Object()
                     .str("status", control::to_string(r.status))
                     .boolean("ok", ok)
                     .num("samples", static_cast<double>(r.samples))
                     .raw("hard_iron_ut", json::vector(r.calibration.hard_iron_ut))
                     .raw("soft_iron", json::matrix(r.calibration.soft_iron))
                     .num("field_ut", r.radius_ut)
                     .num("fit_residual_pct", r.residual_pct)
                     .num("coverage", r.coverage)
                     .num("axis_ratio", r.axis_ratio)
                     .num("declination_deg", rec.declination_deg)
                     .boolean("written", written)
                     .str()
              << "\n";
  } else {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "magcal: %zu samples, coverage %.0f %%, fit residual %.3f %% of |B| = %.2f µT\n", r.samples,
                  100.0 * r.coverage, r.residual_pct, r.radius_ut);
    std::cout << buf;
    const control::Vec3& b = r.calibration.hard_iron_ut;
    std::snprintf(buf, sizeof buf, "hard iron [%.3f, %.3f, %.3f] µT\nsoft iron", b(0), b(1), b(2));
    std::cout << buf;
    for (int i = 0; i < 3; ++i) {
      const auto& s = r.calibration.soft_iron;
      std::snprintf(buf, sizeof buf, " [%.5f %.5f %.5f]", s(i, 0), s(i, 1), s(i, 2));
      std::cout << buf;
    }
    std::cout << "\n"
              << (written ? "written to " + a.vehicle + " [magnetometer]\n"
                          : (ok ? std::string("not written (--dry-run)\n") : std::string("")));
  }
  if (!ok)
    throw config::ConfigError(a.samples + ": samples = " + std::to_string(r.samples) + " (coverage " +
                              std::to_string(static_cast<int>(std::lround(100.0 * r.coverage))) +
                              " %, residual " + std::to_string(r.residual_pct) + " %): refused, " +
                              control::to_string(r.status));
}

}  // namespace

void add_magcal_command(cli::App& app) {
  auto a = std::make_shared<MagcalArgs>();
  cli::App* sub = app.add_subcommand(
      "magcal",
      "magnetometer hard/soft-iron calibration: ellipsoid fit of raw samples, written to the vehicle file");
  sub->add_option("--samples", a->samples,
                  "CSV of raw samples: t_s,mx_ut,my_ut,mz_ut (rov-sim/rov-fw --record-mag)")
      ->required()
      ->check(cli::existing_file());
  sub->add_option("--vehicle", a->vehicle, "vehicle TOML whose [magnetometer] table is replaced")
      ->check(cli::existing_file());
  sub->add_option("--declination-deg", a->declination_deg,
                  "magnetic declination at the site, east positive (default: the vehicle file's, else 0)");
  sub->add_option("--inclination-deg", a->inclination_deg,
                  "field inclination at the site (default: the vehicle file's, else learned at run time)");
  sub->add_option("--field-ut", a->field_ut,
                  "Earth field strength at the site (scales the soft-iron matrix; 0 = the fit's mean radius)")
      ->capture_default_str();
  sub->add_option("--min-coverage", a->min_coverage, "share of the 14 direction cells that must hold samples")
      ->capture_default_str();
  sub->add_option("--max-residual-pct", a->max_residual_pct, "largest RMS radius error accepted (%)")
      ->capture_default_str();
  sub->add_option("--min-samples", a->min_samples, "fewest samples accepted")->capture_default_str();
  sub->add_flag("--dry-run", a->dry_run, "fit and report, write nothing");
  sub->add_flag("--json", a->json,
                "print JSON: status, hard_iron_ut, soft_iron, field_ut, fit_residual_pct, ...");
  sub->callback([a] { run_magcal(*a); });
}

}  // namespace firmware::design
