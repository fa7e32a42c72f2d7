// The flight log (docs/flight-log.md): writer → reader round trip by the schema in the file's header, the
// lock-free queue's drops counted and logged, rotation and the folder's size cap, corrupt and truncated files
// refused with the byte and the reason (never a crash), rov-sim and rov-fw (on the simulated board) writing
// logs that rov-log reads: info, csv, plot's CSV layout and summary with rov-sim's metrics.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/app/log_writer.hpp"
#include "firmware/app/sim_board.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/flightlog/flight_log.hpp"
#include "firmware/flightlog/log_reader.hpp"
#include "firmware/flightlog/rov_log.hpp"
#include "firmware/vehicle/fw_app.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/source_tree.hpp"
#include "tests/support/udp_topside.hpp"

namespace firmware::flightlog {
namespace {

namespace fs = std::filesystem;
using rov_test::kRoot;

/// A fresh folder per test.
std::string temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rov_flightlog_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream o(path, std::ios::binary | std::ios::trunc);
  o.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

/// A port free at the time of asking (the program binds it right after).
uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  (void)::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

StateRecord state_at(int i) {
  StateRecord s{};
  s.t_s = 0.01 * i;
  for (int d = 0; d < 6; ++d) {
    s.eta[d] = static_cast<float>(i + 0.1 * d);
    s.nu[d] = static_cast<float>(-0.5 * d);
    s.eta_d[d] = static_cast<float>(d);
    s.tau[d] = static_cast<float>(10 * d + 1);
  }
  for (int j = 0; j < 8; ++j) s.cmd[j] = static_cast<float>(0.1 * j - 0.4);
  s.mode = 1;
  s.supervisor = 1;
  s.failed_mask = 0x21;
  return s;
}

int run_tool(const std::vector<std::string>& args, std::string& out, std::string& err) {
  std::ostringstream o, e;
  const int rc = rov_log(args, o, e);
  out = o.str();
  err = e.str();
  return rc;
}

TEST(FlightLog, SchemaInTheHeaderIsTheCompiledOneAndEveryStructMatchesItsFields) {
  const std::string dir = temp_dir("schema");
  FlightLogOptions o;
  o.dir = dir;
  {
    FlightLog log(o, {{"program", "test"}});
    EXPECT_EQ(log.close(), "");
  }
  const LogFile f = read_logs({dir});
  ASSERT_EQ(f.kinds.size(), schema().size());
  for (std::size_t k = 0; k < f.kinds.size(); ++k) {
    const RecordDesc& d = schema()[k];
    SCOPED_TRACE(d.name);
    EXPECT_EQ(f.kinds[k].id, static_cast<int>(d.id));
    EXPECT_EQ(f.kinds[k].name, d.name);
    EXPECT_EQ(f.kinds[k].size, d.size());
    ASSERT_EQ(f.kinds[k].fields.size(), d.fields.size());
    for (std::size_t i = 0; i < d.fields.size(); ++i) {
      EXPECT_EQ(f.kinds[k].fields[i].name, d.fields[i].name);
      EXPECT_EQ(f.kinds[k].fields[i].type, d.fields[i].type);
      EXPECT_EQ(f.kinds[k].fields[i].unit, d.fields[i].unit);
    }
  }
  EXPECT_EQ(f.meta_value("program"), "test");
  EXPECT_EQ(f.meta_value("session"), "1");
  EXPECT_EQ(f.enum_name("event", static_cast<int>(EventCode::kArmed)), "armed");
  EXPECT_EQ(f.enum_name("mode", 2), "failsafe");
}

TEST(FlightLog, RoundTripWriterToReaderByFieldName) {
  const std::string dir = temp_dir("roundtrip");
  FlightLogOptions o;
  o.dir = dir;
  FlightLog log(o, {{"program", "test"}, {"rate_hz", "100"}});
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(log.queue().push(state_at(i)));
  EventRecord e{};
  e.t_s = 1.25;
  e.code = static_cast<uint8_t>(EventCode::kLeak);
  e.detail = -7;
  e.value = 3.5e9;
  ASSERT_TRUE(log.queue().push(e));
  ASSERT_EQ(log.close(), "");
  const FlightLog::Stats st = log.stats();
  EXPECT_EQ(st.records_written, 501u);
  EXPECT_EQ(st.records_dropped, 0u);
  EXPECT_EQ(st.files, 1u);

  const LogFile f = read_logs(log.files());
  EXPECT_EQ(f.warning, "");
  const int k = f.kind_index("state");
  ASSERT_GE(k, 0);
  ASSERT_EQ(f.count(k), 500u);
  const LogRecordKind& s = f.kinds[static_cast<std::size_t>(k)];
  EXPECT_DOUBLE_EQ(f.get(k, 321, s.field("t_s")), 3.21);
  EXPECT_FLOAT_EQ(static_cast<float>(f.get(k, 321, s.field("x"))), 321.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(f.get(k, 321, s.field("psi"))), static_cast<float>(321 + 0.5));
  EXPECT_FLOAT_EQ(static_cast<float>(f.get(k, 321, s.field("r"))), -2.5f);
  EXPECT_FLOAT_EQ(static_cast<float>(f.get(k, 321, s.field("z_d"))), 2.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(f.get(k, 321, s.field("tau_n"))), 51.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(f.get(k, 321, s.field("cmd_8"))), 0.3f);
  EXPECT_EQ(f.get(k, 321, s.field("failed_mask")), 0x21);
  const int ke = f.kind_index("event");
  ASSERT_EQ(f.count(ke), 1u);
  EXPECT_EQ(f.get(ke, 0, f.kinds[static_cast<std::size_t>(ke)].field("detail")), -7);
  EXPECT_EQ(f.get(ke, 0, f.kinds[static_cast<std::size_t>(ke)].field("value")), 3.5e9);
  EXPECT_EQ(f.enum_name("event",
                        static_cast<int>(f.get(ke, 0, f.kinds[static_cast<std::size_t>(ke)].field("code")))),
            "leak");
  // The writer's own record, at least at the close: nothing dropped.
  const int kl = f.kind_index("log_stats");
  ASSERT_GE(f.count(kl), 1u);
  EXPECT_EQ(f.get(kl, f.count(kl) - 1, f.kinds[static_cast<std::size_t>(kl)].field("records_pushed")), 501.0);
  EXPECT_EQ(f.get(kl, f.count(kl) - 1, f.kinds[static_cast<std::size_t>(kl)].field("records_dropped")), 0.0);
  // A second log in the folder is the next session.
  FlightLog second(o, {});
  EXPECT_EQ(second.close(), "");
  EXPECT_NE(second.files().front().find("log-000002-000.rlog"), std::string::npos) << second.files().front();
}

TEST(FlightLog, PushIsAllocationFreeAndAFullQueueDropsAndCounts) {
  RecordQueue q(4);
  const StateRecord s = state_at(1);
  uint64_t allocations = 0;
  int accepted = 0;
  {
    alloc::reset();
    alloc::CountingScope counting;
    for (int i = 0; i < 10; ++i) accepted += q.push(s) ? 1 : 0;
    allocations = alloc::count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(accepted, 4);
  EXPECT_EQ(q.dropped(), 6u);
  ASSERT_NE(q.front(), nullptr);
  EXPECT_EQ(q.front()->type, static_cast<uint8_t>(RecordType::kState));
  EXPECT_EQ(std::memcmp(q.front()->bytes, &s, sizeof s), 0);
  q.release();
  EXPECT_TRUE(q.push(s));  // room again
}

TEST(FlightLog, DropsOfAFullQueueAreCountedInTheLogItself) {
  const std::string dir = temp_dir("drops");
  FlightLogOptions o;
  o.dir = dir;
  o.queue_records = 2;  // the writer sleeps 20 ms when idle: a burst overflows it
  FlightLog log(o, {});
  uint64_t accepted = 0;
  constexpr int kPushes = 20000;
  for (int i = 0; i < kPushes; ++i) accepted += log.queue().push(state_at(i)) ? 1 : 0;
  ASSERT_EQ(log.close(), "");
  const FlightLog::Stats st = log.stats();
  EXPECT_GT(st.records_dropped, 0u);
  EXPECT_EQ(st.records_dropped + accepted, static_cast<uint64_t>(kPushes));
  EXPECT_EQ(st.records_written, accepted);
  const LogFile f = read_logs({dir});
  EXPECT_EQ(f.count(f.kind_index("state")), accepted);
  const int kl = f.kind_index("log_stats");
  EXPECT_EQ(f.get(kl, f.count(kl) - 1, f.kinds[static_cast<std::size_t>(kl)].field("records_dropped")),
            static_cast<double>(st.records_dropped));
  std::string out, err;
  ASSERT_EQ(run_tool({"info", dir}, out, err), 0) << err;
  EXPECT_NE(out.find("drops " + std::to_string(st.records_dropped) + " of "), std::string::npos) << out;
}

/// The thread of this process named `name` (a helper names itself once its scheduling is set): its id, or −1
/// after 2 s.
pid_t task_named(const std::string& name) {
  for (int tries = 0; tries < 200; ++tries) {
    for (const auto& e : fs::directory_iterator("/proc/self/task")) {
      std::ifstream in(e.path() / "comm");
      std::string comm;
      std::getline(in, comm);
      if (comm == name) return static_cast<pid_t>(std::stol(e.path().filename().string()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1;
}

// A thread inherits its creator's policy and affinity: the writers of a SCHED_FIFO loop pinned to one CPU
// must not run at the loop's priority on its CPU (an equal-priority FIFO thread is not preempted, a block
// write would delay the loop's release). Both writers put themselves back to SCHED_OTHER on every online CPU.
TEST(FlightLog, WritersOfAPinnedRealTimeLoopRunAsOrdinaryThreadsOnTheOtherCpus) {
  const std::string dir = temp_dir("rt_writers");
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  std::string failure;
  int fifo_rc = 0;
  std::thread loop_thread([&] {
    sched_param sp{};
    sp.sched_priority = 10;
    fifo_rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (fifo_rc != 0) return;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(0, &one);
    if (pthread_setaffinity_np(pthread_self(), sizeof one, &one) != 0) failure = "cannot pin the loop thread";
    FlightLogOptions o;
    o.dir = dir;
    FlightLog log(o, {});
    LogWriter csv(dir + "/log.csv", true);
    for (const char* name : {"rov-flightlog", "rov-csvlog"}) {
      const pid_t tid = task_named(name);
      if (tid < 0) {
        failure += std::string(name) + ": no such thread; ";
        continue;
      }
      const int policy = sched_getscheduler(tid);
      cpu_set_t set;
      CPU_ZERO(&set);
      const bool got = sched_getaffinity(tid, sizeof set, &set) == 0;
      if (policy != SCHED_OTHER) failure += std::string(name) + ": policy " + std::to_string(policy) + "; ";
      // Every CPU but the loop's (all of them on a one-CPU machine).
      const int expected = cpus > 1 ? static_cast<int>(cpus) - 1 : 1;
      if (!got || CPU_COUNT(&set) != expected || (cpus > 1 && CPU_ISSET(0, &set)))
        failure += std::string(name) + ": on " + std::to_string(CPU_COUNT(&set)) + " CPUs" +
                   (CPU_ISSET(0, &set) ? ", the loop's among them; " : "; ");
    }
    // The loop thread keeps what it was given.
    if (sched_getscheduler(0) != SCHED_FIFO) failure += "the loop thread lost SCHED_FIFO; ";
    if (log.close() != "") failure += "close failed; ";
  });
  loop_thread.join();
  if (fifo_rc == EPERM) GTEST_SKIP() << "SCHED_FIFO not permitted here (needs root or CAP_SYS_NICE)";
  ASSERT_EQ(fifo_rc, 0) << std::strerror(fifo_rc);
  EXPECT_EQ(failure, "");
}

TEST(FlightLog, RotatesAtTheFileCapAndKeepsTheFolderUnderItsTotal) {
  const std::string dir = temp_dir("rotation");
  FlightLogOptions o;
  o.dir = dir;
  o.max_file_bytes = 64 * 1024;
  o.max_total_bytes = 200 * 1024;
  o.wait_when_full = true;  // nothing dropped: the count below is exact
  o.queue_records = 256;
  FlightLog log(o, {{"program", "test"}});
  constexpr int kRecords = 6000;  // ~1.1 MB of state records
  for (int i = 0; i < kRecords; ++i) ASSERT_TRUE(log.queue().push(state_at(i)));
  ASSERT_EQ(log.close(), "");
  const FlightLog::Stats st = log.stats();
  EXPECT_GE(st.files, 17u);
  EXPECT_GT(st.files_deleted, 0u);
  uint64_t total = 0;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_LE(e.file_size(), o.max_file_bytes) << e.path();
    total += e.file_size();
    left.push_back(e.path().string());
  }
  EXPECT_LE(total, o.max_total_bytes);
  std::sort(left.begin(), left.end());
  // Each remaining file reads alone (its own header); together they are the newest part of the session,
  // ending with the last record.
  std::size_t states = 0;
  for (const std::string& p : left) {
    const LogFile f = read_logs({p});
    states += f.count(f.kind_index("state"));
  }
  const LogFile all = read_logs({dir});
  const int k = all.kind_index("state");
  EXPECT_EQ(all.count(k), states);
  EXPECT_GT(states, 500u);
  EXPECT_LT(states, static_cast<std::size_t>(kRecords));
  EXPECT_DOUBLE_EQ(all.get(k, all.count(k) - 1, 0), state_at(kRecords - 1).t_s);
}

TEST(FlightLog, CorruptAndTruncatedFilesGiveClearErrorsNeverACrash) {
  const std::string dir = temp_dir("corrupt");
  FlightLogOptions o;
  o.dir = dir;
  FlightLog log(o, {});
  for (int i = 0; i < 300; ++i) ASSERT_TRUE(log.queue().push(state_at(i)));
  ASSERT_EQ(log.close(), "");
  const std::string path = log.files().front();
  const std::vector<uint8_t> good = read_bytes(path);
  const auto error_of = [&](const std::vector<uint8_t>& b) -> std::string {
    try {
      const LogFile f = parse_log(b.data(), b.size(), "x.rlog");
      return f.warning.empty() ? "" : "warning: " + f.warning;
    } catch (const LogFormatError& e) {
      return e.what();
    }
  };
  EXPECT_EQ(error_of(good), "");
  EXPECT_NE(error_of({}).find("x.rlog: not a rovctl flight log"), std::string::npos);
  const std::vector<uint8_t> text = {'t', 'i', 'm', 'e', ',', 'x', '\n', '0', ',', '1', '\n', '\n'};
  EXPECT_NE(error_of(text).find("not a rovctl flight log"), std::string::npos);
  // Cut inside the header; inside the last block (a writer killed): the blocks before it read, with a
  // warning.
  std::vector<uint8_t> cut(good.begin(), good.begin() + 100);
  EXPECT_NE(error_of(cut).find("truncated inside the header"), std::string::npos) << error_of(cut);
  cut.assign(good.begin(), good.end() - 10);
  EXPECT_NE(error_of(cut).find("warning: x.rlog: truncated at byte"), std::string::npos) << error_of(cut);
  // A flipped byte in the data: the block's checksum.
  std::vector<uint8_t> flipped = good;
  flipped[flipped.size() - 50] ^= 0x40;
  EXPECT_NE(error_of(flipped).find("block checksum mismatch"), std::string::npos) << error_of(flipped);
  flipped = good;
  flipped[20] ^= 0x01;
  EXPECT_NE(error_of(flipped).find("header checksum mismatch"), std::string::npos) << error_of(flipped);
  // The tool: a corrupt file exits 2 with the reason; a truncated one reads with a warning.
  write_bytes(dir + "/flipped.rlog", flipped);
  std::string out, err;
  EXPECT_EQ(run_tool({"info", dir + "/flipped.rlog"}, out, err), 2);
  EXPECT_NE(err.find("rov-log: " + dir + "/flipped.rlog: byte"), std::string::npos) << err;
  write_bytes(dir + "/cut.rlog", cut);
  EXPECT_EQ(run_tool({"info", dir + "/cut.rlog"}, out, err), 0) << err;
  EXPECT_NE(err.find("warning"), std::string::npos) << err;
  EXPECT_EQ(run_tool({"info", dir + "/missing.rlog"}, out, err), 2);
  EXPECT_NE(err.find("missing.rlog: cannot read"), std::string::npos) << err;
  // Random damage anywhere: an error or a warning, never a crash (the fuzz target does this at length).
  std::mt19937 rng(1);
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<uint8_t> b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int j = 0; j < flips; ++j) b[rng() % b.size()] = static_cast<uint8_t>(rng());
    if (trial % 3 == 0) b.resize(rng() % b.size());
    (void)error_of(b);
  }
}

TEST(FlightLog, BadOptionsAreRefusedNamingTheOption) {
  const std::string dir = temp_dir("options");
  const std::string file = dir + "/a_file";
  write_bytes(file, {1, 2, 3});
  const auto error_of = [](const std::string& d, double file_mib, double total_mib) -> std::string {
    try {
      (void)options_from_cli(d, file_mib, total_mib);
      return "";
    } catch (const config::ConfigError& e) {
      return e.what();
    }
  };
  EXPECT_EQ(error_of(dir, 64, 1024), "");
  EXPECT_EQ(error_of(file, 64, 1024), "--log = \"" + file + "\": not a folder");
  EXPECT_NE(error_of(dir, 0, 1024).find("--log-file-mb = 0"), std::string::npos);
  EXPECT_NE(error_of(dir, 64, 8).find("--log-total-mb = 8"), std::string::npos);
  EXPECT_NE(error_of(dir, std::nan(""), 8).find("--log-file-mb"), std::string::npos);
}

/// A short default mission with the flight log on, in simulated time.
struct LoggedMission {
  std::string dir;
  SimRun run;
  explicit LoggedMission(const std::string& name, double duration_s,
                         const std::string& scenario = "host_sim/scenarios/default_mission.toml")
      : dir(temp_dir(name)) {
    const config::Scenario sc = config::load_scenario(kRoot + "/" + scenario);
    SimOptions opt;
    opt.duration_s = duration_s;
    opt.flight_log.dir = dir;
    run = run_scenario(sc, sc.controller_files.front(), opt);
  }
};

TEST(FlightLog, RovSimLogsEveryStepAndRovLogSummaryHasRovSimsMetrics) {
  const LoggedMission m("sim", 20.0);
  ASSERT_EQ(m.run.flight_log_files.size(), 1u);
  EXPECT_EQ(m.run.flight_log_stats.records_dropped, 0u);
  const LogFile f = read_logs({m.dir});
  EXPECT_EQ(f.meta_value("program"), "rov-sim");
  EXPECT_EQ(f.meta_value("scenario"), "default_mission");
  EXPECT_EQ(f.count(f.kind_index("state")), m.run.steps);
  EXPECT_EQ(f.count(f.kind_index("truth")), m.run.steps);
  EXPECT_EQ(f.count(f.kind_index("timing")), m.run.steps);
  EXPECT_EQ(f.count(f.kind_index("move")), m.run.moves.size());
  EXPECT_GT(f.count(f.kind_index("imu")), m.run.steps / 2);
  EXPECT_GT(f.count(f.kind_index("dvl")), 100u);
  EXPECT_GT(f.count(f.kind_index("mag")), 100u);
  EXPECT_EQ(f.count(f.kind_index("event")), m.run.events.size());
  // No battery monitor on this vehicle (no [battery]): the battery record once a second, valid = 0, zeros.
  const int kb = f.kind_index("battery");
  EXPECT_GE(f.count(kb), 19u);
  EXPECT_LE(f.count(kb), 21u);
  for (std::size_t i = 0; i < f.count(kb); ++i) {
    EXPECT_EQ(f.get(kb, i, f.kinds[static_cast<std::size_t>(kb)].field("valid")), 0.0);
    EXPECT_EQ(f.get(kb, i, f.kinds[static_cast<std::size_t>(kb)].field("voltage_v")), 0.0);
  }

  // summary: rov-sim's metrics (firmware/app/metrics) on the logged run, float precision aside.
  const LoggedRun lr = logged_run(f);
  EXPECT_EQ(lr.measured_on, "truth");
  const auto want = dof_metrics(m.run.records), got = dof_metrics(lr.run.records);
  for (int d = 0; d < 6; ++d) {
    SCOPED_TRACE(d);
    EXPECT_NEAR(got[static_cast<std::size_t>(d)].final, want[static_cast<std::size_t>(d)].final, 1e-5);
    EXPECT_NEAR(got[static_cast<std::size_t>(d)].iae, want[static_cast<std::size_t>(d)].iae, 1e-4);
    EXPECT_EQ(got[static_cast<std::size_t>(d)].settling_time_s.has_value(),
              want[static_cast<std::size_t>(d)].settling_time_s.has_value());
  }
  const auto wm = move_metrics(m.run.records, m.run.moves), gm = move_metrics(lr.run.records, lr.run.moves);
  ASSERT_EQ(gm.size(), wm.size());
  for (std::size_t i = 0; i < wm.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(gm[i].move.bound_s, wm[i].move.bound_s, 1e-4);
    EXPECT_NEAR(gm[i].hold_max_err_m, wm[i].hold_max_err_m, 1e-5);
    ASSERT_EQ(gm[i].settled_s.has_value(), wm[i].settled_s.has_value());
    if (wm[i].settled_s) {
      EXPECT_NEAR(*gm[i].settled_s, *wm[i].settled_s, 0.011);
    }
  }
  EXPECT_EQ(lr.run.events.size(), m.run.events.size());
  EXPECT_EQ(lr.run.deadline_misses, m.run.deadline_misses);

  std::string out, err;
  ASSERT_EQ(run_tool({"summary", "--json", m.dir}, out, err), 0) << err;
  EXPECT_NE(out.find("\"moves\":[{"), std::string::npos) << out;
  EXPECT_NE(out.find("\"heap_allocations_after_start\":null"), std::string::npos) << out;
  // The navigation filter in use comes from the log's events; its counters are not logged: null, not zeros.
  ASSERT_TRUE(m.run.ins);
  EXPECT_TRUE(lr.run.ins);
  EXPECT_NE(out.find("\"navigation\":{\"filter\":\"ins\",\"dvl_accepted\":null"), std::string::npos) << out;
  EXPECT_NE(out.find("\"xy_std_m\":null"), std::string::npos) << out;
  ASSERT_EQ(run_tool({"summary", m.dir}, out, err), 0) << err;
  EXPECT_NE(out.find("measured on the truth"), std::string::npos) << out;
  EXPECT_NE(out.find("bound_s"), std::string::npos) << out;
  ASSERT_EQ(run_tool({"info", "--schema", m.dir}, out, err), 0) << err;
  EXPECT_NE(out.find("meta scenario = default_mission"), std::string::npos) << out;
  EXPECT_NE(out.find("event t="), std::string::npos) << out;
  EXPECT_NE(out.find("    tau_x f32 N\n"), std::string::npos) << out;
  EXPECT_NE(out.find("drops 0 of "), std::string::npos) << out;
  EXPECT_NE(out.find("deadline misses 0"), std::string::npos) << out;
  EXPECT_NE(out.find(" 0 valid (no battery monitor, or no sample from it)\n"), std::string::npos) << out;

  // csv: selected fields; an unknown one is named with the ones there are.
  ASSERT_EQ(run_tool({"csv", m.dir, "--record", "state", "--fields", "t_s,z,mode"}, out, err), 0) << err;
  EXPECT_EQ(out.substr(0, out.find('\n')), "t_s,z,mode");
  EXPECT_NE(out.find(",armed\n"), std::string::npos);
  EXPECT_EQ(static_cast<uint64_t>(std::count(out.begin(), out.end(), '\n')), m.run.steps + 1);
  EXPECT_EQ(run_tool({"csv", m.dir, "--fields", "t_s,depth"}, out, err), 2);
  EXPECT_NE(err.find("--fields: \"depth\" is not a field of state (t_s, x, y"), std::string::npos) << err;
  EXPECT_EQ(run_tool({"csv", m.dir, "--record", "sonar"}, out, err), 2);
  EXPECT_NE(err.find("--record = \"sonar\": no such record type"), std::string::npos) << err;

  // plot: rov-sim's log.csv layout, row for row what rov-sim streamed (float precision aside).
  const std::string plot_dir = m.dir + "/plot";
  ASSERT_EQ(run_tool({"plot", m.dir, "--out", plot_dir, "--csv-only"}, out, err), 0) << err;
  std::ifstream csv(plot_dir + "/log.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header + "\n", kLogCsvHeader);
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, m.run.steps);
}

// The T200 vehicle with its pack: the battery record holds the loop's battery monitor (the Power Sense
// Module's samples at 10 Hz): valid, the pack's voltage under load, the charge drawn growing; rov-log info
// shows it.
TEST(FlightLog, BatteryRecordHoldsTheBatteryMonitorAtEachPowerSample) {
  const LoggedMission m("battery", 3.0, "host_sim/scenarios/scoreboard/step_t200.toml");
  ASSERT_EQ(m.run.status, "complete") << m.run.failure;
  const LogFile f = read_logs({m.dir});
  const int kb = f.kind_index("battery");
  ASSERT_GE(kb, 0);
  const LogRecordKind& k = f.kinds[static_cast<std::size_t>(kb)];
  const int t = k.field("t_s"), v = k.field("voltage_v"), a = k.field("current_a"),
            mah = k.field("consumed_mah"), pct = k.field("remaining_pct"), ok = k.field("valid");
  EXPECT_GE(f.count(kb), 29u);  // 10 Hz for 3 s
  EXPECT_LE(f.count(kb), 32u);
  double last_mah = 0.0, v_min = 1e9, v_max = 0.0;
  for (std::size_t i = 0; i < f.count(kb); ++i) {
    SCOPED_TRACE(f.get(kb, i, t));
    EXPECT_EQ(f.get(kb, i, ok), 1.0);
    v_min = std::min(v_min, f.get(kb, i, v));
    v_max = std::max(v_max, f.get(kb, i, v));
    if (f.get(kb, i, t) > 0.05) {  // at least the hotel load (1 A) once the plant has stepped
      EXPECT_GT(f.get(kb, i, a), 0.5);
    }
    EXPECT_GE(f.get(kb, i, mah), last_mah);
    last_mah = f.get(kb, i, mah);
    EXPECT_GT(f.get(kb, i, pct), 99.0);  // of 18 Ah
    EXPECT_LE(f.get(kb, i, pct), 100.0);
  }
  // The scenario's pack starts at 14.80 V open-circuit and sags under the move's thrust.
  EXPECT_LT(v_max, 14.85);
  EXPECT_GT(v_min, 13.0);
  EXPECT_LT(v_min, v_max - 0.05);
  EXPECT_GT(last_mah, 0.5);
  std::string out, err;
  ASSERT_EQ(run_tool({"info", m.dir}, out, err), 0) << err;
  EXPECT_NE(out.find("battery: " + std::to_string(f.count(kb)) + " records, " + std::to_string(f.count(kb)) +
                     " valid; "),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(" mAh drawn, "), std::string::npos) << out;
}

TEST(FlightLog, RovFwOnTheSimulatedBoardWritesAFlightLog) {
  const std::string dir = temp_dir("fw");
  const config::Scenario world =
      config::load_scenario(kRoot + "/host_sim/scenarios/vehicle/simboard_world.toml");
  const control::VehicleParams truth = config::load_vehicle(world.vehicle_file);
  vehicle::FwOptions o;
  o.hardware_file = kRoot + "/tests/sim/data/hardware_simboard.toml";
  o.vehicle_file = kRoot + "/firmware/config/bluerov2_heavy.toml";
  o.controller_file = kRoot + "/firmware/config/lqi_default.toml";
  o.rate_hz = 50.0;  // a loaded machine's stalls stay under the overrun watchdog's 5 periods
  o.duration_s = 4.0;
  o.log_dir = dir;
  o.command_port = free_udp_port();  // rov-fw flies for a topside: heartbeats, and an arm once calibrated
  const vehicle::BoardFactory sim = [&](const config::HardwareConfig& hw) -> std::unique_ptr<Board> {
    return SimBoard::from_hardware(hw, world, truth, /*realtime=*/true);
  };
  std::ostringstream out, err;
  int rc = -1;
  std::thread fw([&] { rc = vehicle::run_fw(o, sim, out, err); });
  {
    rov_test::UdpTopside top(o.command_port);
    const auto t0 = std::chrono::steady_clock::now();
    const auto since = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    bool armed_sent = false;
    while (since() < 4.5) {
      (void)top.send(R"({"type":"heartbeat"})");
      if (!armed_sent && since() > 2.8) armed_sent = top.send(R"({"type":"arm"})");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  fw.join();
  ASSERT_EQ(rc, 0) << out.str() << err.str();
  EXPECT_NE(out.str().find("flight log: " + dir + "/log-000001-000.rlog"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find(" 0 dropped"), std::string::npos) << out.str();
  const LogFile f = read_logs({dir});
  EXPECT_EQ(f.warning, "");
  EXPECT_EQ(f.meta_value("program"), "rov-fw");
  EXPECT_EQ(f.meta_value("estimator"), "sensors");
  const std::size_t steps = f.count(f.kind_index("state"));
  EXPECT_NEAR(static_cast<double>(steps), 200.0, 2.0);
  EXPECT_EQ(f.count(f.kind_index("truth")), 0u);  // a vehicle has no truth
  EXPECT_GT(f.count(f.kind_index("imu")), steps / 2);
  EXPECT_GT(f.count(f.kind_index("depth")), steps / 4);
  std::string info, e2;
  ASSERT_EQ(run_tool({"info", dir}, info, e2), 0) << e2;
  // Calibrated, armed (--arm), and disarmed by the end of --duration; the modes as they changed.
  EXPECT_NE(info.find(" surface_pressure_calibrated ("), std::string::npos) << info;
  EXPECT_NE(info.find(" armed ("), std::string::npos) << info;
  EXPECT_NE(info.find(" disarmed ("), std::string::npos) << info;
  EXPECT_NE(info.find(" disarmed supervisor disarmed flight mode guided\nmode t="), std::string::npos)
      << info;
  EXPECT_NE(info.find("armed supervisor armed flight mode guided"), std::string::npos) << info;
  std::string sum;
  ASSERT_EQ(run_tool({"summary", dir}, sum, e2), 0) << e2;
  EXPECT_NE(sum.find("measured on the estimate"), std::string::npos) << sum;

  // --log that is not a folder: exit 2 before anything opens.
  o.log_dir = dir + "/log-000001-000.rlog";
  o.command_port = -1;
  std::ostringstream out2, err2;
  EXPECT_EQ(vehicle::run_fw(o, sim, out2, err2), 2);
  EXPECT_NE(err2.str().find("rov-fw: --log = \"" + o.log_dir + "\": not a folder"), std::string::npos)
      << err2.str();
}

}  // namespace
}  // namespace firmware::flightlog
