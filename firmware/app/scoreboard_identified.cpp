#include "firmware/app/scoreboard_identified.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"
#include "control/trajectory/time_bound.hpp"
#include "firmware/configio/lqr_config.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/design/identify_log.hpp"
#include "firmware/flightlog/log_reader.hpp"

namespace firmware::scoreboard {

namespace fs = std::filesystem;

namespace {

double cpu_s() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string settle_text(const std::optional<double>& s) {
  return s ? fmt("%.2f", *s) : "never";
}

}  // namespace

IdentifiedBoard identified_board(const std::string& root, const std::string& work_dir) {
  IdentifiedBoard b;
  b.c.name = "step_identified";
  b.c.file = (fs::path(root) / "host_sim/scenarios/scoreboard/step_identified.toml").string();
  b.c.scenario = config::load_scenario(b.c.file);
  if (b.c.scenario.setpoints.empty())
    throw config::ConfigError(b.c.file + ": the scoreboard needs a [[setpoint]]");
  b.c.hold_from_s = 5.0;  // as step.toml's: after the move, about 3× its bound
  b.c.vehicle = fs::path(b.c.scenario.vehicle_file).stem().string();
  b.shipped_vehicle_file = b.c.scenario.vehicle_file;
  b.shipped_controller_file = b.c.scenario.controller_files.front();
  b.shipped = config::load_vehicle(b.shipped_vehicle_file);
  b.plant = config::apply_truth(b.shipped, b.c.scenario.truth);
  fs::create_directories(work_dir);

  // The identification flight on the case's plant, logged as rov-sim --log logs it, and its fit.
  const double t0 = cpu_s();
  config::Scenario id =
      config::load_scenario((fs::path(root) / "host_sim/scenarios/identify/identification.toml").string());
  if (fs::weakly_canonical(id.vehicle_file) != fs::weakly_canonical(b.shipped_vehicle_file))
    throw config::ConfigError(id.file + ": flies " + id.vehicle_file + ", " + b.c.file + " " +
                              b.shipped_vehicle_file + ": the identified board needs the same vehicle file");
  id.truth = b.c.scenario.truth;
  const std::string log_dir = (fs::path(work_dir) / "identification_log").string();
  fs::remove_all(log_dir);
  fs::create_directories(log_dir);
  SimOptions opt;
  opt.flight_log.dir = log_dir;
  const SimRun ident_run = run_scenario(id, id.controller_files.front(), opt);
  if (ident_run.status != "complete")
    throw std::runtime_error("the identification flight on " + b.c.file +
                             "'s plant did not complete: " + ident_run.failure);
  const flightlog::LogFile log = flightlog::read_logs({log_dir});
  const std::vector<control::ident::Sample> samples = design::identification_samples(log, b.shipped);
  b.fit = control::ident::identify(samples, b.shipped, control::ident::Options{});  // as rov-design identify
  if (!b.fit.not_excited.empty()) {
    std::string why = "the identification flight on " + b.c.file + "'s plant does not excite:";
    for (const std::string& n : b.fit.not_excited) why += "\n  " + n;
    throw std::runtime_error(why);
  }
  b.ident_cpu_s = cpu_s() - t0;

  // The identified vehicle file, and the tuned LQI's gains for it as rov-design lqr --write makes them,
  // beside a copy of the controller file (which names its gains file relative to itself).
  const double t1 = cpu_s();
  b.vehicle_file = (fs::path(work_dir) / (b.c.vehicle + "_identified.toml")).string();
  config::write_text_file(b.vehicle_file,
                          design::identified_vehicle_toml(b.shipped_vehicle_file, b.fit.vehicle,
                                                          "identified by rov-scoreboard (as rov-design "
                                                          "identify)"));
  b.controller_file = (fs::path(work_dir) / fs::path(b.shipped_controller_file).filename()).string();
  fs::copy_file(b.shipped_controller_file, b.controller_file, fs::copy_options::overwrite_existing);
  b.gains_file =
      (fs::path(work_dir) / config::TomlDoc::load(b.controller_file).string("controller.gains_file"))
          .string();
  const config::LqrDesign d = config::design_lqr_gains_file(config::load_vehicle(b.vehicle_file),
                                                            b.vehicle_file, b.controller_file, true);
  config::write_text_file(b.gains_file, config::lqr_gains_toml(d.file));

  // The step on the plant: the bound of the move on the plant itself (no controller can settle faster there).
  b.bound_s = control::move_bound(control::Model(b.plant), control::Allocator(b.plant),
                                  scored_move_start(b.c.scenario), b.c.scenario.setpoints.back().sp.eta_d)
                  .bound_s;
  for (const bool trajectory : {false, true})
    for (const bool identified : {false, true}) {
      config::Scenario sc = b.c.scenario;
      sc.trajectory = trajectory;
      SimOptions fly;
      if (identified) {
        sc.vehicle_file = b.vehicle_file;  // the controller's model
        fly.plant_vehicle_file =
            b.shipped_vehicle_file;  // the plant: the shipped file with the case's [truth]
      }
      const SimRun run = run_scenario(sc, identified ? b.controller_file : b.shipped_controller_file, fly);
      IdentifiedRow r;
      r.identified = identified;
      r.trajectory = trajectory;
      r.label = std::string("LQI tuned, ") + (identified ? "identified file" : "shipped file") +
                (trajectory ? " + trajectory" : ", raw steps");
      r.axes = score_axes(run, b.c);
      r.score = score_run(run, b.c, b.bound_s, r.axes);
      r.score.entry = r.label;
      b.rows.push_back(std::move(r));
    }
  b.flights_cpu_s = cpu_s() - t1;
  return b;
}

std::vector<Score> identified_scores(const IdentifiedBoard& b) {
  std::vector<Score> out;
  for (const auto& r : b.rows) out.push_back(r.score);
  return out;
}

std::string identified_markdown(const IdentifiedBoard& b) {
  std::string o = "## identified vehicle\n\n";
  o += "Issue 22's loop closed at scoreboard time, on the plant of `host_sim/scenarios/scoreboard/" +
       b.c.name +
       ".toml` (identification's plant A, docs/identification.md: added mass and quadratic damping ±30 %, "
       "linear "
       "damping ∓30 %, buoyancy +5 N from `" +
       fs::path(b.shipped_vehicle_file).filename().string() +
       "`). rov-scoreboard flies the identification manoeuvre "
       "(`host_sim/scenarios/identify/identification.toml`, "
       "sensors mode, the simulated sensors' noise) once on that plant, fits its flight log as `rov-design "
       "identify` does, designs `" +
       fs::path(b.shipped_controller_file).filename().string() +
       "`'s weights on the identified file as `rov-design lqr` does, and flies the case's step on the plant "
       "with both: **shipped file** (`lqi_tuned_gains.toml`, designed on the shipped file) and **identified "
       "file**. Truth feedback; the bound is the move's on the plant (" +
       fmt("%.3f", b.bound_s) + " s); hold error from t = " + fmt("%.0f", b.c.hold_from_s) +
       " s. Per axis: settling (s), overshoot (%) and the largest hold error (mm; mrad for the angles, which "
       "are not commanded to move).\n\n";
  o += "Identified against the file and the plant (surge, sway, heave, roll, pitch, yaw):\n\n";
  o += "| parameter | file | plant | identified |\n|---|---|---|---|\n";
  const auto vec_row = [&](const char* name, const control::Vec6& f, const control::Vec6& p,
                           const control::Vec6& i) {
    std::string a, bb, c;
    for (int j = 0; j < 6; ++j) {
      const char* sep = j ? " / " : "";
      a += sep + fmt("%.3f", f(j));
      bb += sep + fmt("%.3f", p(j));
      c += sep + fmt("%.3f", i(j));
    }
    o += std::string("| ") + name + " | " + a + " | " + bb + " | " + c + " |\n";
  };
  const control::VehicleParams& v = b.fit.vehicle;
  vec_row("added mass", b.shipped.added_mass, b.plant.added_mass, v.added_mass);
  vec_row("linear damping", b.shipped.linear_damping, b.plant.linear_damping, v.linear_damping);
  vec_row("quadratic damping", b.shipped.quadratic_damping, b.plant.quadratic_damping, v.quadratic_damping);
  o += "| W − B (N) | " + fmt("%.3f", b.shipped.weight_n - b.shipped.buoyancy_n) + " | " +
       fmt("%.3f", b.plant.weight_n - b.plant.buoyancy_n) + " | " + fmt("%.3f", v.weight_n - v.buoyancy_n) +
       " |\n\n";
  o += "| controller | settle (s) | settle / bound | overshoot % | hold max err (m) | settle x / y / z (s) | "
       "overshoot x / y / z % | hold max err x / y / z (mm) | hold max err φ / θ / ψ (mrad) | ss err (m) | "
       "∑u²dt (s) | saturated (s) |\n";
  o += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : b.rows) {
    const Score& s = r.score;
    std::string settle, over, hold_m, hold_rad;
    for (int d = 0; d < 6; ++d) {
      const AxisScore& x = r.axes[static_cast<std::size_t>(d)];
      const char* sep = (d % 3) ? " / " : "";
      if (d < 3) {
        settle += sep + (x.moved ? settle_text(x.settling_s) : std::string("–"));
        over += sep + (x.moved ? fmt("%.2f", x.overshoot_pct) : std::string("–"));
        hold_m += sep + fmt("%.1f", 1000.0 * x.hold_max_err);
      } else {
        hold_rad += sep + fmt("%.1f", 1000.0 * x.hold_max_err);
      }
    }
    o += "| " + r.label + (s.armed_to_end ? "" : " (failsafe)") + " | " + settle_text(s.settling_s) + " | " +
         (s.settling_ratio ? fmt("%.2f", *s.settling_ratio) : std::string("never")) + " | " +
         fmt("%.2f", s.overshoot_pct) + " | " + fmt("%.4f", s.hold_max_err_m) + " | " + settle + " | " +
         over + " | " + hold_m + " | " + hold_rad + " | " + fmt("%.4f", s.ss_err_m) + " | " +
         fmt("%.3f", s.energy) + " | " + fmt("%.2f", s.saturated_s) + " |\n";
  }
  o += "\n";
  return o;
}

}  // namespace firmware::scoreboard
