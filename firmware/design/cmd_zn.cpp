// rov-design zn: Ziegler–Nichols tuning, automated. P-only loop, bisection on K_P until the oscillation
// neither grows nor decays (K_U, T_U), then the seven rules of the report's table. Plants: a SISO transfer
// function (simulated exactly) or one DoF of the ROV in the host plant (loop sample time and thruster lag
// included).
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "control/tuning/dof_experiment.hpp"
#include "control/tuning/transfer_function.hpp"
#include "control/tuning/zn.hpp"
#include "firmware/configio/pid_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"
#include "firmware/util/json.hpp"
#include "host_sim/plant.hpp"

namespace firmware::design {

namespace {

constexpr const char* kDofNames[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};

struct ZnArgs {
  std::vector<double> tf_num, tf_den;
  std::string vehicle, dof, base = "firmware/config/pid_linear.toml", rule = "classic_pid", write;
  double loop_dt_s = 0.01, plant_dt_s = 0.001, thruster_lag_s = -1.0, amplitude = -1.0, duration_s = -1.0;
  double tf_dt_s = 1e-3;
  double kp_min = 1e-3, kp_max = 1e6, rel_tol = 1e-4;
  bool json = false;
};

std::string list_text(const std::vector<double>& v) {
  std::ostringstream os;
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? "," : "") << v[i];
  return os.str();
}

int dof_index(const std::string& name) {
  for (int i = 0; i < 6; ++i)
    if (name == kDofNames[i]) return i;
  config::fail_value("zn", "--dof", name, "must be one of surge, sway, heave, roll, pitch, yaw");
}

void run_zn(const ZnArgs& a) {
  const bool tf = !a.tf_num.empty() || !a.tf_den.empty();
  if (tf == !a.vehicle.empty())
    config::fail_value("zn", "--tf-num/--tf-den/--vehicle", "",
                       "give exactly one plant: --tf-num and --tf-den, or --vehicle with --dof");
  if (!(a.kp_min > 0.0)) config::fail_value("zn", "--kp-min", std::to_string(a.kp_min), "must be > 0");
  if (!(a.kp_max > a.kp_min))
    config::fail_value("zn", "--kp-max", std::to_string(a.kp_max), "must be > --kp-min");
  if (!(a.rel_tol > 0.0 && a.rel_tol < 0.5))
    config::fail_value("zn", "--tol", std::to_string(a.rel_tol), "must be in (0, 0.5)");
  bool rule_ok = false;
  for (const auto& r : control::tuning::zn_rules(1.0, 1.0)) rule_ok = rule_ok || a.rule == r.name;
  if (!rule_ok)
    config::fail_value(
        "zn", "--rule", a.rule,
        "must be one of classic_pid, p, pi, pd, pessen_integration, some_overshoot, no_overshoot");
  const int dof = a.dof.empty() ? -1 : dof_index(a.dof);

  control::tuning::ZnSearchOptions so;
  so.kp_min = a.kp_min;
  so.kp_max = a.kp_max;
  so.rel_tol = a.rel_tol;
  control::tuning::ZnResult res;
  json::Object src;
  std::string source_text;
  if (tf) {
    if (a.tf_num.empty()) config::fail_value("zn", "--tf-num", "<missing>", "required with --tf-den");
    if (a.tf_den.empty()) config::fail_value("zn", "--tf-den", "<missing>", "required with --tf-num");
    std::unique_ptr<control::tuning::TransferFunction> g;
    try {
      g = std::make_unique<control::tuning::TransferFunction>(a.tf_num, a.tf_den);
    } catch (const std::invalid_argument& e) {
      config::fail_value("zn", "--tf-num/--tf-den", list_text(a.tf_num) + " / " + list_text(a.tf_den),
                         e.what());
    }
    control::tuning::TfExperimentOptions o;
    if (!(a.tf_dt_s > 0.0)) config::fail_value("zn", "--tf-dt", std::to_string(a.tf_dt_s), "must be > 0");
    o.dt_s = a.tf_dt_s;
    if (a.duration_s > 0.0) o.duration_s = a.duration_s;
    if (a.amplitude > 0.0) o.amplitude = a.amplitude;
    res = control::tuning::find_ultimate_gain([&](double k) { return simulate_p_loop(*g, k, o); }, so);
    src.str("plant", "transfer_function")
        .raw("num", json::array([&] {
               std::vector<std::string> v;
               for (double x : a.tf_num) v.push_back(json::number(x));
               return v;
             }()))
        .raw("den", json::array([&] {
               std::vector<std::string> v;
               for (double x : a.tf_den) v.push_back(json::number(x));
               return v;
             }()))
        .num("sample_s", o.dt_s)
        .num("duration_s", o.duration_s);
    source_text = "G(s) = (" + list_text(a.tf_num) + ") / (" + list_text(a.tf_den) + "), continuous P loop";
  } else {
    if (dof < 0)
      config::fail_value("zn", "--dof", "<missing>",
                         "required with --vehicle (surge, sway, heave, roll, pitch, yaw)");
    const control::VehicleParams vp = config::load_vehicle(a.vehicle);
    const config::PidConfig hold = config::load_pid_config(a.base);
    control::tuning::DofExperimentOptions o;
    o.dof = static_cast<control::Dof>(dof);
    if (!(a.plant_dt_s > 0.0))
      config::fail_value("zn", "--plant-dt", std::to_string(a.plant_dt_s), "must be > 0");
    if (!(a.loop_dt_s >= a.plant_dt_s))
      config::fail_value("zn", "--loop-dt", std::to_string(a.loop_dt_s), "must be >= --plant-dt");
    const double ratio = a.loop_dt_s / a.plant_dt_s;
    if (std::abs(ratio - std::round(ratio)) > 1e-9)
      config::fail_value("zn", "--loop-dt", std::to_string(a.loop_dt_s),
                         "must be a whole multiple of --plant-dt");
    o.loop_dt_s = a.loop_dt_s;
    o.plant_dt_s = a.plant_dt_s;
    o.thruster_lag_s = a.thruster_lag_s >= 0.0 ? a.thruster_lag_s : vp.thruster_time_constant_s;
    if (a.amplitude > 0.0) o.amplitude = a.amplitude;
    if (a.duration_s > 0.0) o.duration_s = a.duration_s;
    o.hold = hold.gains;
    if (a.rel_tol == 1e-4) so.rel_tol = 1e-3;  // each experiment is a 6-DoF simulation: 0.1 % is plenty
    if (a.kp_min == 1e-3) so.kp_min = 0.1;
    res = control::tuning::find_ultimate_gain(
        [&](double k) { return control::tuning::run_dof_experiment<host_sim::Plant>(vp, o, k); }, so);
    src.str("plant", "vehicle")
        .str("vehicle", a.vehicle)
        .str("dof", kDofNames[dof])
        .num("loop_dt_s", o.loop_dt_s)
        .num("plant_dt_s", o.plant_dt_s)
        .num("thruster_lag_s", o.thruster_lag_s)
        .num("amplitude", o.amplitude)
        .num("duration_s", o.duration_s)
        .str("hold_other_dofs", a.base);
    std::ostringstream os;
    os << a.vehicle << " DoF " << kDofNames[dof] << ", loop " << o.loop_dt_s << " s, thruster lag "
       << o.thruster_lag_s << " s";
    source_text = os.str();
  }

  json::Object rules;
  const auto table = control::tuning::zn_rules(res.ku, res.tu_s);
  for (const auto& r : table)
    rules.raw(r.name, json::Object().num("kp", r.kp).num("ki", r.ki).num("kd", r.kd).str());
  json::Object o;
  o.raw("source", src.str())
      .boolean("found", res.found)
      .raw("ku", res.found ? json::number(res.ku) : "null")
      .raw("tu", res.found ? json::number(res.tu_s) : "null")
      .raw("k_stable", json::number(res.k_stable))
      .raw("k_unstable", res.k_unstable > 0 ? json::number(res.k_unstable) : "null")
      .num("experiments", res.experiments)
      .boolean("saturated", res.saturated)
      .raw("rules", res.found ? rules.str() : "null");
  if (!res.found) o.str("reason", res.reason);
  if (a.json) {
    std::cout << o.str() << "\n";
  } else {
    std::cout << "plant: " << source_text << "\n";
    if (res.found) {
      std::cout << "K_U = " << res.ku << "  T_U = " << res.tu_s << " s  (" << res.experiments
                << " experiments" << (res.saturated ? ", some saturated" : "") << ")\n";
      std::printf("%-20s %12s %12s %12s\n", "rule", "kp", "ki", "kd");
      for (const auto& r : table) std::printf("%-20s %12.6g %12.6g %12.6g\n", r.name, r.kp, r.ki, r.kd);
    }
  }
  if (!res.found) throw std::runtime_error("no ultimate gain found: " + res.reason);

  if (!a.write.empty()) {
    config::PidConfig c = config::load_pid_config(a.base);
    const control::tuning::ZnRule* chosen = nullptr;
    for (const auto& r : table)
      if (a.rule == r.name) chosen = &r;
    for (int i = 0; i < 6; ++i) {
      if (dof >= 0 && i != dof) continue;
      c.gains.kp(i) = chosen->kp;
      c.gains.ki(i) = chosen->ki;
      c.gains.kd(i) = chosen->kd;
    }
    std::ostringstream h;
    h << "Written by rov-design zn (rule " << a.rule << ") from " << source_text
      << ".\nK_U = " << json::number(res.ku) << ", T_U = " << json::number(res.tu_s) << " s; "
      << (dof >= 0 ? std::string("DoF ") + kDofNames[dof] + " tuned, the other gains"
                   : std::string("all six DoFs set to the rule, filter"))
      << " and limits from " << a.base << ".";
    const std::string text = config::format_pid_config(c, h.str());
    {
      std::ofstream out(a.write, std::ios::binary | std::ios::trunc);
      if (!out) throw config::ConfigError("zn: --write = " + a.write + ": cannot open for writing");
      out << text;
      out.close();  // flushes: a full disk shows here
      if (!out) throw config::ConfigError("zn: --write = " + a.write + ": write failed");
    }
    (void)config::load_pid_config(a.write);  // what we wrote must load
    if (!a.json) std::cout << "wrote " << a.write << "\n";
  }
}

}  // namespace

