// rov-design bound: a lower bound on the time of a rest-to-rest move under the thrusters' limits (bang-bang
// per axis with the allocation's force, mass incl. added mass, linear + quadratic drag). Derivation:
// docs/bound.md.
#include <cmath>
#include <iostream>

#include "control/allocation/allocator.hpp"
#include "control/trajectory/time_bound.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"
#include "firmware/util/json.hpp"

namespace firmware::design {

namespace {
struct BoundArgs {
  std::string vehicle = "firmware/config/bluerov2_heavy.toml";
  std::vector<double> from = std::vector<double>(6, 0.0);
  std::vector<double> to;
  bool json = false;
};

const char* kAxis[6] = {"x", "y", "z", "phi", "theta", "psi"};

control::Vec6 to_vec6(const std::vector<double>& v, const char* option) {
  for (double x : v)
    if (!std::isfinite(x)) throw cli::ValidationError(option, "every value must be a finite number");
  control::Vec6 r = Eigen::Map<const control::Vec6>(v.data());
  if (std::abs(r(4)) > 1.4) throw cli::ValidationError(option, "pitch must be within +-1.4 rad");
  return r;
}

void run_bound(const BoundArgs& a) {
  const control::Vec6 from = to_vec6(a.from, "--from"), to = to_vec6(a.to, "--to");
  const control::VehicleParams p = config::load_vehicle(a.vehicle);
  const control::Model model(p);
  const control::Allocator alloc(p);
  const control::MoveBound b = control::move_bound(model, alloc, from, to);
  if (a.json) {
    json::Object o;
    o.str("vehicle", a.vehicle)
        .raw("from", json::vector(from))
        .raw("to", json::vector(to))
        .num("bound_s", b.bound_s)
        .raw("limiting_axis", b.limiting_axis >= 0 ? json::escape(kAxis[b.limiting_axis]) : "null")
        .raw("per_axis", json::vector(b.per_axis_s))
        .raw("max_force", json::vector(b.max_force))
        .raw("brake_force", json::vector(b.brake_force))
        .raw("mass", json::vector(b.mass))
        .raw("distance", json::vector(b.distance));
    std::cout << o.str() << "\n";
    return;
  }
  char buf[160];
  std::cout << "vehicle " << a.vehicle << "\n";
  std::snprintf(buf, sizeof buf, "%-6s %10s %12s %12s %10s %10s\n", "axis", "distance", "max_force",
                "brake_force", "mass", "time_s");
  std::cout << buf;
  for (int i = 0; i < 6; ++i) {
    std::snprintf(buf, sizeof buf, "%-6s %10.4f %12.3f %12.3f %10.3f %10.4f\n", kAxis[i], b.distance(i),
                  b.max_force(i), b.brake_force(i), b.mass(i), b.per_axis_s(i));
    std::cout << buf;
  }
  std::snprintf(buf, sizeof buf, "bound %.4f s (axis %s): no controller can complete this move faster\n",
                b.bound_s, b.limiting_axis >= 0 ? kAxis[b.limiting_axis] : "none");
  std::cout << buf;
}
}  // namespace

void add_bound_command(cli::App& app) {
  auto a = std::make_shared<BoundArgs>();
  cli::App* sub = app.add_subcommand(
      "bound", "Lower bound on the time of a rest-to-rest move under the thrusters' limits (docs/bound.md)");
  sub->add_option("--vehicle", a->vehicle, "vehicle TOML")
      ->check(cli::existing_file())
      ->capture_default_str();
  sub->add_option("--from", a->from, "start pose x y z phi theta psi (m, rad); default 0")->expected(6);
  sub->add_option("--to", a->to, "end pose x y z phi theta psi (m, rad)")->expected(6)->required();
  sub->add_flag("--json", a->json,
                "print JSON (bound_s, limiting_axis, per_axis, max_force, brake_force, mass, distance)");
  sub->callback([a] { run_bound(*a); });
}

}  // namespace firmware::design
