// rov-design allocation: the thruster matrix T, the allocation K⁻¹T⁺ and the failure table (which single and
// double thruster failures leave the vehicle fully actuated).
#include <iostream>

#include "control/allocation/allocator.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"
#include "firmware/util/json.hpp"

namespace firmware::design {

namespace {
struct AllocArgs {
  std::string vehicle = "firmware/config/bluerov2_heavy.toml";
  bool json = false;
};

std::vector<int> failed_list(control::FailureMask m) {
  std::vector<int> v;
  for (int i = 0; i < control::kThrusters; ++i)
    if (m & (1u << i)) v.push_back(i + 1);
  return v;
}

std::string list_json(const std::vector<int>& v) {
  std::vector<std::string> s;
  for (int i : v) s.push_back(std::to_string(i));
  return json::array(s);
}

void run_allocation(const AllocArgs& a) {
  const control::VehicleParams p = config::load_vehicle(a.vehicle);
  const control::Allocator alloc(p);
  std::vector<std::string> rows, not_controllable;
  for (const auto& e : alloc.entries()) {
    const std::vector<int> failed = failed_list(e.mask);
    json::Object o;
    o.raw("failed", list_json(failed))
        .num("mask", e.mask)
        .num("rank", e.rank)
        .boolean("controllable", e.controllable)
        .raw("allocation", json::matrix(e.a_u));
    rows.push_back(o.str());
    if (!e.controllable) not_controllable.push_back(list_json(failed));
  }
  const control::Vec8& k = alloc.scale().max_thrust_n;
  const control::Vec8& sign = alloc.scale().sign;
  if (a.json) {
    json::Object o;
    o.str("vehicle", a.vehicle)
        .raw("T", json::matrix(alloc.T()))
        .raw("K", json::vector(k))
        .raw("command_sign", json::vector(sign))
        .raw("allocation", json::matrix(alloc.matrix()))
        .raw("failures", json::array(rows))
        .raw("not_controllable", json::array(not_controllable));
    std::cout << o.str() << "\n";
    return;
  }
  const Eigen::IOFormat fm(5, 0, " ", "\n", "  [", "]");
  std::cout << "vehicle " << a.vehicle << "\nT =\n"
            << alloc.T().format(fm) << "\nK = diag(" << k.transpose()
            << ")\ncommand sign (reversed = -1): " << sign.transpose() << "\nallocation K^-1 T^+ (8x6) =\n"
            << alloc.matrix().format(fm) << "\n\nfailure table (thrusters numbered 1-8):\n";
  for (const auto& e : alloc.entries()) {
    const auto f = failed_list(e.mask);
    std::string s = f.empty() ? "none" : "";
    for (int i : f) {  // appended piece by piece: `"," + std::to_string(i)` trips GCC 12's -Wrestrict at -O3
      if (!s.empty()) s += ',';
      s += std::to_string(i);
    }
    std::cout << "  failed " << s << ": rank " << e.rank
              << (e.controllable ? "  controllable" : "  NOT controllable") << "\n";
  }
}
}  // namespace

void add_allocation_command(cli::App& app) {
  auto a = std::make_shared<AllocArgs>();
  cli::App* sub =
      app.add_subcommand("allocation", "Print T, the allocation K^-1 T^+ and the thruster failure table");
  sub->add_option("--vehicle", a->vehicle, "vehicle TOML")
      ->check(cli::existing_file())
      ->capture_default_str();
  sub->add_flag("--json", a->json,
                "print JSON (T, K, command_sign, allocation, failures[...], not_controllable)");
  sub->callback([a] { run_allocation(*a); });
}

}  // namespace firmware::design
