// rov-scoreboard: every controller (the report's and the tuned ones) over the scoreboard scenarios; writes
// docs/scoreboard.md, docs/scoreboard.json and docs/scoreboard_steps.png (docs/tuning.md).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "firmware/app/run_program.hpp"
#include "firmware/app/scoreboard.hpp"
#include "firmware/app/scoreboard_identified.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/util/cli.hpp"

#ifndef ROV_SOURCE_DIR
#define ROV_SOURCE_DIR "."
#endif

namespace cli = firmware::cli;
namespace fs = std::filesystem;

namespace {
void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error("cannot write " + p.string());
  f << text;
  f.close();  // flushes: a full disk shows here
  if (!f) throw std::runtime_error("cannot write " + p.string() + " (write failed)");
}
}  // namespace

int main(int argc, char** argv) {
  cli::App app{
      "rov-scoreboard: every controller over the same scenarios, scored against the time-optimal bound"};
  std::string root = ROV_SOURCE_DIR, docs, out = "out/scoreboard";
  bool no_plot = false;
  app.add_option("--root", root, "repository root (controllers, scenarios)")
      ->check(cli::existing_directory())
      ->capture_default_str();
  app.add_option("--docs", docs, "where scoreboard.md/.json/_steps.png go (default ROOT/docs)");
  app.add_option("--out", out, "folder for the step-response traces (CSV)")->capture_default_str();
  app.add_flag("--no-plot", no_plot, "skip the PNG (needs /usr/bin/python3 with matplotlib)");
  std::string try_controller;
  bool try_steps = false;
  app.add_option("--try", try_controller,
                 "score only this controller file (with trajectories) and print; writes nothing (for tuning)")
      ->check(cli::existing_file());
  app.add_flag("--try-steps", try_steps, "with --try: raw set-point steps instead of trajectories");
  try {
    app.parse(argc, argv);
  } catch (const cli::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (docs.empty()) docs = (fs::path(root) / "docs").string();
  try {
    namespace sb = firmware::scoreboard;
    if (!try_controller.empty()) {
      const sb::Entry e{try_controller, try_controller, !try_steps, true};
      for (const auto& c : sb::standard_cases(root)) {
        if (c.vehicle != e.vehicle) continue;  // --try flies the default vehicle's cases
        const sb::Score s = sb::run_one(e, c);
        std::printf(
            "%-15s settle %6s s (bound %.3f, ratio %5s)  overshoot %6.2f %%  ss %.4f m  hold max %.4f m  "
            "iae %.3f  energy %.2f  sat %.2f s%s\n",
            c.name.c_str(), s.settling_s ? std::to_string(*s.settling_s).substr(0, 5).c_str() : "never",
            s.bound_s, s.settling_ratio ? std::to_string(*s.settling_ratio).substr(0, 4).c_str() : "-",
            s.overshoot_pct, s.ss_err_m, s.hold_max_err_m, s.iae_m_s, s.energy, s.saturated_s,
            s.armed_to_end ? "" : "  FAILSAFE");
      }
      return 0;
    }
    const auto entries = sb::standard_entries(root);
    const auto cases = sb::standard_cases(root);
    std::vector<sb::Score> scores;
    fs::create_directories(out);
    fs::create_directories(docs);
    // Step traces of the first case for the PNG: t, then x y z of every controller.
    std::vector<firmware::SimRun> step_runs;
    std::vector<std::string> step_labels;
    for (const auto& c : cases) {
      for (const auto& e : entries) {
        if (!sb::flies(e, c)) continue;
        firmware::SimRun run;
        scores.push_back(sb::run_one(e, c, c.name == "step" ? &run : nullptr));
        const auto& s = scores.back();
        std::cout << c.name << " / " << e.label << ": settle "
                  << (s.settling_s ? std::to_string(*s.settling_s) : std::string("never")) << " s, overshoot "
                  << s.overshoot_pct << " %, hold max " << s.hold_max_err_m << " m\n";
        if (c.name == "step") {
          step_runs.push_back(std::move(run));
          step_labels.push_back(e.label);
        }
      }
    }
    // The identified vehicle (its own section): the identification flight, the fit, the design, the flights.
    const sb::IdentifiedBoard ib = sb::identified_board(root, (fs::path(out) / "identified").string());
    for (const auto& r : ib.rows)
      std::cout << ib.c.name << " / " << r.label << ": settle "
                << (r.score.settling_s ? std::to_string(*r.score.settling_s) : std::string("never"))
                << " s, hold max " << r.score.hold_max_err_m << " m\n";
    std::printf(
        "identified vehicle: identification flight + log + fit %.2f s CPU, design + %zu flights %.2f s CPU\n",
        ib.ident_cpu_s, ib.rows.size(), ib.flights_cpu_s);
    for (const auto& s : sb::identified_scores(ib)) scores.push_back(s);
    {
      std::ofstream csv(fs::path(out) / "step_traces.csv");
      csv << "controller,t,x,y,z\n";
      for (std::size_t i = 0; i < step_runs.size(); ++i)
        for (const auto& r : step_runs[i].records)
          csv << '"' << step_labels[i] << "\"," << r.t_s << ',' << r.eta_true(0) << ',' << r.eta_true(1)
              << ',' << r.eta_true(2) << '\n';
    }
    write(fs::path(docs) / "scoreboard.md",
          sb::markdown(entries, cases, scores, "build/host/bin/rov-scoreboard", sb::identified_markdown(ib)));
    write(fs::path(docs) / "scoreboard.json", sb::json(scores) + "\n");
    std::cout << "wrote " << (fs::path(docs) / "scoreboard.md").string() << " and scoreboard.json\n";
    if (!no_plot) {
      if (firmware::run_program({"/usr/bin/python3",
                                 (fs::path(root) / "host_sim/plot_scoreboard.py").string(),
                                 (fs::path(out) / "step_traces.csv").string(),
                                 (fs::path(docs) / "scoreboard_steps.png").string()}) != 0) {
        std::cerr << "rov-scoreboard: plotting failed (is python3-matplotlib installed?)\n";
        return 1;
      }
    }
  } catch (const firmware::config::ConfigError& e) {
    std::cerr << "rov-scoreboard: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rov-scoreboard: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
