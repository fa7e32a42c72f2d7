// rov-design lqr: linearise the vehicle model, solve the CARE for LQR (and LQI) and print the design; with
// --write FILE also write the gains file the firmware loads (with --header, a header to compile them in).
// Without either it writes nothing. Nothing of this runs in the loop.
#include <cmath>
#include <iostream>
#include <optional>

#include "control/lqr/lqr_design.hpp"
#include "firmware/configio/lqr_config.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"
#include "firmware/util/json.hpp"

namespace firmware::design {

namespace {
struct LqrArgs {
  std::string vehicle = "firmware/config/bluerov2_heavy.toml";
  std::string controller;
  std::optional<double> weight_n, buoyancy_n;
  bool no_added_mass = false;
  bool json = false;
  std::string write;  ///< gains file to write; empty: print only
  std::string header;
};

std::string poles_json(const Eigen::VectorXcd& p) {
  std::vector<std::string> items;
  for (Eigen::Index i = 0; i < p.size(); ++i)
    items.push_back("[" + json::number(p(i).real()) + "," + json::number(p(i).imag()) + "]");
  return json::array(items);
}

void print_poles(std::ostream& os, const char* name, const Eigen::VectorXcd& p) {
  os << name << ":";
  for (Eigen::Index i = 0; i < p.size(); ++i)
    os << " " << p(i).real() << (p(i).imag() < 0 ? "" : "+") << p(i).imag() << "i";
  os << "\n";
}

void run_lqr(const LqrArgs& a) {
  control::VehicleParams p = config::load_vehicle(a.vehicle);
  if (a.weight_n) {
    if (!std::isfinite(*a.weight_n) || *a.weight_n <= 0)
      throw config::ConfigError("--weight-n = " + json::number(*a.weight_n) +
                                ": must be a finite weight > 0 N");
    p.weight_n = *a.weight_n;
  }
  if (a.buoyancy_n) {
    if (!std::isfinite(*a.buoyancy_n) || *a.buoyancy_n < 0)
      throw config::ConfigError("--buoyancy-n = " + json::number(*a.buoyancy_n) +
                                ": must be a finite buoyancy >= 0 N");
    p.buoyancy_n = *a.buoyancy_n;
  }
  if (a.no_added_mass) p.added_mass.setZero();
  config::validate_vehicle(p, a.vehicle);

  const config::LqrDesign design =
      config::design_lqr_gains_file(p, a.vehicle, a.controller, !a.no_added_mass);
  const std::vector<control::LqrPointDesign>& designs = design.designs;
  const config::LqrGainsFile& f = design.file;
  if (!a.write.empty()) config::write_text_file(a.write, config::lqr_gains_toml(f));
  const control::VehicleParams as_filed = config::load_vehicle(a.vehicle);
  if (!a.write.empty() &&
      (p.weight_n != as_filed.weight_n || p.buoyancy_n != as_filed.buoyancy_n || a.no_added_mass))
    std::cerr << "rov-design lqr: note: " << a.write
              << " is designed with --weight-n/--buoyancy-n/--no-added-mass;"
              << " the firmware refuses it with " << a.vehicle
              << " (the design's W, B, added mass must be the vehicle file's)\n";
  if (!a.header.empty()) config::write_text_file(a.header, config::lqr_gains_header(f, "lqr_gains"));

  const control::LqrPointDesign& d0 = designs.front();
  if (a.json) {
    std::vector<std::string> items;
    for (const auto& d : designs) {
      json::Object o;
      o.num("roll_rad", d.roll_rad)
          .num("pitch_rad", d.pitch_rad)
          .raw("A", json::matrix(d.lin.a))
          .raw("B", json::matrix(d.lin.b))
          .raw("tau0", json::vector(d.lin.tau0))
          .raw("K", json::matrix(d.lqr.k))
          .raw("S", json::matrix(d.lqr.s))
          .num("care_residual_rel", d.lqr.residual_rel)
          .raw("open_loop_poles", poles_json(d.open_loop_poles))
          .raw("closed_loop_poles", poles_json(d.closed_loop_poles));
      if (d.lqi_requested) {
        json::Object l;
        l.raw("K", json::matrix(d.lqi.k))
            .raw("S", json::matrix(d.lqi.s))
            .num("care_residual_rel", d.lqi.residual_rel)
            .raw("closed_loop_poles", poles_json(d.lqi_closed_loop_poles));
        o.raw("lqi", l.str());
      }
      items.push_back(o.str());
    }
    json::Object o;
    o.str("vehicle", a.vehicle)
        .str("vehicle_hash", f.vehicle_hash)
        .str("controller", a.controller)
        .num("weight_n", p.weight_n)
        .num("buoyancy_n", p.buoyancy_n)
        .boolean("added_mass", !a.no_added_mass)
        .raw("A", json::matrix(d0.lin.a))
        .raw("B", json::matrix(d0.lin.b))
        .raw("K", json::matrix(d0.lqr.k))
        .raw("S", json::matrix(d0.lqr.s))
        .num("care_residual_rel", d0.lqr.residual_rel)
        .raw("open_loop_poles", poles_json(d0.open_loop_poles))
        .raw("closed_loop_poles", poles_json(d0.closed_loop_poles))
        .raw("designs", json::array(items))
        .raw("gains_file", a.write.empty() ? "null" : json::escape(a.write))
        .raw("header_file", a.header.empty() ? "null" : json::escape(a.header));
    std::cout << o.str() << "\n";
    return;
  }
  const Eigen::IOFormat fm(5, 0, " ", "\n", "  [", "]");
  std::cout << "vehicle " << a.vehicle << " (W = " << p.weight_n << " N, B = " << p.buoyancy_n
            << " N, added mass " << (a.no_added_mass ? "off" : "on") << "), controller " << a.controller
            << "\n";
  for (const auto& d : designs) {
    std::cout << "\ndesign point roll " << d.roll_rad << " rad, pitch " << d.pitch_rad << " rad\nA =\n"
              << d.lin.a.format(fm) << "\nB =\n"
              << d.lin.b.format(fm) << "\nK =\n"
              << d.lqr.k.format(fm) << "\nCARE relative residual " << d.lqr.residual_rel << "\n";
    print_poles(std::cout, "open-loop poles", d.open_loop_poles);
    print_poles(std::cout, "closed-loop poles", d.closed_loop_poles);
    if (d.lqi_requested) {
      std::cout << "LQI K =\n"
                << d.lqi.k.format(fm) << "\nLQI CARE relative residual " << d.lqi.residual_rel << "\n";
      print_poles(std::cout, "LQI closed-loop poles", d.lqi_closed_loop_poles);
    }
  }
  if (!a.write.empty()) std::cout << "\nwrote " << a.write << "\n";
  if (!a.header.empty()) std::cout << "wrote " << a.header << "\n";
}
}  // namespace

void add_lqr_command(cli::App& app) {
  auto a = std::make_shared<LqrArgs>();
  cli::App* sub = app.add_subcommand("lqr",
                                     "Design LQR/LQI gains: linearise at each [lqr] design point, solve the "
                                     "CARE, print the design; --write FILE: also write the gains file");
  sub->add_option("--vehicle", a->vehicle, "vehicle TOML")
      ->check(cli::existing_file())
      ->capture_default_str();
  sub->add_option("--controller", a->controller, "controller TOML with [lqr] (and optional [lqi])")
      ->required()
      ->check(cli::existing_file());
  sub->add_option("--weight-n", a->weight_n, "override the vehicle's weight W (N)");
  sub->add_option("--buoyancy-n", a->buoyancy_n, "override the vehicle's buoyancy B (N)");
  sub->add_flag("--no-added-mass", a->no_added_mass, "design with M_A = 0 (as the report did)");
  // Like `zn --write`: a file appears only when asked for, never in the current folder by default.
  const cli::Validator file_name(
      [](std::string& v) { return v.empty() ? std::string("needs a file name") : std::string(); }, "FILE");
  sub->add_option("--write", a->write, "write the gains file the firmware loads (TOML) to FILE")
      ->check(file_name);
  sub->add_option("--header", a->header, "also write the gains as a C++ header (compile-in) to FILE")
      ->check(file_name);
  sub->add_flag("--json", a->json,
                "print JSON (A, B, K, S, open_loop_poles, closed_loop_poles as [re, im], designs[...])");
  sub->callback([a] { run_lqr(*a); });
}

}  // namespace firmware::design
