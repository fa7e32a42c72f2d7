#include "firmware/configio/lqr_config.hpp"

#include "firmware/configio/tomlpp.hpp"
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "control/allocation/allocator.hpp"
#include "control/linalg/decompositions.hpp"
#include "control/model/model.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/util/json.hpp"

namespace firmware::config {

namespace {

std::string toml_row(const Eigen::Ref<const Eigen::RowVectorXd>& r) {
  std::string o = "[";
  for (Eigen::Index i = 0; i < r.size(); ++i) o += (i ? ", " : "") + json::number(r(i));
  return o + "]";
}

std::string toml_matrix(const Eigen::MatrixXd& m) {
  std::string o = "[\n";
  for (Eigen::Index r = 0; r < m.rows(); ++r) o += "  " + toml_row(m.row(r)) + ",\n";
  return o + "]";
}
}  // namespace

Eigen::MatrixXd parse_weight(const TomlDoc& doc, const std::string& key, int n, bool psd) {
  const toml::node* node = doc.root().at_path(key).node();
  if (node == nullptr) doc.fail(key, "required key is missing");
  const toml::array* arr = node->as_array();
  if (arr == nullptr)
    doc.fail(key, "must be " + std::to_string(n) + " numbers (a diagonal) or " + std::to_string(n) +
                      " rows of " + std::to_string(n) + " (a full matrix)");
  Eigen::MatrixXd m;
  if (!arr->empty() && (*arr)[0].is_array()) {
    m = doc.matrix(key, n, n);
  } else {
    const Eigen::VectorXd d = doc.vector(key, n);
    m = d.asDiagonal();
  }
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (std::abs(m(i, j) - m(j, i)) > 1e-9 * scale)
        doc.fail(key, "must be symmetric (entry [" + std::to_string(i) + "][" + std::to_string(j) +
                          "] = " + format_number(m(i, j)) + " but [" + std::to_string(j) + "][" +
                          std::to_string(i) + "] = " + format_number(m(j, i)) + ")");
  m = 0.5 * (m + m.transpose());
  const double lo = control::linalg::symmetric_eigenvalues(m).minCoeff();
  if (psd && lo < -1e-12 * scale)
    doc.fail(key, "must be positive semidefinite (smallest eigenvalue " + format_number(lo) + ")");
  if (!psd && !(lo > 1e-12 * scale))
    doc.fail(key, "must be positive definite (smallest eigenvalue " + format_number(lo) + ")");
  return m;
}

LqrConfig parse_lqr_config(const TomlDoc& doc) {
  if (!doc.has("lqr")) doc.fail("lqr", "a controller file for LQR needs an [lqr] table");
  doc.check_known("lqr", {"q", "r", "design_points_rad"});
  LqrConfig c;
  c.weights.q = parse_weight(doc, "lqr.q", 12, true);
  c.weights.r = parse_weight(doc, "lqr.r", 6, false);
  if (doc.has("lqr.design_points_rad")) {
    const std::size_t n = doc.array_size("lqr.design_points_rad");
    if (n < 1 || n > static_cast<std::size_t>(control::kMaxLqrDesignPoints))
      doc.fail("lqr.design_points_rad",
               "need 1 to " + std::to_string(control::kMaxLqrDesignPoints) + " [roll, pitch] pairs");
    const Eigen::MatrixXd pts = doc.matrix("lqr.design_points_rad", static_cast<int>(n), 2);
    c.design_points_rad.clear();
    for (Eigen::Index i = 0; i < pts.rows(); ++i) {
      const double roll = pts(i, 0), pitch = pts(i, 1);
      if (std::abs(roll) > std::numbers::pi)
        doc.fail("lqr.design_points_rad",
                 "roll " + format_number(roll) + " of point " + std::to_string(i) + " must be in [-pi, pi]");
      if (std::abs(pitch) > kMaxDesignPitchRad)
        doc.fail("lqr.design_points_rad", "pitch " + format_number(pitch) + " of point " + std::to_string(i) +
                                              " must be within +-" + format_number(kMaxDesignPitchRad) +
                                              " rad (Euler angles are singular at +-pi/2)");
      c.design_points_rad.push_back({roll, pitch});
    }
  }
  if (doc.has("lqi")) {
    doc.check_known("lqi", {"q_integral", "integral_limit"});
    c.lqi = true;
    c.weights.q_integral = parse_weight(doc, "lqi.q_integral", 6, true);
    if (doc.has("lqi.integral_limit")) {
      c.integral_limit = doc.vec<6>("lqi.integral_limit");
      if (!(c.integral_limit.array() > 0).all()) doc.fail("lqi.integral_limit", "every limit must be > 0");
    }
  }
  return c;
}

LqrConfig load_lqr_config(const std::string& path) {
  return parse_lqr_config(TomlDoc::load(path));
}

std::string lqr_gains_toml(const LqrGainsFile& f) {
  std::ostringstream o;
  o << "# LQR/LQI gains written by `rov-design lqr`; do not edit (rerun the design). The firmware refuses it "
       "unless\n"
       "# vehicle_hash and controller_hash match the files it runs with, W, B and added mass are the "
       "vehicle's and\n"
       "# every closed loop is stable. Units: tau = -K dx with dx = [x y z (m, set-point heading frame)\n"
       "# phi theta psi (rad) u v w (m/s) p q r (rad/s)], xi = integral.\n";
  o << "[gains]\nformat = \"rovctl-lqr-gains\"\nversion = " << kLqrGainsVersion << "\n";
  o << "vehicle_file = " << json::escape(f.vehicle_file) << "\n";
  o << "vehicle_hash = " << json::escape(f.vehicle_hash) << "\n";
  o << "controller_file = " << json::escape(f.controller_file) << "\n";
  o << "controller_hash = " << json::escape(f.controller_hash) << "\n";
  o << "weight_n = " << json::number(f.weight_n) << "\nbuoyancy_n = " << json::number(f.buoyancy_n) << "\n";
  o << "added_mass = " << (f.added_mass ? "true" : "false") << "\n";
  o << "has_lqi = " << (f.gains.has_lqi ? "true" : "false") << "\n";
  o << "integral_limit = " << toml_row(f.gains.integral_limit.transpose()) << "\n";
  for (int i = 0; i < f.gains.count; ++i) {
    const auto& p = f.gains.points[static_cast<std::size_t>(i)];
    o << "\n[[design]]\nroll_rad = " << json::number(p.roll_rad)
      << "\npitch_rad = " << json::number(p.pitch_rad) << "\nk = " << toml_matrix(p.k) << "\n";
    if (f.gains.has_lqi) o << "k_lqi = " << toml_matrix(p.k_lqi) << "\n";
  }
  return o.str();
}

std::string lqr_gains_header(const LqrGainsFile& f, const std::string& function_name) {
  std::ostringstream o;
  o << "#pragma once\n// Generated by `rov-design lqr --header`; do not edit. Vehicle " << f.vehicle_file
    << " (hash " << f.vehicle_hash << "), controller " << f.controller_file << " (hash " << f.controller_hash
    << "), W = " << json::number(f.weight_n) << " N, B = " << json::number(f.buoyancy_n) << " N, added mass "
    << (f.added_mass ? "on" : "off") << ".\n";
  o << "#include \"control/lqr/lqr_gains.hpp\"\n\nnamespace control::generated {\n\n";
  o << "inline constexpr const char* " << function_name << "_vehicle_hash = \"" << f.vehicle_hash << "\";\n";
  o << "inline constexpr const char* " << function_name << "_controller_hash = \"" << f.controller_hash
    << "\";\n\n";
  o << "inline LqrGains " << function_name << "() {\n  LqrGains g;\n  g.count = " << f.gains.count
    << ";\n  g.has_lqi = " << (f.gains.has_lqi ? "true" : "false") << ";\n";
  auto list = [&](const auto& m) {
    std::string s;
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) s += (s.empty() ? "" : ", ") + json::number(m(r, c));
    return s;
  };
  o << "  g.integral_limit << " << list(f.gains.integral_limit.transpose()) << ";\n";
  for (int i = 0; i < f.gains.count; ++i) {
    const auto& p = f.gains.points[static_cast<std::size_t>(i)];
    o << "  g.points[" << i << "].roll_rad = " << json::number(p.roll_rad) << ";\n  g.points[" << i
      << "].pitch_rad = " << json::number(p.pitch_rad) << ";\n  g.points[" << i << "].k << " << list(p.k)
      << ";\n";
    if (f.gains.has_lqi) o << "  g.points[" << i << "].k_lqi << " << list(p.k_lqi) << ";\n";
  }
  o << "  return g;\n}\n\n}  // namespace control::generated\n";
  return o.str();
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ConfigError(path + ": cannot open for writing");
  out << text;
  out.close();  // flushes: a full disk shows here
  if (!out) throw ConfigError(path + ": write failed");
}

