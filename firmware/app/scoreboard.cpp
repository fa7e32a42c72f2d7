#include "firmware/app/scoreboard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"
#include "control/trajectory/time_bound.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/util/json.hpp"

namespace firmware::scoreboard {

namespace fs = std::filesystem;

std::vector<Entry> standard_entries(const std::string& root) {
  auto f = [&](const char* name) { return (fs::path(root) / "firmware/config" / name).string(); };
  return {
      {"report PID linear", f("pid_linear.toml"), false, false},
      {"report PID model-based", f("pid_model_based.toml"), false, false},
      {"report LQR Q=I", f("lqr_report.toml"), false, false},
      {"report LQR Q=1000I", f("lqr_report_q1000.toml"), false, false},
      {"LQI default (before)", f("lqi_default.toml"), false, false},
      {"PID tuned + trajectory", f("pid_tuned.toml"), true, true},
      {"LQI tuned, raw steps", f("lqi_tuned.toml"), false, true},
      {"LQI tuned + trajectory", f("lqi_tuned.toml"), true, true},
      // T200 + battery: the same tuning on bluerov2_heavy_t200.toml (its own gains file).
      {"PID tuned + trajectory", f("pid_tuned.toml"), true, true, "bluerov2_heavy_t200"},
      {"LQI tuned, raw steps", f("lqi_tuned_t200.toml"), false, true, "bluerov2_heavy_t200"},
      {"LQI tuned + trajectory", f("lqi_tuned_t200.toml"), true, true, "bluerov2_heavy_t200"},
  };
}

bool flies(const Entry& e, const Case& c) {
  return e.vehicle == c.vehicle && (c.only_entry.empty() || c.only_entry == e.label);
}

std::vector<Case> standard_cases(const std::string& root) {
  // hold_from_s: after the move (5 s ≈ 3× the [1, 2, 1] bound) and, for the failure case, from the failure
  // on; the sensors cases command at 2.5 s (after the firmware's calibration at rest).
  // T200 + battery: the step on the T200 vehicle, and a 20-minute dive on a sagging pack (hold error after the last
  // move; the 19-minute hold before it is the test's; flown by the tuned LQI with trajectories only).
  struct File {
    const char* stem;
    double hold;
    const char* only;
  };
  const File files[] = {{"step", 5.0, ""},           {"report_step", 30.0, ""},   {"current", 0.0, ""},
                        {"noise", 5.0, ""},          {"mismatch_heavy", 5.0, ""}, {"mismatch_light", 5.0, ""},
                        {"thruster_fail", 5.0, ""},  {"step_sensors", 7.5, ""},   {"current_sensors", 10.0, ""},
                        {"step_t200", 5.0, ""},      {"dive_t200", 1150.0, "LQI tuned + trajectory"}};
  std::vector<Case> out;
  for (const auto& [stem, hold, only] : files) {
    Case c;
    c.only_entry = only;
    c.name = stem;
    c.file = (fs::path(root) / "host_sim/scenarios/scoreboard" / (std::string(stem) + ".toml")).string();
    c.scenario = config::load_scenario(c.file);
    if (c.scenario.setpoints.empty())
      throw config::ConfigError(c.file + ": the scoreboard needs a [[setpoint]]");
    c.hold_from_s = hold;
    c.vehicle = fs::path(c.scenario.vehicle_file).stem().string();
    out.push_back(std::move(c));
  }
  return out;
}

namespace {
/// The plant's error from the target in DoF d (angles wrapped).
double axis_error(const control::Vec6& target, const LogRecord& r, int d) {
  const double e = target(d) - r.eta_true(d);
  return d >= 3 ? control::wrap_angle(e) : e;
}
}  // namespace

control::Vec6 scored_move_start(const config::Scenario& sc) {
  return sc.setpoints.size() > 1 ? sc.setpoints[sc.setpoints.size() - 2].sp.eta_d : sc.eta0;
}

std::array<AxisScore, 6> score_axes(const SimRun& run, const Case& c) {
  std::array<AxisScore, 6> a{};
  const auto& rec = run.records;
  if (rec.empty()) return a;
  const config::TimedSetpoint& cmd = c.scenario.setpoints.back();
  const control::Vec6 target = cmd.sp.eta_d;
  auto err = [&](const LogRecord& r, int d) { return axis_error(target, r, d); };
  std::size_t k0 = 0;
  while (k0 + 1 < rec.size() && rec[k0].t_s < cmd.t_s) ++k0;
  const double t_end = rec.back().t_s;
  // The commanded move: from the previous set-point (or the start pose) to the last one. A DoF it does not move is
  // not scored for overshoot or settling, although the vehicle may have drifted before the command (in sensors
  // mode it floats, disarmed, while the firmware calibrates).
  const control::Vec6 from = scored_move_start(c.scenario);
  for (int d = 0; d < 6; ++d) {
    AxisScore& x = a[static_cast<std::size_t>(d)];
    // |mean error| over the last second.
    double sum = 0.0;
    int n = 0;
    for (auto it = rec.rbegin(); it != rec.rend() && it->t_s >= t_end - 1.0; ++it, ++n) sum += err(*it, d);
    x.ss_err = n ? std::abs(sum / n) : 0.0;
    for (std::size_t k = 1; k < rec.size(); ++k)
      if (rec[k].t_s >= c.hold_from_s) x.hold_max_err = std::max(x.hold_max_err, std::abs(err(rec[k], d)));
    const double commanded = d >= 3 ? control::wrap_angle(target(d) - from(d)) : target(d) - from(d);
    const double step = std::abs(commanded) < 1e-3 ? 0.0 : commanded;
    if (std::abs(step) < 1e-3) continue;
    x.moved = true;
    double worst = 0.0;
    for (std::size_t k = k0; k < rec.size(); ++k)
      worst = std::max(worst, -err(rec[k], d) * (step > 0 ? 1.0 : -1.0));
    x.overshoot_pct = 100.0 * worst / std::abs(step);
    const double band = std::max(0.02 * std::abs(step), 0.01);
    std::optional<std::size_t> last_out;
    for (std::size_t k = k0; k < rec.size(); ++k)
      if (std::abs(err(rec[k], d)) > band) last_out = k;
    if (!last_out)
      x.settling_s = 0.0;
    else if (*last_out + 1 < rec.size())
      x.settling_s = rec[*last_out + 1].t_s - rec[k0].t_s;
  }
  return a;
}

Score score_run(const SimRun& run, const Case& c, double bound_s) {
  return score_run(run, c, bound_s, score_axes(run, c));
}

Score score_run(const SimRun& run, const Case& c, double bound_s, const std::array<AxisScore, 6>& axes) {
  Score s;
  s.scenario = c.name;
  s.bound_s = bound_s;
  s.heap_allocations_after_start = run.heap_allocations_after_start;
  const auto& rec = run.records;
  if (rec.empty()) return s;
  const control::Vec6 target = c.scenario.setpoints.back().sp.eta_d;
  auto err = [&](const LogRecord& r, int d) { return axis_error(target, r, d); };
  // The slowest moving DoF settles the move; the largest overshoot and errors are the row's.
  double settle = 0.0;
  bool any_move = false, settled = true;
  for (int d = 0; d < 6; ++d) {
    const AxisScore& x = axes[static_cast<std::size_t>(d)];
    (d < 3 ? s.ss_err_m : s.ss_err_rad) = std::max(d < 3 ? s.ss_err_m : s.ss_err_rad, x.ss_err);
    if (d < 3) s.hold_max_err_m = std::max(s.hold_max_err_m, x.hold_max_err);
    if (!x.moved) continue;
    any_move = true;
    s.overshoot_pct = std::max(s.overshoot_pct, x.overshoot_pct);
    if (x.settling_s)
      settle = std::max(settle, *x.settling_s);
    else
      settled = false;
  }
  s.moved = any_move;
  if (any_move && settled) {
    s.settling_s = settle;
    if (bound_s > 0) s.settling_ratio = settle / bound_s;
  }
  for (std::size_t k = 1; k < rec.size(); ++k) {
    const double dt = rec[k].t_s - rec[k - 1].t_s;
    if (rec[k].mode == 1)
      for (int d = 0; d < 6; ++d) (d < 3 ? s.iae_m_s : s.iae_rad_s) += std::abs(err(rec[k], d)) * dt;
    s.energy += rec[k].u.squaredNorm() * dt;
    if (rec[k].saturated) s.saturated_s += dt;
  }
  s.armed_to_end = rec.back().mode == 1;
  s.has_pack = run.has_pack;
  s.pack_v_first = run.pack_v_first;
  s.pack_v_min = run.pack_v_min;
  s.pack_v_last = run.pack_v_last;
  s.pack_used_mah = run.pack_used_mah;
  if (!run.planned_moves.empty()) {
    s.first_move_heave_acc = run.planned_moves.front().limits.max_acc(2);
    s.last_move_heave_acc = run.planned_moves.back().limits.max_acc(2);
  }
  return s;
}

Score run_one(const Entry& e, const Case& c, SimRun* keep) {
  config::Scenario sc = c.scenario;
  sc.trajectory = e.trajectory;
  const control::VehicleParams v = config::load_vehicle(sc.vehicle_file);
  const control::Model model(v);
  const control::Allocator alloc(v);
  // The scored move: from the previous set-point (or the start pose) to the last one, as score_run takes it; at
  // the allocator's start-up capacity (a T200 vehicle: the pack's nominal voltage).
  const control::MoveBound b =
      control::move_bound(model, alloc, scored_move_start(sc), sc.setpoints.back().sp.eta_d);
  SimRun run = run_scenario(sc, e.controller_file, SimOptions{});
  Score s = score_run(run, c, b.bound_s);
  s.entry = e.label;
  if (keep) *keep = std::move(run);
  return s;
}

namespace {
std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string opt(const std::optional<double>& v, const char* f) {
  return v ? fmt(f, *v) : "never";
}
}  // namespace

std::string markdown(const std::vector<Entry>& entries, const std::vector<Case>& cases,
                     const std::vector<Score>& scores, const std::string& command,
                     const std::string& extra_sections) {
  std::string o;
  o += "# Scoreboard\n\n";
  o += "Generated by `" + command +
       "` (do not edit by hand; docs/tuning.md explains the columns and the tuning). Every controller flies "
       "the same "
       "scenarios (`host_sim/scenarios/scoreboard/`) on the nonlinear plant (RK4 1 kHz, loop 100 Hz, truth "
       "feedback; the `_sensors` cases fly on the sensors-mode estimate instead, docs/navigation.md); errors are measured on the plant's truth against the commanded target from the moment it "
       "was "
       "commanded (for a trajectory that is the final target, not the moving reference). The bound is "
       "`rov-design bound` of the commanded move (docs/bound.md): no controller can settle faster.\n\n";
  const auto list_entries = [&](const std::string& vehicle) {
    std::string l;
    for (const auto& e : entries) {
      if (e.vehicle != vehicle) continue;
      l += (l.empty() ? "" : "; ") + std::string("**") + e.label + "** (`" +
           fs::path(e.controller_file).filename().string() + "`" + (e.trajectory ? ", trajectory" : ", raw steps") +
           ")";
    }
    return l;
  };
  o += "Controllers: " + list_entries("bluerov2_heavy") + ".\n\n";
  bool t200_said = false;
  for (const auto& c : cases) {
    const bool pack_case = c.vehicle != "bluerov2_heavy";
    if (pack_case && !t200_said) {
      t200_said = true;
      o += "## T200 + battery\n\n";
      o += "The cases below fly `firmware/config/" + c.vehicle +
           ".toml`: thrust and current from Blue Robotics' T200 data at the pack's voltage, the output stage "
           "inverting the table at the measured voltage, the pack sagging under the thrust "
           "(docs/thrusters-and-power.md). Controllers: " +
           list_entries(c.vehicle) +
           ". Extra columns: the pack's terminal voltage (truth) at the start, its lowest and at the end, the "
           "charge drawn, and the heave acceleration limit the trajectory planned the first and the last move "
           "with (it follows the capacity at the measured voltage). In `dive_t200` the settling, overshoot and "
           "hold columns are the last move's; the 19-minute hold before it is checked by "
           "`LqiTunedT200Sim.TwentyMinuteDiveOnASaggingPackKeepsHoldingAndPlansAtTheMeasuredVoltage`, and its IAE "
           "counts that hold against the last target.\n\n";
    }
    o += "## " + c.name + "\n\n";
    // First line of the scenario file's comment says what it is.
    o += "Scenario `host_sim/scenarios/scoreboard/" + c.name +
         ".toml`; hold error from t = " + fmt("%.0f", c.hold_from_s) + " s.";
    double bound = 0.0;
    for (const auto& s : scores)
      if (s.scenario == c.name) bound = s.bound_s;
    if (bound > 0) o += " Bound of the move: " + fmt("%.3f", bound) + " s.";
    o += "\n\n| controller | settle (s) | settle / bound | overshoot % | ss err (m) | ss err (rad) | hold "
         "max err "
         "(m) | IAE xyz (m·s) | IAE φθψ (rad·s) | ∑u²dt (s) | saturated (s) |";
    o += pack_case ? " pack V start / lowest / end | charge (mAh) | heave a_max first / last move (m/s²) |\n"
                   : "\n";
    o += pack_case ? "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
                   : "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : scores) {
      if (s.scenario != c.name) continue;
      o += "| " + s.entry + (s.armed_to_end ? "" : " (failsafe)") + " | " +
           (s.moved ? opt(s.settling_s, "%.2f") : "–") + " | " +
           (s.moved ? opt(s.settling_ratio, "%.2f") : "–") + " | " + fmt("%.2f", s.overshoot_pct) + " | " +
           fmt("%.4f", s.ss_err_m) + " | " + fmt("%.4f", s.ss_err_rad) + " | " +
           fmt("%.4f", s.hold_max_err_m) + " | " + fmt("%.3f", s.iae_m_s) + " | " + fmt("%.3f", s.iae_rad_s) +
           " | " + fmt("%.3f", s.energy) + " | " + fmt("%.2f", s.saturated_s) + " |";
      if (pack_case)
        o += " " + fmt("%.2f", s.pack_v_first) + " / " + fmt("%.2f", s.pack_v_min) + " / " +
             fmt("%.2f", s.pack_v_last) + " | " + fmt("%.0f", s.pack_used_mah) + " | " +
             (s.first_move_heave_acc > 0.0 ? fmt("%.3f", s.first_move_heave_acc) + " / " +
                                                 fmt("%.3f", s.last_move_heave_acc)
                                           : std::string("– (raw steps)")) +
             " |";
      o += "\n";
    }
    o += "\n";
  }
  o += extra_sections;
  o += "![step responses](scoreboard_steps.png)\n";
  return o;
}

