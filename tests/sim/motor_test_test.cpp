// MAV_CMD_DO_MOTOR_TEST (docs/pilot.md, "Motor test"): one thruster at a time while disarmed, for a bench
// check of directions. A scripted ground station sends the requests through the pilot inbox (as the MAVLink
// thread does); the plant shows which way the thruster pushed, and the log which wire command it got.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/link/pilot.hpp"

namespace firmware {
namespace {

using link::PilotInbox;
using link::PilotRequest;

config::Scenario motor_scenario() {
  const std::string text = std::string("[scenario]\nname = \"motor_test\"\nvehicle = \"") + ROV_SOURCE_DIR +
                           "/firmware/config/bluerov2_heavy.toml\"\ncontroller = \"" + ROV_SOURCE_DIR +
                           "/firmware/config/lqi_default.toml\"\nduration_s = 6.0\nestimator = \"truth\"\n"
                           "[initial]\neta = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]\n";
  const std::string path = (std::filesystem::temp_directory_path() / "motor_test.toml").string();
  std::ofstream(path) << text;
  return config::load_scenario(path);
}

struct Request {
  double at_s;
  PilotRequest r;
};
PilotRequest motor_test(int thruster, float u, float s) {
  PilotRequest r;
  r.kind = PilotRequest::Kind::kMotorTest;
  r.command = 209;
  r.thruster = static_cast<uint8_t>(thruster);
  r.test_u = u;
  r.test_s = s;
  return r;
}
PilotRequest plain(PilotRequest::Kind k) {
  PilotRequest r;
  r.kind = k;
  r.command = 400;
  return r;
}

SimRun fly(const std::vector<Request>& requests, const std::string& params_file = "") {
  SimOptions opt;
  opt.params_file = params_file;
  auto next = std::make_shared<std::size_t>(0);
  opt.pilot_script = [requests, next](double t_s, int64_t t_ns, PilotInbox& in) {
    in.heartbeat_ns.store(t_ns, std::memory_order_relaxed);
    while (*next < requests.size() && t_s >= requests[*next].at_s)
      (void)in.requests.push(requests[(*next)++].r);
  };
  const config::Scenario sc = motor_scenario();
  return run_scenario(sc, sc.controller_files.at(0), opt);
}

/// z at time t (the truth of the record nearest to it).
double z_at(const SimRun& r, double t) {
  for (const auto& rec : r.records)
    if (rec.t_s >= t) return rec.eta_true(2);
  return r.records.back().eta_true(2);
}

bool printed_by(const SimRun& r, const std::string& text) {
  for (const auto& m : r.pilot_messages)
    if (m == text) return true;
  return false;
}

// Thruster 5 (index 4) pushes along −z (up) for a positive command: 30 % for 2 s lifts the vehicle; only that
// thruster is driven, and only for the test's time; the vehicle stays disarmed.
TEST(MotorTest, OneThrusterDrivesWhileDisarmedForTheTestsTimeOnly) {
  const SimRun r = fly({{1.0, motor_test(4, 0.3f, 2.0f)}});
  ASSERT_TRUE(printed_by(r, "ack 209 0")) << "accepted";
  double first = -1, last = -1;
  for (const auto& rec : r.records) {
    for (int i = 0; i < 8; ++i)
      if (i != 4) {
        EXPECT_EQ(rec.u(i), 0.0) << "thruster " << i << " at " << rec.t_s;
      }
    if (rec.u(4) != 0.0) {
      EXPECT_NEAR(rec.u(4), 0.3, 1e-6);  // a float on the wire
      if (first < 0) first = rec.t_s;
      last = rec.t_s;
    }
    EXPECT_NE(rec.mode, static_cast<uint8_t>(Mode::kArmed));
  }
  const double rise_m = z_at(r, 1.0) - z_at(r, 3.0);
  std::printf("[ figure ] motor test thruster 5 at 30%%: driven %.2f-%.2f s, rose %.3f m\n", first, last,
              rise_m);
  EXPECT_NEAR(first, 1.0, 0.03);
  EXPECT_NEAR(last - first, 2.0, 0.03);
  EXPECT_GT(rise_m, 0.05) << "a vertical thruster pushing up";
  bool started = false, ended = false;
  for (const auto& e : r.events) {
    started = started || (e.code == EventCode::kMotorTest && e.detail == 4);
    ended = ended || (e.code == EventCode::kMotorTestEnd && e.detail == 4 && e.value == 0.0);
  }
  EXPECT_TRUE(started);
  EXPECT_TRUE(ended) << "time up";
}

// The bench check finds a wrong direction: with MOT_5_DIRECTION = -1 on a thruster that is not reversed, the
// same test sends −30 % on the wire and the vehicle sinks instead.
TEST(MotorTest, ADirectionParameterFlipsTheWireCommandAndTheTestShowsIt) {
  const auto params = std::filesystem::temp_directory_path() / "motor_test_params.parm";
  std::ofstream(params) << "MOT_5_DIRECTION -1\n";
  const SimRun r = fly({{1.0, motor_test(4, 0.3f, 2.0f)}}, params.string());
  double wire = 0;
  for (const auto& rec : r.records)
    if (rec.u(4) != 0.0) wire = rec.u(4);
  EXPECT_NEAR(wire, -0.3, 1e-6);
  EXPECT_LT(z_at(r, 1.0) - z_at(r, 3.0), -0.05) << "pushes down now";
  std::filesystem::remove(params);
}

// Refused: above 50 %, longer than 10 s, an unknown thruster, while armed. An arm request ends a running
// test.
TEST(MotorTest, RefusalsAndAnArmRequestEndsATest) {
  const SimRun r = fly({{0.2, motor_test(0, 0.8f, 1.0f)},
                        {0.3, motor_test(0, 0.2f, 11.0f)},
                        {0.4, motor_test(8, 0.2f, 1.0f)},
                        {1.0, motor_test(2, 0.2f, 5.0f)},
                        {2.0, plain(PilotRequest::Kind::kArm)},
                        {3.0, motor_test(2, 0.2f, 1.0f)}});
  EXPECT_TRUE(printed_by(r, "motor test refused: command above 50%"));
  EXPECT_TRUE(printed_by(r, "motor test refused: time not in (0, 10] s"));
  EXPECT_TRUE(printed_by(r, "motor test refused: no such thruster"));
  EXPECT_TRUE(printed_by(r, "motor test refused: armed or in failsafe")) << "the test at 3 s, armed by then";
  int denied = 0;
  for (const auto& m : r.pilot_messages) denied += m == "ack 209 2";
  EXPECT_EQ(denied, 4);
  bool cancelled = false;
  for (const auto& e : r.events)
    cancelled = cancelled || (e.code == EventCode::kMotorTestEnd && e.detail == 2 && e.value == 1.0);
  EXPECT_TRUE(cancelled) << "the arm request at 2 s ended the 5 s test";
  for (const auto& m : r.pilot_messages) std::printf("  %s\n", m.c_str());
}

}  // namespace
}  // namespace firmware