std::string lqr_gains_command(const std::string& vehicle_path, const std::string& controller_path,
                              const std::string& gains_path) {
  return "rov-design lqr --vehicle " + vehicle_path + " --controller " + controller_path + " --write " +
         gains_path;
}

LqrGainsFile parse_lqr_gains(const TomlDoc& doc, const std::string& vehicle_path,
                             const std::string& controller_path) {
  doc.check_known("", {"gains", "design"});
  doc.check_known("gains",
                  {"format", "version", "vehicle_file", "vehicle_hash", "controller_file", "controller_hash",
                   "weight_n", "buoyancy_n", "added_mass", "has_lqi", "integral_limit"});
  if (doc.string("gains.format") != "rovctl-lqr-gains")
    doc.fail("gains.format", "must be \"rovctl-lqr-gains\"");
  // The command quoted by the refusals: the files this load checks against, else the ones the file names.
  auto regenerate = [&] {
    const std::string v =
        !vehicle_path.empty() ? vehicle_path : doc.string_or("gains.vehicle_file", "VEHICLE");
    const std::string c =
        !controller_path.empty() ? controller_path : doc.string_or("gains.controller_file", "CONTROLLER");
    return "; regenerate: " + lqr_gains_command(v, c, doc.file());
  };
  const long long version = doc.integer("gains.version");
  if (version != kLqrGainsVersion)
    doc.fail("gains.version", "this firmware reads version " + std::to_string(kLqrGainsVersion) +
                                  (version == 1 ? " (version 1 has no controller_hash: it cannot be checked "
                                                  "against the controller file)"
                                                : "") +
                                  regenerate());
  LqrGainsFile f;
  f.vehicle_file = doc.string("gains.vehicle_file");
  f.vehicle_hash = doc.string("gains.vehicle_hash");
  f.controller_file = doc.string("gains.controller_file");
  f.controller_hash = doc.string("gains.controller_hash");
  f.weight_n = doc.number("gains.weight_n");
  f.buoyancy_n = doc.number("gains.buoyancy_n");
  if (!(f.weight_n > 0)) doc.fail("gains.weight_n", "must be > 0");
  if (!(f.buoyancy_n >= 0)) doc.fail("gains.buoyancy_n", "must be >= 0");
  f.added_mass = doc.boolean_or("gains.added_mass", true);
  f.gains.has_lqi = doc.boolean_or("gains.has_lqi", false);
  f.gains.integral_limit = doc.vec<6>("gains.integral_limit");
  if (!(f.gains.integral_limit.array() > 0).all())
    doc.fail("gains.integral_limit", "every limit must be > 0");
  if (!vehicle_path.empty()) {
    const std::string now = file_hash(vehicle_path);
    if (now != f.vehicle_hash)
      doc.fail("gains.vehicle_hash", "designed for another vehicle file: expected '" + now +
                                         "', the hash of " + vehicle_path + regenerate());
  }
  if (!controller_path.empty()) {
    const std::string now = file_hash(controller_path);
    if (now != f.controller_hash)
      doc.fail("gains.controller_hash",
               "designed for another controller file (or its weights changed): expected '" + now +
                   "', the hash of " + controller_path + regenerate());
  }
  const std::size_t n = doc.array_size("design");
  if (n < 1 || n > static_cast<std::size_t>(control::kMaxLqrDesignPoints))
    doc.fail("design", "need 1 to " + std::to_string(control::kMaxLqrDesignPoints) + " [[design]] tables");
  f.gains.count = static_cast<int>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string base = "design[" + std::to_string(i) + "]";
    doc.check_known(base, {"roll_rad", "pitch_rad", "k", "k_lqi"});
    auto& p = f.gains.points[i];
    p.roll_rad = doc.number(base + ".roll_rad");
    p.pitch_rad = doc.number(base + ".pitch_rad");
    if (std::abs(p.roll_rad) > std::numbers::pi) doc.fail(base + ".roll_rad", "must be in [-pi, pi]");
    if (std::abs(p.pitch_rad) > kMaxDesignPitchRad)
      doc.fail(base + ".pitch_rad", "must be within +-" + format_number(kMaxDesignPitchRad) + " rad");
    p.k = doc.matrix(base + ".k", 6, 12);
    if (f.gains.has_lqi) p.k_lqi = doc.matrix(base + ".k_lqi", 6, 18);
  }
  return f;
}

