// rov-design identify: the vehicle's hydrodynamics from flight logs of the identification manoeuvre
// (docs/identification.md): added mass, linear and quadratic damping per DoF, net buoyancy, the CG offset and
// the thruster time constant by least squares on the Fossen model (control/ident). Refuses logs that do not
// excite a parameter, naming it; otherwise prints every estimate with its 95 % interval and writes a vehicle
// file the design tools take as it is.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "control/ident/identify.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/design/identify_log.hpp"
#include "firmware/flightlog/log_reader.hpp"
#include "firmware/util/cli.hpp"

namespace firmware::design {

namespace {

struct IdentifyArgs {
  std::vector<std::string> logs, dofs, keep;
  std::string vehicle, write;
  double window_s = 0.5;
  bool no_time_constant = false;
};

std::string g(double v, int prec = 4) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}

void run_identify(const IdentifyArgs& a) {
  if (!(a.window_s >= 0.05 && a.window_s <= 5.0))
    throw config::ConfigError("identify: --window-s = " + g(a.window_s) + ": must be in [0.05, 5] s");
  const control::VehicleParams prior = config::load_vehicle(a.vehicle);
  control::ident::Options opt;
  opt.window_s = a.window_s;
  opt.fit_time_constant = !a.no_time_constant;
  opt.keep = a.keep;
  if (!a.dofs.empty()) {
    opt.dofs.fill(false);
    for (const std::string& d : a.dofs) {
      bool found = false;
      for (std::size_t k = 0; k < config::kDofNames.size(); ++k)
        if (d == config::kDofNames[k]) opt.dofs[k] = found = true;
      if (!found)
        throw config::ConfigError("identify: --dof = " + d +
                                  ": must be surge, sway, heave, roll, pitch or yaw");
    }
  }
  // Each --log is a flight (a file, the parts of a session, or a folder's newest session); flights are joined
  // with a break between them, so no window spans two.
  std::vector<control::ident::Sample> samples;
  for (const std::string& l : a.logs) {
    flightlog::LogFile f;
    try {
      f = flightlog::read_logs(flightlog::resolve_log_paths({l}));
    } catch (const flightlog::LogFormatError& e) {
      throw config::ConfigError(std::string("identify: --log = ") + e.what());
    } catch (const std::exception& e) {
      throw config::ConfigError("identify: --log = " + l + ": " + e.what());
    }
    if (!f.warning.empty()) std::cerr << "rov-design: identify: warning: " << f.warning << "\n";
    std::string no_voltage;
    std::vector<control::ident::Sample> s = identification_samples(f, prior, &no_voltage);
    if (!no_voltage.empty()) std::cerr << "rov-design: identify: warning: " << no_voltage << "\n";
    if (!s.empty() && !samples.empty()) s.front().usable = false;
    samples.insert(samples.end(), s.begin(), s.end());
  }
  control::ident::Result r;
  try {
    r = control::ident::identify(samples, prior, opt);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(std::string("identify: ") + e.what());
  }

  std::printf("rov-design identify: %zu steps from %zu log(s); vehicle file %s\n", r.samples, a.logs.size(),
              a.vehicle.c_str());
  if (prior.thruster_type == thrusters::ThrusterType::kT200) {
    double v_lo = 1e300, v_hi = -1e300;
    for (const auto& x : samples)
      if (x.usable) {
        v_lo = std::min(v_lo, x.supply_v);
        v_hi = std::max(v_hi, x.supply_v);
      }
    if (v_lo <= v_hi)
      std::printf("thrust: the T200 table at the logged battery voltage, %s ... %s V over the steps used\n",
                  g(v_lo, 4).c_str(), g(v_hi, 4).c_str());
  } else {
    std::printf("thrust: linear, u * max_thrust_n\n");
  }
  std::printf("%-44s %12s %12s %12s  %s\n", "parameter", "file", "identified", "95 % ±", "unit");
  for (const auto& e : r.estimates) {
    if (!e.fitted) {
      std::printf("%-44s %12s %12s %12s  %s\n", e.name.c_str(), g(e.prior).c_str(), "(kept)", "",
                  e.unit.c_str());
      continue;
    }
    std::printf("%-44s %12s %12s %12s  %s%s\n", e.name.c_str(), g(e.prior).c_str(), g(e.value).c_str(),
                g(e.ci95, 2).c_str(), e.unit.c_str(), e.excited ? "" : "  NOT EXCITED");
  }
  std::printf("fit residual (window mean force/torque, rms):");
  for (std::size_t j = 0; j < 6; ++j)
    if (r.dofs[j].fitted)
      std::printf(" %s %s %s (%s %%)", config::kDofNames[j], g(r.dofs[j].residual_rms, 3).c_str(),
                  j < 3 ? "N" : "N·m", g(r.dofs[j].residual_pct, 3).c_str());
  std::printf("\n");
  if (!r.not_excited.empty()) {
    std::ostringstream why;
    why << "identify: the logs do not excite " << r.not_excited.size() << " parameter(s); nothing written:";
    for (const std::string& n : r.not_excited) why << "\n  " << n;
    why << "\n(fly host_sim/scenarios/identify/identification.toml's manoeuvre, or --keep NAME / --dof to "
           "fit less)";
    throw config::ConfigError(why.str());
  }
  if (!a.write.empty()) {
    const std::string text =
        identified_vehicle_toml(a.vehicle, r.vehicle, "identified by rov-design identify");
    const std::string tmp = a.write + ".identify.tmp";
    {
      std::ofstream out(tmp);
      if (!out || !(out << text) || !out.flush())
        throw config::ConfigError("identify: --write = " + a.write + ": cannot write " + tmp);
    }
    std::error_code ec;
    std::filesystem::rename(tmp, a.write, ec);
    if (ec) throw config::ConfigError("identify: --write = " + a.write + ": " + ec.message());
    std::printf("wrote %s\n", a.write.c_str());
  }
}

}  // namespace

void add_identify_command(cli::App& app) {
  auto a = std::make_shared<IdentifyArgs>();
  cli::App* sub = app.add_subcommand("identify",
                                     "Fit added mass, linear and quadratic damping, W - B, the CG offset and "
                                     "the thruster time constant to flight "
                                     "logs of the identification manoeuvre (docs/identification.md); --write "
                                     "FILE: the identified vehicle file");
  sub->add_option("--log", a->logs, "flight log file(s) or folder(s) (rov-fw/rov-sim --log)")->required();
  sub->add_option("--vehicle", a->vehicle,
                  "the vehicle file flown (its mass, inertia, thrusters, W; the prior)")
      ->required()
      ->check(cli::existing_file());
  const cli::Validator file_name(
      [](std::string& v) { return v.empty() ? std::string("needs a file name") : std::string(); }, "FILE");
  sub->add_option("--write", a->write, "write the identified vehicle file (TOML) to FILE")->check(file_name);
  sub->add_option("--dof", a->dofs,
                  "fit only these DoFs (surge sway heave roll pitch yaw; others keep the file's)")
      ->delimiter(',');
  sub->add_option("--keep", a->keep,
                  "keep these coefficients at the file's value (X_udot, K_p, W-B, rho_z, ...)")
      ->delimiter(',');
  sub->add_option("--window-s", a->window_s, "integration window (s)")->capture_default_str();
  sub->add_flag("--no-time-constant", a->no_time_constant, "keep the file's thruster time constant");
  sub->callback([a] { run_identify(*a); });
}

}  // namespace firmware::design
