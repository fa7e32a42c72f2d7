// rov-plant-demo: apply a constant thrust vector to the nonlinear plant and print the state (checks the plant).
#include <cstdio>
#include <iostream>

#include "firmware/configio/vehicle_config.hpp"
#include "firmware/util/cli.hpp"
#include "firmware/util/json.hpp"
#include "host_sim/plant.hpp"

namespace cli = firmware::cli;

int main(int argc, char** argv) {
  cli::App app{"rov-plant-demo: constant thruster commands into the nonlinear 6-DoF plant"};
  std::string vehicle = "firmware/config/bluerov2_heavy.toml";
  std::vector<double> u(8, 0.0), eta0(6, 0.0);
  double duration_s = 20.0, dt_s = 0.001, print_s = 1.0;
  bool json = false;
  app.add_option("--vehicle", vehicle, "vehicle TOML")->check(cli::existing_file())->capture_default_str();
  app.add_option("--u", u, "eight normalised thruster commands in [-1, 1]")->expected(8);
  app.add_option("--eta0", eta0, "initial x y z phi theta psi")->expected(6);
  app.add_option("--duration", duration_s, "simulated seconds")->check(cli::range(0.0, 86400.0))->capture_default_str();
  app.add_option("--dt", dt_s, "RK4 step (s)")->check(cli::range(1e-5, 0.1))->capture_default_str();
  app.add_option("--print-every", print_s, "print period (s)")->check(cli::range(1e-3, 86400.0))->capture_default_str();
  app.add_flag("--json", json, "print the final state as JSON");
  try {
    app.parse(argc, argv);
    for (double v : u)
      if (!(v >= -1.0 && v <= 1.0)) throw cli::ValidationError("--u", "each command must be in [-1, 1], got " + std::to_string(v));
    const auto p = firmware::config::load_vehicle(vehicle);
    host_sim::Plant plant(p, dt_s);
    plant.set_state(Eigen::Map<const control::Vec6>(eta0.data()), control::Vec6::Zero());
    plant.set_commands(Eigen::Map<const control::Vec8>(u.data()));
    const long steps = static_cast<long>(duration_s / dt_s + 0.5);
    const long every = std::max(1L, static_cast<long>(print_s / dt_s + 0.5));
    if (!json) std::printf("%8s %9s %9s %9s %8s %8s %8s %8s %8s %8s\n", "t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w");
    for (long k = 1; k <= steps; ++k) {
      plant.step();
      if (!json && (k % every == 0 || k == steps)) {
        const auto& s = plant.state();
        std::printf("%8.3f %9.4f %9.4f %9.4f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f\n", s.t_s, s.eta(0), s.eta(1),
                    s.eta(2), s.eta(3), s.eta(4), s.eta(5), s.nu(0), s.nu(1), s.nu(2));
      }
    }
    if (json) {
      const auto& s = plant.state();
      std::cout << firmware::json::Object()
                       .num("t", s.t_s)
                       .raw("eta", firmware::json::vector(s.eta))
                       .raw("nu", firmware::json::vector(s.nu))
                       .raw("tau", firmware::json::vector(plant.thrust_wrench()))
                       .str()
                << "\n";
    }
  } catch (const cli::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const firmware::config::ConfigError& e) {
    std::cerr << "rov-plant-demo: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
