// rov-design model: evaluate the vehicle model at one state and print its matrices (for checking the model).
#include <iostream>

#include "control/model/model.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"
#include "firmware/util/json.hpp"

namespace firmware::design {

namespace {
struct ModelArgs {
  std::string vehicle = "firmware/config/bluerov2_heavy.toml";
  std::vector<double> eta = std::vector<double>(6, 0.0);
  std::vector<double> nu = std::vector<double>(6, 0.0);
  std::vector<double> tau = std::vector<double>(6, 0.0);
  std::vector<double> current = std::vector<double>(3, 0.0);
  bool json = false;
};

control::Vec6 to_vec6(const std::vector<double>& v) { return Eigen::Map<const control::Vec6>(v.data()); }

void run_model(const ModelArgs& a) {
  const control::VehicleParams p = config::load_vehicle(a.vehicle);
  const control::Model m(p);
  const control::Vec6 eta = to_vec6(a.eta), nu = to_vec6(a.nu), tau = to_vec6(a.tau);
  const control::Vec3 vc(a.current[0], a.current[1], a.current[2]);
  const control::Vec6 nu_r = nu - control::Model::current_in_body(eta, vc);
  const control::Jacobian j = control::jacobian(eta);
  const control::Vec6 nu_dot = m.nu_dot(eta, nu, tau, vc);
  json::Object o;
  o.raw("M", json::matrix(m.M()))
      .raw("M_RB", json::matrix(m.M_rb()))
      .raw("M_A", json::matrix(m.M_a()))
      .raw("C_RB", json::matrix(m.C_rb(nu)))
      .raw("C_A", json::matrix(m.C_a(nu_r)))
      .raw("D", json::matrix(m.D(nu_r)))
      .raw("g", json::vector(m.g(eta)))
      .raw("J", json::matrix(j.j))
      .boolean("J_singular", j.singular)
      .raw("T", json::matrix(m.T()))
      .raw("nu_r", json::vector(nu_r))
      .raw("nu_dot", json::vector(nu_dot))
      .raw("eta_dot", json::vector(j.j * nu));
  if (a.json) {
    std::cout << o.str() << "\n";
    return;
  }
  Eigen::IOFormat f(5, 0, " ", "\n", "  [", "]");
  std::cout << "vehicle " << a.vehicle << "\nM =\n"
            << m.M().format(f) << "\nC_RB(nu) =\n"
            << m.C_rb(nu).format(f) << "\nC_A(nu_r) =\n"
            << m.C_a(nu_r).format(f) << "\nD(nu_r) =\n"
            << m.D(nu_r).format(f) << "\ng(eta) = " << m.g(eta).transpose() << "\nJ(eta) =\n"
            << j.j.format(f) << (j.singular ? "\n(J is at the Euler singularity theta = +-90 deg)" : "")
            << "\nT =\n"
            << m.T().format(f) << "\nnu_dot = " << nu_dot.transpose() << "\n";
}
}  // namespace

void add_model_command(cli::App& app) {
  auto a = std::make_shared<ModelArgs>();
  cli::App* sub = app.add_subcommand("model", "Evaluate M, C_RB, C_A, D, g, J, T and nu_dot at one state");
  sub->add_option("--vehicle", a->vehicle, "vehicle TOML")
      ->check(cli::existing_file())
      ->capture_default_str();
  sub->add_option("--eta", a->eta, "x y z phi theta psi (m, rad)")->expected(6);
  sub->add_option("--nu", a->nu, "u v w p q r (m/s, rad/s)")->expected(6);
  sub->add_option("--tau", a->tau, "X Y Z K M N (N, N m)")->expected(6);
  sub->add_option("--current", a->current, "water current in NED (m/s), 3 values")->expected(3);
  sub->add_flag("--json", a->json, "print JSON (keys M, C_RB, C_A, D, g, J, T, nu_dot, ...)");
  sub->callback([a] { run_model(*a); });
}

}  // namespace firmware::design
