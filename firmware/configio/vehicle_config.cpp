#include "firmware/configio/vehicle_config.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "control/linalg/decompositions.hpp"
#include "control/model/model.hpp"
#include "control/physics.hpp"

namespace firmware::config {

namespace {
/// "thruster[i]", appended piece by piece: `"thruster[" + std::to_string(i) + "]"` trips GCC 12's -Wrestrict
/// false positive at -O3 on armhf (GCC PR 105329/105651).
std::string thruster_key(std::size_t i) {
  std::string s = "thruster[";
  s += std::to_string(i);
  s += ']';
  return s;
}
}  // namespace

namespace {
/// [battery]: the pack (docs/thrusters-and-power.md). Absent: no battery (the plant's supply is fixed).
void parse_battery(const TomlDoc& doc, control::VehicleParams& p) {
  if (!doc.has("battery")) return;
  doc.check_known("battery", {"cells", "capacity_mah", "internal_resistance_ohm", "hotel_load_a", "initial_soc"});
  power::PackParams b;
  const long long cells = doc.integer("battery.cells");
  if (cells < 1 || cells > 14) doc.fail("battery.cells", "must be 1…14 cells in series (a T200 runs on 10…20 V)");
  b.cells_series = static_cast<int>(cells);
  b.capacity_mah = doc.number("battery.capacity_mah");
  if (!(b.capacity_mah > 0.0 && b.capacity_mah <= 1e6)) doc.fail("battery.capacity_mah", "must be in (0, 1e6] mAh");
  b.internal_resistance_ohm = doc.number_or("battery.internal_resistance_ohm", b.internal_resistance_ohm);
  if (!(b.internal_resistance_ohm >= 0.0 && b.internal_resistance_ohm <= 1.0))
    doc.fail("battery.internal_resistance_ohm", "must be in [0, 1] ohm");
  b.hotel_load_a = doc.number_or("battery.hotel_load_a", b.hotel_load_a);
  if (!(b.hotel_load_a >= 0.0 && b.hotel_load_a <= 100.0)) doc.fail("battery.hotel_load_a", "must be in [0, 100] A");
  b.initial_soc = doc.number_or("battery.initial_soc", b.initial_soc);
  if (!(b.initial_soc >= 0.0 && b.initial_soc <= 1.0)) doc.fail("battery.initial_soc", "must be in [0, 1]");
  if (p.thruster_type == thrusters::ThrusterType::kT200) {
    const double full_v = power::pack_ocv_v(b, 1.0);
    if (full_v > thrusters::kT200MaxV)
      doc.fail("battery.cells", "a full " + std::to_string(cells) + "-cell pack is " + format_number(full_v) +
                                    " V, above the T200's 20 V");
  }
  p.has_battery = true;
  p.battery = b;
}
}  // namespace

control::VehicleParams parse_vehicle(const TomlDoc& doc) {
  doc.check_known("", {"vehicle", "thruster", "magnetometer", "envelope", "navigation", "battery"});  // [magnetometer]: mag_config.hpp, [navigation]: navigation_config.hpp
  doc.check_known("vehicle", {"name", "mass_kg", "inertia_kgm2", "inertia_products_kgm2", "cg_m", "cb_m",
                              "weight_n", "buoyancy_n", "added_mass", "linear_damping", "quadratic_damping",
                              "thruster_time_constant_s", "fluid_density_kgm3", "weight_tolerance_pct",
                              "thruster_type"});
  control::VehicleParams p;
  p.mass_kg = doc.number("vehicle.mass_kg");
  p.inertia_kgm2 = doc.vec<3>("vehicle.inertia_kgm2");
  if (doc.has("vehicle.inertia_products_kgm2")) p.inertia_products_kgm2 = doc.vec<3>("vehicle.inertia_products_kgm2");
  p.cg_m = doc.vec<3>("vehicle.cg_m");
  p.cb_m = doc.vec<3>("vehicle.cb_m");
  p.weight_n = doc.number("vehicle.weight_n");
  p.buoyancy_n = doc.number("vehicle.buoyancy_n");
  p.added_mass = doc.vec<6>("vehicle.added_mass");
  p.linear_damping = doc.vec<6>("vehicle.linear_damping");
  p.quadratic_damping = doc.vec<6>("vehicle.quadratic_damping");
  p.thruster_time_constant_s = doc.number_or("vehicle.thruster_time_constant_s", 0.0);
  p.fluid_density_kgm3 = doc.number_or("vehicle.fluid_density_kgm3", 1000.0);
  {
    const std::string type = doc.string_or("vehicle.thruster_type", "linear");
    if (!thrusters::parse_thruster_type(type.c_str(), p.thruster_type))
      doc.fail("vehicle.thruster_type", "must be \"linear\" (thrust = u·max_thrust_n) or \"t200\" (the T200 table)");
  }
  parse_battery(doc, p);

  // Per-key physical rules, so the message names the key.
  if (p.mass_kg <= 0) doc.fail("vehicle.mass_kg", "mass must be > 0");
  if (p.weight_n <= 0) doc.fail("vehicle.weight_n", "weight must be > 0");
  if (p.buoyancy_n < 0) doc.fail("vehicle.buoyancy_n", "buoyancy must be >= 0");
  if ((p.added_mass.array() < 0).any()) doc.fail("vehicle.added_mass", "added-mass magnitudes must be >= 0");
  if ((p.linear_damping.array() < 0).any()) doc.fail("vehicle.linear_damping", "damping magnitudes must be >= 0");
  if ((p.quadratic_damping.array() < 0).any())
    doc.fail("vehicle.quadratic_damping", "damping magnitudes must be >= 0");
  if (p.thruster_time_constant_s < 0) doc.fail("vehicle.thruster_time_constant_s", "must be >= 0");
  if (p.fluid_density_kgm3 < 500 || p.fluid_density_kgm3 > 1500)
    doc.fail("vehicle.fluid_density_kgm3", "must be a water density in [500, 1500] kg/m^3");

  const std::size_t n = doc.array_size("thruster");
  if (n != static_cast<std::size_t>(control::kThrusters))
    doc.fail("thruster", "need exactly 8 [[thruster]] tables, found " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const std::string base = thruster_key(i);
    doc.check_known(base, {"position_m", "direction", "max_thrust_n", "reversed", "name"});
    auto& th = p.thrusters[i];
    th.position_m = doc.vec<3>(base + ".position_m");
    th.direction = doc.vec<3>(base + ".direction");
    if (p.thruster_type == thrusters::ThrusterType::kT200) {
      // The T200's unit command is its table's largest thrust: one figure, not a second one per thruster.
      if (doc.has(base + ".max_thrust_n"))
        doc.fail(base + ".max_thrust_n",
                 "must be left out with vehicle.thruster_type = \"t200\" (the reference thrust is the T200 "
                 "table's " +
                     format_number(thrusters::t200_reference_thrust_n()) + " N)");
      th.max_thrust_n = thrusters::t200_reference_thrust_n();
    } else {
      th.max_thrust_n = doc.number(base + ".max_thrust_n");
    }
    th.reversed = doc.boolean_or(base + ".reversed", false);
    if (std::abs(th.direction.norm() - 1.0) > 1e-3)
      doc.fail(base + ".direction",
               "must be a unit vector within 1e-3 (norm " + format_number(th.direction.norm()) + ")");
    if (th.max_thrust_n <= 0) doc.fail(base + ".max_thrust_n", "must be > 0");
  }
  // The file's weight is the mass under gravity, within its stated tolerance (a scenario's [truth] may set
  // others: validate_vehicle's wider range applies there).
  const double tol_pct = doc.number_or("vehicle.weight_tolerance_pct", 5.0);
  if (!(tol_pct >= 0.0 && tol_pct <= 100.0)) doc.fail("vehicle.weight_tolerance_pct", "must be in [0, 100] %");
  const double mg = p.mass_kg * control::kStandardGravityMps2;
  if (p.mass_kg > 0 && std::abs(p.weight_n - mg) > tol_pct / 100.0 * mg)
    doc.fail("vehicle.weight_n", "must be mass_kg·g = " + format_number(mg) +
                                     " N within weight_tolerance_pct = " + format_number(tol_pct) +
                                     " % (is " + format_number(100.0 * (p.weight_n - mg) / mg) + " %)");
  validate_vehicle(p, doc.file());
  (void)parse_envelope(doc);
  return p;
}

Envelope parse_envelope(const TomlDoc& d) {
  d.check_known("envelope", {"min_depth_m", "max_depth_m", "max_roll_deg", "max_pitch_deg", "max_step_m",
                             "max_speed_mps", "max_rate_dps"});
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  Envelope e;
  const auto in = [&](const char* key, double def, double lo, double hi, bool lo_open) {
    const std::string k = std::string("envelope.") + key;
    const double v = d.number_or(k, def);
    if (v > hi || v < lo || (lo_open && v == lo))
      d.fail(k, std::string("must be in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " +
                    format_number(hi) + "]");
    return v;
  };
  e.min_depth_m = in("min_depth_m", e.min_depth_m, -10.0, 11000.0, false);
  e.max_depth_m = in("max_depth_m", e.max_depth_m, -10.0, 11000.0, false);
  if (e.max_depth_m <= e.min_depth_m) d.fail("envelope.max_depth_m", "must be deeper than envelope.min_depth_m");
  e.max_roll_rad = in("max_roll_deg", e.max_roll_rad / kDeg, 0.0, 180.0, false) * kDeg;
  e.max_pitch_rad = in("max_pitch_deg", e.max_pitch_rad / kDeg, 0.0, 80.0, false) * kDeg;  // below the singularity
  e.max_step_m = in("max_step_m", e.max_step_m, 0.0, 10000.0, true);
  e.max_speed_mps = in("max_speed_mps", e.max_speed_mps, 0.0, 20.0, true);
  e.max_rate_radps = in("max_rate_dps", e.max_rate_radps / kDeg, 0.0, 720.0, true) * kDeg;
  return e;
}

Envelope load_vehicle_envelope(const std::string& path) { return parse_envelope(TomlDoc::load(path)); }

void validate_vehicle(const control::VehicleParams& p, const std::string& file) {
  // Plausibility (docs/config.md, "Vehicle plausibility"): the ranges of vehicles an ROV autopilot flies, from
  // a 0.1 kg model to a 10 t work-class vehicle, wide enough for any real one and narrow enough that a typo by
  // orders of magnitude or a swapped field is refused before the model or a design uses it.
  const double g = control::kStandardGravityMps2;
  if (!(p.mass_kg >= kVehicleMassMinKg && p.mass_kg <= kVehicleMassMaxKg))
    fail_value(
        file, "vehicle.mass_kg", format_number(p.mass_kg),
        "must be in [" + format_number(kVehicleMassMinKg) + ", " + format_number(kVehicleMassMaxKg) + "] kg");
  const double w_ratio = p.weight_n / (p.mass_kg * g);
  if (!(w_ratio >= 0.2 && w_ratio <= 5.0))
    fail_value(file, "vehicle.weight_n", format_number(p.weight_n),
               "weight must be within a factor 5 of mass_kg·g = " + format_number(p.mass_kg * g) + " N");
  if (!(p.buoyancy_n >= 0.0 && p.buoyancy_n <= 3.0 * p.weight_n))
    fail_value(file, "vehicle.buoyancy_n", format_number(p.buoyancy_n),
               "must be in [0, 3·weight_n = " + format_number(3.0 * p.weight_n) + "] N");
  {
    control::Mat3 ic;  // inertia about the CG, as the file gives it
    const control::Vec3& d = p.inertia_kgm2;
    const control::Vec3& x = p.inertia_products_kgm2;
    ic << d(0), -x(0), -x(1), -x(0), d(1), -x(2), -x(1), -x(2), d(2);
    const control::Vec3 l = control::linalg::symmetric_eigenvalues(ic);
    std::ostringstream v;
    v << "[" << d.transpose() << "]";
    if (p.inertia_products_kgm2 != control::Vec3::Zero()) v << " products [" << x.transpose() << "]";
    if (!(l.minCoeff() > 0))
      fail_value(file, "vehicle.inertia_kgm2", v.str(),
                 "inertia tensor must be positive definite (smallest principal moment " +
                     format_number(l.minCoeff()) + ")");
    // A rigid body's principal moments obey the triangle inequality (I1 + I2 >= I3).
    for (int i = 0; i < 3; ++i) {
      const double others = l.sum() - l(i);
      if (l(i) > others * (1.0 + 1e-9))
        fail_value(file, "vehicle.inertia_kgm2", v.str(),
                   "principal moments break the triangle inequality (" + format_number(l(i)) + " > " +
                       format_number(others) + "): no rigid body has them");
    }
    const double r_max = std::sqrt(l.maxCoeff() / p.mass_kg), r_min = std::sqrt(l.minCoeff() / p.mass_kg);
    if (r_max > 10.0 || r_min < 1e-3)
      fail_value(file, "vehicle.inertia_kgm2", v.str(),
                 "radius of gyration sqrt(I/mass_kg) must be in [0.001, 10] m (is " + format_number(r_min) +
                     "…" + format_number(r_max) + " m)");
  }
  if (p.cg_m.norm() > 10.0)
    fail_value(file, "vehicle.cg_m", format_number(p.cg_m.norm()) + " m from the origin",
               "must be within 10 m");
  if (p.cb_m.norm() > 10.0)
    fail_value(file, "vehicle.cb_m", format_number(p.cb_m.norm()) + " m from the origin",
               "must be within 10 m");
  for (std::size_t i = 0; i < p.thrusters.size(); ++i) {
    const std::string base = thruster_key(i);
    const auto& t = p.thrusters[i];
    if (!(t.max_thrust_n >= kThrustMinN && t.max_thrust_n <= kThrustMaxN))
      fail_value(file, base + ".max_thrust_n", format_number(t.max_thrust_n),
                 "must be in [" + format_number(kThrustMinN) + ", " + format_number(kThrustMaxN) + "] N");
    if (t.position_m.norm() > 20.0)
      fail_value(file, base + ".position_m", format_number(t.position_m.norm()) + " m from the origin",
                 "must be within 20 m");
    for (std::size_t j = 0; j < i; ++j) {
      const double dist = (t.position_m - p.thrusters[j].position_m).norm();
      if (dist < 0.01)
        fail_value(file, base + ".position_m",
                   format_number(dist) + " m from thruster[" + std::to_string(j) + "]",
                   "two thrusters cannot sit within 1 cm of each other");
    }
  }
  const control::Model model(p);
  const control::Mat6 m = model.M();
  // Inertia about the origin must be positive definite (and so must M).
  control::Mat3 io = model.M_rb().bottomRightCorner<3, 3>();
  const double io_min = control::linalg::symmetric_eigenvalues(io).minCoeff();
  if (io_min <= 0) {
    std::ostringstream v;
    v << "[" << p.inertia_kgm2.transpose() << "] products [" << p.inertia_products_kgm2.transpose() << "]";
    fail_value(
        file, "vehicle.inertia_kgm2", v.str(),
        "inertia tensor must be positive definite (smallest eigenvalue " + format_number(io_min) + ")");
  }
  if (control::linalg::symmetric_eigenvalues(m).minCoeff() <= 0)
    fail_value(file, "vehicle.mass_kg", format_number(p.mass_kg),
               "mass matrix M = M_RB + M_A is not positive definite (check cg_m against inertia_kgm2)");
  const Eigen::VectorXd sv = control::linalg::singular_values(model.T());
  const int rank = static_cast<int>((sv.array() > 1e-6 * sv(0)).count());
  if (rank < 6)
    fail_value(file, "thruster", "rank " + std::to_string(rank),
               "thruster configuration matrix T must have full row rank 6 (the vehicle is not fully actuated)");
}

control::VehicleParams load_vehicle(const std::string& path) { return parse_vehicle(TomlDoc::load(path)); }

std::string file_hash(const std::string& path) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : read_input_file(path, kMaxConfigBytes)) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace firmware::config