void add_zn_command(cli::App& app) {
  auto a = std::make_shared<ZnArgs>();
  cli::App* sub = app.add_subcommand(
      "zn", "Ziegler-Nichols tuning: find K_U, T_U of a P-only loop by bisection, print the seven rules");
  sub->add_option("--tf-num", a->tf_num, "transfer-function numerator, descending powers of s (e.g. 1)")
      ->delimiter(',');
  sub->add_option("--tf-den", a->tf_den, "transfer-function denominator, descending powers (e.g. 1,3,3,1)")
      ->delimiter(',');
  sub->add_option("--tf-dt", a->tf_dt_s, "sample spacing of the recorded TF response (s)")
      ->capture_default_str();
  sub->add_option("--vehicle", a->vehicle, "vehicle TOML: tune one DoF of the ROV in the host plant")
      ->check(cli::existing_file());
  sub->add_option("--dof", a->dof,
                  "surge|sway|heave|roll|pitch|yaw (with --vehicle; with a TF: entry to --write)");
  sub->add_option("--loop-dt", a->loop_dt_s, "controller sample time (s)")->capture_default_str();
  sub->add_option("--plant-dt", a->plant_dt_s, "plant integration step (s)")->capture_default_str();
  sub->add_option("--thruster-lag", a->thruster_lag_s,
                  "thruster time constant (s); default: the vehicle file's");
  sub->add_option("--amplitude", a->amplitude,
                  "set-point step (TF default 1; vehicle default 1e-3 m or rad)");
  sub->add_option("--duration", a->duration_s, "length of each experiment (s; TF default 200, vehicle 20)");
  sub->add_option("--kp-min", a->kp_min, "first gain tried (TF default 1e-3, vehicle 0.1)");
  sub->add_option("--kp-max", a->kp_max, "largest gain tried")->capture_default_str();
  sub->add_option("--tol", a->rel_tol, "relative bracket width of K_U (TF default 1e-4, vehicle 1e-3)");
  sub->add_option("--base", a->base, "PID controller file: gains of the other DoFs and the --write template")
      ->check(cli::existing_file())
      ->capture_default_str();
  sub->add_option("--rule", a->rule, "rule for --write")->capture_default_str();
  sub->add_option("--write", a->write, "write a controller config with the chosen rule's gains");
  sub->add_flag("--json", a->json, "print JSON: ku, tu, rules{name: {kp, ki, kd}}, source, found, reason");
  sub->callback([a] { run_zn(*a); });
}

}  // namespace firmware::design