LqrGainsFile load_lqr_gains(const std::string& path, const std::string& vehicle_path,
                            const std::string& controller_path) {
  return parse_lqr_gains(TomlDoc::load(path), vehicle_path, controller_path);
}

std::vector<LqrGainStability> lqr_gains_stability(const control::LqrGains& g, const control::VehicleParams& p,
                                                  double loop_rate_hz) {
  const control::Model model(p);
  const double period_s = 1.0 / loop_rate_hz;
  std::vector<LqrGainStability> out;
  for (int i = 0; i < g.count; ++i) {
    const control::LqrDesignPoint& d = g.points[static_cast<std::size_t>(i)];
    control::Vec6 eta0 = control::Vec6::Zero();
    eta0(control::kRoll) = d.roll_rad;
    eta0(control::kPitch) = d.pitch_rad;
    const control::Linearization lin = control::linearize_analytic(model, eta0);
    LqrGainStability s;
    s.point = i;
    s.roll_rad = d.roll_rad;
    s.pitch_rad = d.pitch_rad;
    s.s = control::lqr_closed_loop_stability(lin, d.k, period_s);
    out.push_back(s);
    if (g.has_lqi) {
      s.lqi = true;
      s.s = control::lqi_closed_loop_stability(lin, d.k_lqi, period_s);
      out.push_back(s);
    }
  }
  return out;
}

