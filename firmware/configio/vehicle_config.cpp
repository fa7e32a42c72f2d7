#include "firmware/configio/vehicle_config.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "control/model/model.hpp"

namespace firmware::config {

namespace {
std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
[[noreturn]] void fail_value(const std::string& file, const std::string& key, const std::string& value,
                             const std::string& rule) {
  throw ConfigError(file + ": " + key + " = " + value + ": " + rule);
}
}  // namespace

control::VehicleParams parse_vehicle(const TomlDoc& doc) {
  doc.check_known("", {"vehicle", "thruster", "magnetometer"});  // [magnetometer]: mag_config.hpp
  doc.check_known("vehicle", {"name", "mass_kg", "inertia_kgm2", "inertia_products_kgm2", "cg_m", "cb_m",
                              "weight_n", "buoyancy_n", "added_mass", "linear_damping", "quadratic_damping",
                              "thruster_time_constant_s", "fluid_density_kgm3"});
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
    const std::string base = "thruster[" + std::to_string(i) + "]";
    doc.check_known(base, {"position_m", "direction", "max_thrust_n", "reversed", "name"});
    auto& th = p.thrusters[i];
    th.position_m = doc.vec<3>(base + ".position_m");
    th.direction = doc.vec<3>(base + ".direction");
    th.max_thrust_n = doc.number(base + ".max_thrust_n");
    th.reversed = doc.boolean_or(base + ".reversed", false);
    if (std::abs(th.direction.norm() - 1.0) > 1e-3)
      doc.fail(base + ".direction", "must be a unit vector within 1e-3 (norm " + fmt(th.direction.norm()) + ")");
    if (th.max_thrust_n <= 0) doc.fail(base + ".max_thrust_n", "must be > 0");
  }
  validate_vehicle(p, doc.file());
  return p;
}

void validate_vehicle(const control::VehicleParams& p, const std::string& file) {
  if (!(p.mass_kg > 0)) fail_value(file, "vehicle.mass_kg", fmt(p.mass_kg), "mass must be > 0");
  const control::Model model(p);
  const control::Mat6 m = model.M();
  // Inertia about the origin must be positive definite (and so must M).
  control::Mat3 io = model.M_rb().bottomRightCorner<3, 3>();
  Eigen::SelfAdjointEigenSolver<control::Mat3> es(io);
  if (es.eigenvalues().minCoeff() <= 0) {
    std::ostringstream v;
    v << "[" << p.inertia_kgm2.transpose() << "] products [" << p.inertia_products_kgm2.transpose() << "]";
    fail_value(file, "vehicle.inertia_kgm2", v.str(),
               "inertia tensor must be positive definite (smallest eigenvalue " + fmt(es.eigenvalues().minCoeff()) +
                   ")");
  }
  Eigen::SelfAdjointEigenSolver<control::Mat6> em(0.5 * (m + m.transpose()));
  if (em.eigenvalues().minCoeff() <= 0)
    fail_value(file, "vehicle.mass_kg", fmt(p.mass_kg),
               "mass matrix M = M_RB + M_A is not positive definite (check cg_m against inertia_kgm2)");
  Eigen::JacobiSVD<control::Mat68> svd(model.T());
  const auto sv = svd.singularValues();
  const int rank = static_cast<int>((sv.array() > 1e-6 * sv(0)).count());
  if (rank < 6)
    fail_value(file, "thruster", "rank " + std::to_string(rank),
               "thruster configuration matrix T must have full row rank 6 (the vehicle is not fully actuated)");
}

control::VehicleParams load_vehicle(const std::string& path) { return parse_vehicle(TomlDoc::load(path)); }

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::uint64_t h = 1469598103934665603ull;
  char c;
  while (in.get(c)) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace firmware::config
