#include "firmware/flightlog/rov_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>

#include "firmware/app/log_writer.hpp"
#include "firmware/app/metrics.hpp"
#include "firmware/app/run_program.hpp"
#include "firmware/loop/events.hpp"
#include "firmware/loop/timing_stats.hpp"
#include "firmware/util/cli.hpp"

#ifndef ROV_SOURCE_DIR
#define ROV_SOURCE_DIR "."
#endif

namespace firmware::flightlog {

namespace {

constexpr const char* kEta[6] = {"x", "y", "z", "phi", "theta", "psi"};
constexpr const char* kNu[6] = {"u", "v", "w", "p", "q", "r"};
constexpr const char* kTau[6] = {"tau_x", "tau_y", "tau_z", "tau_k", "tau_m", "tau_n"};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int need_kind(const LogFile& f, const std::string& name) {
  const int k = f.kind_index(name);
  if (k < 0) throw LogFormatError(f.paths.front() + ": the log's schema has no record type \"" + name + "\"");
  return k;
}
int need_field(const LogFile& f, int k, const std::string& name) {
  const int i = f.kinds[static_cast<std::size_t>(k)].field(name);
  if (i < 0)
    throw LogFormatError(f.paths.front() + ": record " + f.kinds[static_cast<std::size_t>(k)].name +
                         " has no field \"" + name + "\"");
  return i;
}

/// The columns of state (and truth) that make a firmware::LogRecord.
struct StateColumns {
  int k = -1, truth = -1;
  int t = 0, eta[6]{}, nu[6]{}, eta_d[6]{}, tau[6]{}, cmd[8]{}, mode = 0, saturated = 0;
  int tt = 0, teta[6]{}, tnu[6]{};
  int timing = -1, ts = 0, step_us = 0;
  explicit StateColumns(const LogFile& f) {
    k = need_kind(f, "state");
    t = need_field(f, k, "t_s");
    for (int i = 0; i < 6; ++i) {
      eta[i] = need_field(f, k, kEta[i]);
      nu[i] = need_field(f, k, kNu[i]);
      eta_d[i] = need_field(f, k, std::string(kEta[i]) + "_d");
      tau[i] = need_field(f, k, kTau[i]);
    }
    for (int i = 0; i < 8; ++i) cmd[i] = need_field(f, k, "cmd_" + std::to_string(i + 1));
    mode = need_field(f, k, "mode");
    saturated = need_field(f, k, "saturated");
    timing = f.kind_index("timing");
    if (timing >= 0) {
      ts = need_field(f, timing, "t_s");
      step_us = need_field(f, timing, "step_us");
    }
    truth = f.kind_index("truth");
    if (truth >= 0 && f.count(truth) == 0) truth = -1;
    if (truth >= 0) {
      tt = need_field(f, truth, "t_s");
      for (int i = 0; i < 6; ++i) {
        teta[i] = need_field(f, truth, kEta[i]);
        tnu[i] = need_field(f, truth, kNu[i]);
      }
    }
  }
};

/// Walks the state records with the truth record of the same step (the estimate where there is none).
class StateWalker {
 public:
  StateWalker(const LogFile& f) : f_(f), c_(f) {}
  [[nodiscard]] std::size_t size() const { return f_.count(c_.k); }
  [[nodiscard]] bool has_truth() const { return c_.truth >= 0; }
  void get(std::size_t i, LogRecord& r, control::Vec6& nu_true) {
    r.t_s = f_.get(c_.k, i, c_.t);
    for (int d = 0; d < 6; ++d) {
      r.eta(d) = f_.get(c_.k, i, c_.eta[d]);
      r.nu(d) = f_.get(c_.k, i, c_.nu[d]);
      r.eta_d(d) = f_.get(c_.k, i, c_.eta_d[d]);
      r.tau(d) = f_.get(c_.k, i, c_.tau[d]);
    }
    for (int j = 0; j < 8; ++j) r.u(j) = f_.get(c_.k, i, c_.cmd[j]);
    r.mode = static_cast<uint8_t>(f_.get(c_.k, i, c_.mode));
    r.saturated = f_.get(c_.k, i, c_.saturated) != 0.0;
    r.step_us = 0.0f;
    if (c_.timing >= 0) {  // the scheduler's step time of the same step (rov-sim's column: the loop's own)
      const std::size_t n = f_.count(c_.timing);
      while (k_ < n && f_.get(c_.timing, k_, c_.ts) < r.t_s - 1e-9) ++k_;
      if (k_ < n && std::abs(f_.get(c_.timing, k_, c_.ts) - r.t_s) <= 1e-9)
        r.step_us = static_cast<float>(f_.get(c_.timing, k_, c_.step_us));
    }
    r.eta_true = r.eta;
    nu_true = r.nu;
    if (c_.truth < 0) return;
    const std::size_t n = f_.count(c_.truth);
    while (j_ < n && f_.get(c_.truth, j_, c_.tt) < r.t_s - 1e-9) ++j_;
    if (j_ < n && std::abs(f_.get(c_.truth, j_, c_.tt) - r.t_s) <= 1e-9) {
      for (int d = 0; d < 6; ++d) {
        r.eta_true(d) = f_.get(c_.truth, j_, c_.teta[d]);
        nu_true(d) = f_.get(c_.truth, j_, c_.tnu[d]);
      }
    } else {
      r.eta_true.setConstant(kNaN);
      nu_true.setConstant(kNaN);
    }
  }