std::string json(const std::vector<Score>& scores) {
  std::vector<std::string> rows;
  for (const auto& s : scores)
    rows.push_back(
        json::Object()
            .str("controller", s.entry)
            .str("scenario", s.scenario)
            .num("bound_s", s.bound_s)
            .raw("settling_s", s.settling_s ? json::number(*s.settling_s) : "null")
            .raw("settling_over_bound", s.settling_ratio ? json::number(*s.settling_ratio) : "null")
            .num("overshoot_pct", s.overshoot_pct)
            .num("steady_state_error_m", s.ss_err_m)
            .num("steady_state_error_rad", s.ss_err_rad)
            .num("hold_max_error_m", s.hold_max_err_m)
            .num("iae_xyz_m_s", s.iae_m_s)
            .num("iae_angles_rad_s", s.iae_rad_s)
            .num("thrust_energy_s", s.energy)
            .num("saturated_s", s.saturated_s)
            .boolean("armed_to_end", s.armed_to_end)
            .num("heap_allocations_after_start", static_cast<double>(s.heap_allocations_after_start))
            .raw("pack", s.has_pack ? json::Object()
                                          .num("v_start", s.pack_v_first)
                                          .num("v_lowest", s.pack_v_min)
                                          .num("v_end", s.pack_v_last)
                                          .num("used_mah", s.pack_used_mah)
                                          .num("first_move_heave_acc_mps2", s.first_move_heave_acc)
                                          .num("last_move_heave_acc_mps2", s.last_move_heave_acc)
                                          .str()
                                    : "null")
            .str());
  return json::Object().raw("scores", json::array(rows)).str();
}

}  // namespace firmware::scoreboard
