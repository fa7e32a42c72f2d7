#include "firmware/design/identify_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"
#include "control/power/battery.hpp"
#include "control/thrusters/t200.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"

namespace firmware::design {

namespace {
constexpr const char* kEta[6] = {"x", "y", "z", "phi", "theta", "psi"};
constexpr const char* kNu[6] = {"u", "v", "w", "p", "q", "r"};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  std::string s = b;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";  // a TOML float
  return s;
}
std::string vec(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}
}  // namespace

std::vector<control::ident::Sample> identification_samples(const flightlog::LogFile& f,
                                                           const control::VehicleParams& vehicle,
                                                           std::string* warning) {
  const std::string name = f.paths.empty() ? "log" : f.paths.front();
  const int k = f.kind_index("state");
  if (k < 0 || f.count(k) == 0)
    throw config::ConfigError(name + ": no state records: not a flight log of the loop");
  const flightlog::LogRecordKind& kind = f.kinds[static_cast<std::size_t>(k)];
  const auto field = [&](const std::string& n) {
    const int i = kind.field(n);
    if (i < 0) throw config::ConfigError(name + ": state record has no field " + n);
    return i;
  };
  int eta[6], nu[6], cmd[8];
  for (int i = 0; i < 6; ++i) {
    eta[i] = field(kEta[i]);
    nu[i] = field(kNu[i]);
  }
  for (int i = 0; i < 8; ++i) cmd[i] = field("cmd_" + std::to_string(i + 1));
  const int t = field("t_s"), armed = field("thrusters_armed"), failed = field("failed_mask");
  const control::ThrusterScale scale = control::thruster_scale(vehicle);
  const control::Mat68 tm = control::thruster_matrix(vehicle);
  // The supply voltage the step's commands were made for: the battery monitor's latest valid sample at or
  // before the step (the loop hands each one to the output stage and the allocator in the step it arrives);
  // before the first, or with no monitor, the nominal pack voltage the loop starts with.
  std::vector<std::pair<double, double>> volts;  // (t_s, voltage_v), valid samples in time order
  if (const int kb = f.kind_index("battery"); kb >= 0) {
    const flightlog::LogRecordKind& bk = f.kinds[static_cast<std::size_t>(kb)];
    const int bt = bk.field("t_s"), bv = bk.field("voltage_v"), bok = bk.field("valid");
    if (bt < 0 || bv < 0 || bok < 0)
      throw config::ConfigError(name + ": battery record has no t_s, voltage_v or valid field");
    for (std::size_t r = 0; r < f.count(kb); ++r) {
      const double tb = f.get(kb, r, bt), v = f.get(kb, r, bv);
      if (f.get(kb, r, bok) != 0.0 && std::isfinite(tb) && std::isfinite(v) && v > 0.0)
        volts.emplace_back(tb, v);
    }
  }
  const double nominal_v = power::nominal_pack_v(vehicle.battery);
  if (warning != nullptr && volts.empty() && vehicle.thruster_type == thrusters::ThrusterType::kT200)
    *warning =
        name + ": no valid battery record: the T200 thrust is taken at the nominal " + num(nominal_v) + " V";
  std::size_t vi = 0;  // the next voltage sample not yet applied
  double supply_v = nominal_v;
  // The sensors-mode estimators (rov-fw's always) integrate each step's gyro sample over the step that ends
  // at it (InsFilter::propagate, Estimator::update): their attitude leads their rate by half a step. Truth
  // mode logs the plant's state at one instant.
  const bool attitude_leads = f.meta_value("estimator") != "truth";
  std::vector<control::ident::Sample> out(f.count(k));
  for (std::size_t r = 0; r < out.size(); ++r) {
    control::ident::Sample& s = out[r];
    s.t_s = f.get(k, r, t);
    control::Vec8 thrust;
    bool finite = std::isfinite(s.t_s);
    for (int i = 0; i < 6; ++i) {
      s.eta(i) = f.get(k, r, eta[i]);
      s.nu(i) = f.get(k, r, nu[i]);
    }
    for (; vi < volts.size() && volts[vi].first <= s.t_s; ++vi) supply_v = volts[vi].second;
    s.supply_v = supply_v;
    for (int i = 0; i < 8; ++i) {
      const double u = f.get(k, r, cmd[i]);
      finite = finite && std::isfinite(u);
      // The thruster model the plant applies (thrusters::command_thrust_n): linear, or the T200 table at the
      // supply voltage; then the wiring's sign.
      thrust(i) = scale.sign(i) *
                  thrusters::command_thrust_n(vehicle.thruster_type, u, scale.max_thrust_n(i), supply_v);
    }
    s.tau_cmd = tm * thrust;
    finite = finite && s.eta.allFinite() && s.nu.allFinite();
    s.usable = finite && f.get(k, r, armed) != 0.0 && f.get(k, r, failed) == 0.0;
  }
  for (std::size_t r = 1; attitude_leads && r < out.size(); ++r) {
    const double step_s = out[r].t_s - out[r - 1].t_s;
    if (std::isfinite(step_s) && step_s > 0.0 && step_s < 1.0) out[r].attitude_lead_s = 0.5 * step_s;
  }
  if (out.size() > 1) out[0].attitude_lead_s = out[1].attitude_lead_s;
  return out;
}

std::string identified_vehicle_toml(const std::string& path, const control::VehicleParams& v,
                                    const std::string& comment) {
  std::istringstream in(config::read_input_file(path, config::kMaxConfigBytes));
  const double cg[3] = {v.cg_m(0), v.cg_m(1), v.cg_m(2)};
  const std::vector<std::pair<std::string, std::string>> keys{
      {"added_mass", vec(v.added_mass.data(), 6)},
      {"linear_damping", vec(v.linear_damping.data(), 6)},
      {"quadratic_damping", vec(v.quadratic_damping.data(), 6)},
      {"buoyancy_n", num(v.buoyancy_n)},
      {"cg_m", vec(cg, 3)},
      {"thruster_time_constant_s", num(v.thruster_time_constant_s)}};
  std::vector<bool> written(keys.size(), false);
  std::string out, line, table;
  std::size_t vehicle_header_end = std::string::npos;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] == '[') {
      table = line.substr(first, line.find(']', first) - first + 1);
      out += line + "\n";
      if (table == "[vehicle]") vehicle_header_end = out.size();
      continue;
    }
    bool replaced = false;
    if (table == "[vehicle]" && first != std::string::npos)
      for (std::size_t i = 0; i < keys.size() && !replaced; ++i) {
        const std::string& key = keys[i].first;
        if (line.compare(first, key.size(), key) != 0) continue;
        const auto after = line.find_first_not_of(" \t", first + key.size());
        if (after == std::string::npos || line[after] != '=') continue;
        out += key + " = " + keys[i].second + "  # " + comment + "\n";
        written[i] = replaced = true;
      }
    if (!replaced) out += line + "\n";
  }
  if (vehicle_header_end == std::string::npos) throw config::ConfigError(path + ": no [vehicle] table");
  std::string missing;
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (!written[i]) missing += keys[i].first + " = " + keys[i].second + "  # " + comment + "\n";
  out.insert(vehicle_header_end, missing);
  // What is written must load as a vehicle, with the values identified.
  const config::TomlDoc doc = config::TomlDoc::parse(out, path);
  (void)config::parse_vehicle(doc);
  return out;
}

}  // namespace firmware::design