namespace {
std::string complex_text(std::complex<double> z) {
  return format_number(z.real()) + (z.imag() < 0 ? "-" : "+") + format_number(std::abs(z.imag())) + "i";
}
}  // namespace

std::string lqr_instability(const LqrGainStability& s, double loop_rate_hz) {
  const std::string where =
      " at design point roll=" + format_number(s.roll_rad) + ", pitch=" + format_number(s.pitch_rad);
  const char* loop = s.lqi ? "[A 0; C 0] - [B; 0] K_lqi" : "A - B K";
  // NaN compares false: a non-finite eigenvalue is refused too.
  if (!(s.s.max_real_part() < kMaxClosedLoopRealPart))
    return "closed loop unstable: eigenvalue " + complex_text(s.s.slowest_pole) + " of " + loop + where +
           " (every real part must be < " + format_number(kMaxClosedLoopRealPart) + " 1/s)";
  const double limit = std::exp(kMaxClosedLoopRealPart / loop_rate_hz);
  if (!(s.s.spectral_radius() < limit))
    return "closed loop unstable: eigenvalue " + complex_text(s.s.largest_sampled_pole) + " (modulus " +
           format_number(s.s.spectral_radius()) + ", must be < 1) of the loop sampled at " +
           format_number(loop_rate_hz) + " Hz" + where + " (continuous " + loop +
           " is stable, slowest pole " + complex_text(s.s.slowest_pole) +
           ": the gains are too stiff for the loop rate)";
  return {};
}

LqrGainsFile load_flight_gains(const std::string& gains_path, const std::string& controller_path,
                               const std::string& vehicle_path, const control::VehicleParams& vehicle,
                               double loop_rate_hz) {
  if (!(loop_rate_hz > 0.0) || !std::isfinite(loop_rate_hz))
    throw ConfigError(gains_path + ": loop rate " + format_number(loop_rate_hz) +
                      " Hz: must be finite and > 0");
  const TomlDoc doc = TomlDoc::load(gains_path);
  LqrGainsFile f = parse_lqr_gains(doc, vehicle_path, controller_path);
  const std::string regenerate =
      "; regenerate: " + lqr_gains_command(vehicle_path, controller_path, gains_path);
  // The controller flies the vehicle file's model: a design for another W, B or added mass is refused.
  if (f.weight_n != vehicle.weight_n)
    doc.fail("gains.weight_n", "the design used W = " + json::number(f.weight_n) +
                                   " N, expected the vehicle's " + json::number(vehicle.weight_n) + " N (" +
                                   vehicle_path + ")" + regenerate);
  if (f.buoyancy_n != vehicle.buoyancy_n)
    doc.fail("gains.buoyancy_n", "the design used B = " + json::number(f.buoyancy_n) +
                                     " N, expected the vehicle's " + json::number(vehicle.buoyancy_n) +
                                     " N (" + vehicle_path + ")" + regenerate);
  if (!f.added_mass)
    doc.fail("gains.added_mass", "the design left out the added mass (--no-added-mass), expected true: the " +
                                     vehicle_path + " model has it" + regenerate);
  for (const LqrGainStability& s : lqr_gains_stability(f.gains, vehicle, loop_rate_hz)) {
    const std::string why = lqr_instability(s, loop_rate_hz);
    if (!why.empty())
      doc.fail("design[" + std::to_string(s.point) + "]." + (s.lqi ? "k_lqi" : "k"), why + regenerate);
  }
  return f;
}

control::VehicleParams design_vehicle(control::VehicleParams p, const LqrGainsFile& f) {
  p.weight_n = f.weight_n;
  p.buoyancy_n = f.buoyancy_n;
  if (!f.added_mass) p.added_mass.setZero();
  return p;
}

}  // namespace firmware::config