 private:
  const LogFile& f_;
  StateColumns c_;
  std::size_t j_ = 0, k_ = 0;
};

double meta_num(const LogFile& f, const std::string& key, double fallback) {
  const std::string v = f.meta_value(key);
  if (v.empty()) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  return end != v.c_str() ? d : fallback;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

LoggedRun logged_run(const LogFile& f, uint64_t max_records) {
  LoggedRun out;
  SimRun& run = out.run;
  StateWalker w(f);
  out.measured_on = w.has_truth() ? "truth" : "estimate";
  run.status = "logged";
  run.scenario = f.meta_value("scenario");
  run.controller_type = f.meta_value("controller");
  run.controller_file = f.meta_value("controller_file");
  run.vehicle_file = f.meta_value("vehicle_file");
  run.estimator = f.meta_value("estimator");
  run.gains_designed_at_start = f.meta_value("gains_designed_at_start") == "true";
  run.realtime = f.meta_value("realtime") != "false";
  run.rate_hz = meta_num(f, "rate_hz", kNaN);
  run.plant_rate_hz = meta_num(f, "plant_rate_hz", kNaN);
  run.wall_time_s = kNaN;
  run.gyro_bias_final.setConstant(kNaN);
  const std::size_t n = w.size();
  const uint64_t limit = std::max<uint64_t>(max_records, 1);
  run.metrics_every_nth_step = std::max<uint64_t>(1, (n + limit - 1) / limit);
  LogRecord r;
  control::Vec6 nu;
  for (std::size_t i = 0; i < n; ++i) {
    w.get(i, r, nu);
    if (i % run.metrics_every_nth_step != 0) continue;
    run.records.push_back(r);
    run.nu_true.push_back(nu);
  }
  run.steps = n;
  run.duration_s = meta_num(f, "duration_s", n ? run.records.back().t_s : 0.0);
  if (const int k = f.kind_index("move"); k >= 0) {
    const int t = need_field(f, k, "t_s"), b = need_field(f, k, "bound_s");
    for (std::size_t i = 0; i < f.count(k); ++i) {
      Move m;
      m.t_s = f.get(k, i, t);
      for (int d = 0; d < 6; ++d) {
        m.from(d) = f.get(k, i, need_field(f, k, std::string("from_") + kEta[d]));
        m.to(d) = f.get(k, i, need_field(f, k, std::string("to_") + kEta[d]));
      }
      m.bound_s = f.get(k, i, b);
      run.moves.push_back(m);
    }
  }
  if (const int k = f.kind_index("event"); k >= 0) {
    const int t = need_field(f, k, "t_s"), c = need_field(f, k, "code"), d = need_field(f, k, "detail"),
              v = need_field(f, k, "value");
    for (std::size_t i = 0; i < f.count(k); ++i)
      run.events.push_back({f.get(k, i, t), static_cast<EventCode>(static_cast<int>(f.get(k, i, c))),
                            static_cast<int32_t>(f.get(k, i, d)), f.get(k, i, v)});
  }
  // The inertial filter reports whether it is in use (or fell back) from the first step; its counters are not
  // in the log.
  run.nav_counted = false;
  for (const auto& e : run.events)
    if (e.code == EventCode::kNavInertial || e.code == EventCode::kNavFallback) run.ins = true;
  if (const int k = f.kind_index("timing"); k >= 0) {
    const int s = need_field(f, k, "step_us"), j = need_field(f, k, "jitter_us"),
              m = need_field(f, k, "deadline_misses");
    for (std::size_t i = 0; i < f.count(k); ++i) {
      run.step_time.add(f.get(k, i, s));
      run.jitter.add(f.get(k, i, j));
    }
    if (f.count(k) > 0) run.deadline_misses = static_cast<uint64_t>(f.get(k, f.count(k) - 1, m));
  }
  if (const int k = f.kind_index("log_stats"); k >= 0 && f.count(k) > 0)
    run.log_dropped = static_cast<uint64_t>(f.get(k, f.count(k) - 1, need_field(f, k, "records_dropped")));
  run.log_file = f.paths.front();
  return out;
}

std::size_t write_sim_csv(const LogFile& f, const std::string& path) {
  StateWalker w(f);
  std::ofstream csv(path);
  if (!csv) throw OutputError("cannot write " + path + " (" + std::strerror(errno) + ")");
  csv << kLogCsvHeader;
  char row[1024];
  LogRecord r;
  control::Vec6 nu;
  for (std::size_t i = 0; i < w.size() && csv; ++i) {
    w.get(i, r, nu);
    csv.write(row, static_cast<std::streamsize>(format_log_row(r, nu, row, sizeof row)));
  }
  csv.close();
  if (!csv) throw OutputError("cannot write " + path + " (" + std::strerror(errno) + ")");
  return w.size();
}

namespace {

/// Quantities a log does not hold are unknown, not zero.
std::string unknown_as_null(std::string js) {
  for (const char* key : {"\"heap_allocations_after_start\":0", "\"accepted\":0", "\"rejected\":0"}) {
    const std::size_t at = js.find(key);
    if (at == std::string::npos) continue;
    const std::size_t colon = js.find(':', at);
    js.replace(colon + 1, 1, "null");
  }
  return js;
}

/// Per thruster with ESC reports: its node, the count and the range of each quantity.
void esc_summary(const LogFile& f, std::ostream& out) {
  const int k = f.kind_index("esc");
  if (k < 0 || f.count(k) == 0) return;
  const int th = need_field(f, k, "thruster"), node = need_field(f, k, "node_id"),
            volt = need_field(f, k, "voltage_v"), amp = need_field(f, k, "current_a"),
            temp = need_field(f, k, "temperature_c"), rpm = need_field(f, k, "rpm"),
            pwr = need_field(f, k, "power_rating_pct"), err = need_field(f, k, "error_count");
  struct Range {
    std::size_t n = 0;
    double node = 0, v_min = 1e300, v_max = -1e300, a_max = -1e300, t_max = -1e300, rpm_max = 0, p_max = 0,
           errors = 0;
  };
  std::map<int, Range> by;
  for (std::size_t i = 0; i < f.count(k); ++i) {
    Range& r = by[static_cast<int>(f.get(k, i, th))];
    ++r.n;
    r.node = f.get(k, i, node);
    r.v_min = std::min(r.v_min, f.get(k, i, volt));
    r.v_max = std::max(r.v_max, f.get(k, i, volt));
    r.a_max = std::max(r.a_max, f.get(k, i, amp));
    if (const double t = f.get(k, i, temp); std::isfinite(t)) r.t_max = std::max(r.t_max, t);
    r.rpm_max = std::max(r.rpm_max, std::abs(f.get(k, i, rpm)));
    r.p_max = std::max(r.p_max, f.get(k, i, pwr));
    r.errors = f.get(k, i, err);
  }
  for (const auto& [thruster, r] : by) {
    out << "esc thruster " << thruster << " node " << fmt(r.node) << ": " << r.n << " reports, "
        << fmt(r.v_min) << " … " << fmt(r.v_max) << " V, current max " << fmt(r.a_max)
        << " A, temperature max " << (r.t_max > -1e300 ? fmt(r.t_max) + " degC" : std::string("not reported"))
        << ", |rpm| max " << fmt(r.rpm_max) << ", power rating max " << fmt(r.p_max) << " %, error count "
        << fmt(r.errors) << "\n";
  }
}

/// The battery monitor's records: how many are valid, the voltage's range, the largest current, the charge
/// drawn and left at the last valid one; or that the vehicle had no monitor.
void battery_summary(const LogFile& f, std::ostream& out) {
  const int k = f.kind_index("battery");
  if (k < 0 || f.count(k) == 0) return;
  const int volt = need_field(f, k, "voltage_v"), amp = need_field(f, k, "current_a"),
            mah = need_field(f, k, "consumed_mah"), pct = need_field(f, k, "remaining_pct"),
            ok = need_field(f, k, "valid");
  std::size_t valid = 0, last = 0;
  double v_min = 1e300, v_max = -1e300, v_first = kNaN, a_max = -1e300;
  for (std::size_t i = 0; i < f.count(k); ++i) {
    if (f.get(k, i, ok) == 0.0) continue;
    const double v = f.get(k, i, volt);
    if (valid++ == 0) v_first = v;
    last = i;
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
    a_max = std::max(a_max, f.get(k, i, amp));
  }
  out << "battery: " << f.count(k) << " records, " << valid << " valid";
  if (valid == 0) {
    out << " (no battery monitor, or no sample from it)\n";
    return;
  }
  const double remaining = f.get(k, last, pct);
  out << "; " << fmt(v_first) << " V first, " << fmt(f.get(k, last, volt)) << " V last (" << fmt(v_min)
      << " … " << fmt(v_max) << " V), current max " << fmt(a_max) << " A, " << fmt(f.get(k, last, mah))
      << " mAh drawn, " << (remaining >= 0.0 ? fmt(remaining) + " % left" : std::string("capacity unknown"))
      << "\n";
}

void info(const LogFile& f, bool full_schema, std::ostream& out) {
  for (const std::string& p : f.paths) out << "file " << p << "\n";
  out << "format version " << f.version << ", " << f.bytes << " bytes in " << f.blocks << " blocks\n";
  for (const auto& [k, v] : f.meta) out << "meta " << k << " = " << v << "\n";
  const int ks = f.kind_index("state");
  if (ks >= 0 && f.count(ks) > 0) {
    const int t = need_field(f, ks, "t_s");
    const double t0 = f.get(ks, 0, t), t1 = f.get(ks, f.count(ks) - 1, t);
    out << "duration " << fmt(t1 - t0) << " s (t = " << fmt(t0) << " … " << fmt(t1) << " s), " << f.count(ks)
        << " steps\n";
  } else {
    out << "duration unknown: no state records\n";
  }
  out << "records:";
  for (std::size_t k = 0; k < f.kinds.size(); ++k)
    out << " " << f.kinds[k].name << " " << f.count(static_cast<int>(k));
  out << "\n";
  const int kl = f.kind_index("log_stats");
  if (kl >= 0 && f.count(kl) > 0) {
    const std::size_t last = f.count(kl) - 1;
    out << "drops " << fmt(f.get(kl, last, need_field(f, kl, "records_dropped"))) << " of "
        << fmt(f.get(kl, last, need_field(f, kl, "records_pushed")))
        << " records pushed (queue full); writer CPU "
        << fmt(f.get(kl, last, need_field(f, kl, "writer_cpu_s"))) << " s\n";
  } else {
    out << "drops unknown: no log_stats record (the writer stopped before its first flush)\n";
  }
  const int kt = f.kind_index("timing");
  if (kt >= 0 && f.count(kt) > 0) {
    TimingStats st;
    double max_consecutive = 0.0;
    const int s = need_field(f, kt, "step_us"), c = need_field(f, kt, "consecutive_misses");
    for (std::size_t i = 0; i < f.count(kt); ++i) {
      st.add(f.get(kt, i, s));
      max_consecutive = std::max(max_consecutive, f.get(kt, i, c));
    }
    out << "deadline misses " << fmt(f.get(kt, f.count(kt) - 1, need_field(f, kt, "deadline_misses")))
        << " (at most " << fmt(max_consecutive) << " in a row); step us median " << fmt(st.quantile_us(0.5))
        << " p99 " << fmt(st.quantile_us(0.99)) << " max " << fmt(st.max_us()) << "\n";
  }
  const int km = f.kind_index("mode");
  if (km >= 0) {
    const int t = need_field(f, km, "t_s"), m = need_field(f, km, "mode"),
              s = need_field(f, km, "supervisor"), fm = need_field(f, km, "flight_mode");
    for (std::size_t i = 0; i < f.count(km); ++i)
      out << "mode t=" << fmt(f.get(km, i, t)) << " "
          << f.enum_name("mode", static_cast<int>(f.get(km, i, m))) << " supervisor "
          << f.enum_name("supervisor", static_cast<int>(f.get(km, i, s))) << " flight mode "
          << f.enum_name("flight_mode", static_cast<int>(f.get(km, i, fm))) << "\n";
  }
  const int ke = f.kind_index("event");
  if (ke >= 0) {
    const int t = need_field(f, ke, "t_s"), c = need_field(f, ke, "code"), d = need_field(f, ke, "detail"),
              v = need_field(f, ke, "value");
    out << "events " << f.count(ke) << "\n";
    for (std::size_t i = 0; i < f.count(ke); ++i) {
      const std::string name = f.enum_name("event", static_cast<int>(f.get(ke, i, c)));
      out << "event t=" << fmt(f.get(ke, i, t)) << " " << name << " (" << fmt(f.get(ke, i, d)) << ", "
          << fmt(f.get(ke, i, v)) << ")";
      if (name == "arm_refused" && f.enums.count("arm_refusal") != 0)  // detail: the reason's code
        out << " " << f.enum_name("arm_refusal", static_cast<int>(f.get(ke, i, d)));
      out << "\n";
    }
  }
  battery_summary(f, out);
  esc_summary(f, out);
  out << "schema:\n";
  for (const LogRecordKind& k : f.kinds) {
    out << "  record " << k.id << " " << k.name << " (" << k.size << " bytes, " << k.fields.size()
        << " fields): " << k.what << "\n";
    if (!full_schema) continue;
    for (const LogField& fd : k.fields)
      out << "    " << fd.name << " " << to_string(fd.type) << " " << fd.unit << "\n";
  }
}

void csv(const LogFile& f, const std::string& record, const std::string& fields, std::ostream& out) {
  const int k = f.kind_index(record);
  if (k < 0) {
    std::string names;
    for (const auto& rk : f.kinds) names += (names.empty() ? "" : ", ") + rk.name;
    throw LogFormatError("--record = \"" + record + "\": no such record type in " + f.paths.front() + " (" +
                         names + ")");
  }
  const LogRecordKind& rk = f.kinds[static_cast<std::size_t>(k)];
  std::vector<int> cols;
  if (fields.empty()) {
    for (std::size_t i = 0; i < rk.fields.size(); ++i) cols.push_back(static_cast<int>(i));
  } else {
    std::size_t at = 0;
    while (at <= fields.size()) {
      const std::size_t comma = std::min(fields.find(',', at), fields.size());
      const std::string name = fields.substr(at, comma - at);
      const int i = rk.field(name);
      if (i < 0) {
        std::string names;
        for (const auto& fd : rk.fields) names += (names.empty() ? "" : ", ") + fd.name;
        throw LogFormatError("--fields: \"" + name + "\" is not a field of " + record + " (" + names + ")");
      }
      cols.push_back(i);
      at = comma + 1;
    }
  }
  for (std::size_t c = 0; c < cols.size(); ++c)
    out << (c ? "," : "") << rk.fields[static_cast<std::size_t>(cols[c])].name;
  out << "\n";
  for (std::size_t i = 0; i < f.count(k); ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const LogField& fd = rk.fields[static_cast<std::size_t>(cols[c])];
      const double v = f.get(k, i, cols[c]);
      out << (c ? "," : "");
      if (fd.unit.rfind("enum:", 0) == 0)
        out << f.enum_name(fd.unit.substr(5), static_cast<int>(v));
      else
        out << fmt(v);
    }
    out << "\n";
  }
}

}  // namespace

int rov_log(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  cli::App app{"rov-log: read the flight logs of rov-fw and rov-sim (--log DIR; docs/flight-log.md)"};
  app.require_subcommand(1);
  std::vector<std::string> logs;
  bool full_schema = false, json = false, csv_only = false;
  std::string record = "state", fields, out_file, out_dir;
  cli::App* c_info = app.add_subcommand(
      "info", "files, duration, record counts, drops, modes, events, battery, ESCs, schema");
  c_info->add_option("logs", logs, "log files, or a folder (its newest session)")->required();
  c_info->add_flag("--schema", full_schema, "list every field with its type and unit");
  cli::App* c_csv = app.add_subcommand("csv", "one record type's fields as CSV");
  c_csv->add_option("logs", logs, "log files, or a folder (its newest session)")->required();
  c_csv->add_option("--record", record, "record type (default state; rov-log info lists them)");
  c_csv->add_option("--fields", fields, "comma-separated field names (default: all)");
  c_csv->add_option("--out", out_file, "write here instead of stdout");
  cli::App* c_plot =
      app.add_subcommand("plot", "rov-sim's figures (positions, orientations, thrusters) of the log");
  c_plot->add_option("logs", logs, "log files, or a folder (its newest session)")->required();
  c_plot->add_option("--out", out_dir, "folder for log.csv (rov-sim's layout) and the PNG figures")
      ->required();
  c_plot->add_flag("--csv-only", csv_only, "write log.csv only (no matplotlib needed)");
  cli::App* c_sum = app.add_subcommand("summary", "rov-sim's summary metrics of the logged run");
  c_sum->add_option("logs", logs, "log files, or a folder (its newest session)")->required();
  c_sum->add_flag("--json", json, "print summary.json's layout");
  try {
    app.parse(args);
  } catch (const cli::ParseError& e) {
    const int rc = app.exit(e, out, err);
    return rc == 0 ? 0 : 2;
  }
  try {
    const LogFile f = read_logs(logs);
    if (!f.warning.empty()) err << "rov-log: warning: " << f.warning << "\n";
    if (c_info->parsed()) {
      info(f, full_schema, out);
    } else if (c_csv->parsed()) {
      if (out_file.empty()) {
        csv(f, record, fields, out);
      } else {
        std::ofstream o(out_file);
        if (!o) throw OutputError("cannot write " + out_file + " (" + std::strerror(errno) + ")");
        csv(f, record, fields, o);
        o.close();
        if (!o) throw OutputError("cannot write " + out_file + " (" + std::strerror(errno) + ")");
      }
    } else if (c_plot->parsed()) {
      std::error_code ec;
      std::filesystem::create_directories(out_dir, ec);
      if (!std::filesystem::is_directory(out_dir, ec))
        throw config::ConfigError("--out = \"" + out_dir + "\": cannot create the folder");
      const std::size_t rows = write_sim_csv(f, out_dir + "/log.csv");
      out << out_dir << "/log.csv: " << rows << " rows"
          << (f.kind_index("truth") >= 0 && f.count(f.kind_index("truth")) > 0
                  ? ""
                  : " (no truth records: x … psi are the estimate)")
          << "\n";
      if (!csv_only) {
        std::string script = "host_sim/plot_run.py";
        if (!std::filesystem::exists(script)) script = std::string(ROV_SOURCE_DIR) + "/host_sim/plot_run.py";
        if (run_program({"/usr/bin/python3", script, out_dir}) != 0) {
          err << "rov-log: plotting failed for " << out_dir << " (is python3-matplotlib installed?)\n";
          return 1;
        }
        out << out_dir << ": positions.png orientations.png thrusters.png\n";
      }
    } else if (c_sum->parsed()) {
      const LoggedRun lr = logged_run(f);
      if (json)
        out << unknown_as_null(summary_json(lr.run)) << "\n";
      else
        out << summary_table(lr.run) << "measured on the " << lr.measured_on << " (" << f.paths.front()
            << ")\n";
    }
    return 0;
  } catch (const LogFormatError& e) {
    err << "rov-log: " << e.what() << "\n";
    return 2;
  } catch (const config::ConfigError& e) {
    err << "rov-log: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "rov-log: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace firmware::flightlog
