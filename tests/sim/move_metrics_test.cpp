// Per-move metrics of a mission (firmware/app/metrics.hpp, the `moves` table of rov-sim's summary): settling
// of every axis against the commanded set-point, from the command or from arming, the hold error of each
// move's last seconds, and the moves rov-sim takes from a scenario with their time-optimal bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"
#include "control/trajectory/time_bound.hpp"
#include "firmware/app/metrics.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::kRoot;

// 20 s at 100 Hz, armed from 1 s. z ramps 0 -> 2 m over 1..3 s; x ramps 0 -> 1 m over 10..12 s and then stays
// 5 cm beyond the target (outside its 2 cm band: never settles).
std::vector<LogRecord> synthetic_run() {
  std::vector<LogRecord> rec;
  for (int k = 0; k <= 2000; ++k) {
    LogRecord r;
    r.t_s = 0.01 * k;
    r.mode = r.t_s >= 1.0 ? 1 : 0;
    r.eta_true.setZero();
    r.eta_true(2) = std::clamp(r.t_s - 1.0, 0.0, 2.0);
    if (r.t_s >= 10.0) r.eta_true(0) = std::min(0.5 * (r.t_s - 10.0), 1.0) + (r.t_s >= 12.0 ? 0.05 : 0.0);
    rec.push_back(r);
  }
  return rec;
}

std::vector<Move> synthetic_moves() {
  Move dive, surge;
  dive.t_s = 0.0;
  dive.to << 0, 0, 2, 0, 0, 0;
  dive.bound_s = 1.5;
  surge.t_s = 10.0;
  surge.from = dive.to;
  surge.to << 1, 0, 2, 0, 0, 0;
  surge.bound_s = 2.0;
  return {dive, surge};
}

TEST(MoveMetrics, EveryAxisSettlesFromArmingAndTheHoldIsTheLastSeconds) {
  const std::vector<MoveMetrics> m = move_metrics(synthetic_run(), synthetic_moves());
  ASSERT_EQ(m.size(), 2u);
  // Move 1: commanded at 0 s, armed at 1 s; z inside max(2 % of 2 m, 1 cm) = 4 cm from z = 1.96 m (t = 2.96
  // s).
  EXPECT_DOUBLE_EQ(m[0].start_s, 1.0);
  EXPECT_DOUBLE_EQ(m[0].end_s, 10.0);
  ASSERT_TRUE(m[0].settling_s[2].has_value());
  EXPECT_NEAR(*m[0].settling_s[2], 1.96, 0.011);
  for (int d : {0, 1, 3, 4, 5}) {
    ASSERT_TRUE(m[0].settling_s[static_cast<std::size_t>(d)].has_value()) << d;
    EXPECT_EQ(*m[0].settling_s[static_cast<std::size_t>(d)], 0.0) << d;  // never left its band
  }
  ASSERT_TRUE(m[0].settled_s.has_value());
  EXPECT_NEAR(*m[0].settled_s, 1.96, 0.011);
  EXPECT_NEAR(m[0].overshoot_pct, 0.0, 1e-9);
  EXPECT_NEAR(m[0].hold_max_err_m, 0.0, 1e-12);  // 5..10 s: at the target
  // Move 2: x ends 5 cm beyond a 1 m step (band 2 cm): never settled, 5 % overshoot, 5 cm hold error.
  EXPECT_FALSE(m[1].settling_s[0].has_value());
  EXPECT_FALSE(m[1].settled_s.has_value());
  ASSERT_TRUE(m[1].settling_s[2].has_value());
  EXPECT_EQ(*m[1].settling_s[2], 0.0);  // z held: the previous move's target is this one's too
  EXPECT_NEAR(m[1].overshoot_pct, 5.0, 1e-6);
  EXPECT_NEAR(m[1].hold_max_err_m, 0.05, 1e-9);
  EXPECT_NEAR(m[1].hold_max_err_rad, 0.0, 1e-12);
}

TEST(MoveMetrics, AMoveAfterTheEndOfTheRunHasNoRecords) {
  std::vector<Move> moves = synthetic_moves();
  moves[1].t_s = 30.0;  // after the 20 s of records
  const std::vector<MoveMetrics> m = move_metrics(synthetic_run(), moves);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_FALSE(m[1].settled_s.has_value());
  EXPECT_EQ(m[1].hold_max_err_m, 0.0);
}

TEST(MoveMetrics, RovSimTakesTheScenarioSetpointsAsMovesWithTheirBounds) {
  const config::Scenario sc = config::load_scenario(kRoot + "/host_sim/scenarios/default_mission.toml");
  SimOptions opt;
  opt.duration_s = 3.0;
  const SimRun run = run_scenario(sc, sc.controller_files.front(), opt);
  ASSERT_EQ(run.moves.size(), sc.setpoints.size());
  const control::VehicleParams v = config::load_vehicle(sc.vehicle_file);
  const control::Model model(v);
  const control::Allocator alloc(v);
  control::Vec6 from = sc.eta0;
  for (std::size_t i = 0; i < run.moves.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(run.moves[i].t_s, sc.setpoints[i].t_s);
    EXPECT_EQ(run.moves[i].from, from);
    EXPECT_EQ(run.moves[i].to, sc.setpoints[i].sp.eta_d);
    EXPECT_GT(run.moves[i].bound_s, 0.0);
    EXPECT_EQ(run.moves[i].bound_s, control::move_bound(model, alloc, from, run.moves[i].to).bound_s);
    from = run.moves[i].to;
  }
  // The printed summary shows each move's bound beside its settling and hold error.
  const std::string table = summary_table(run);
  EXPECT_NE(table.find("bound_s"), std::string::npos) << table;
  EXPECT_NE(table.find("hold_m/rad"), std::string::npos) << table;
  EXPECT_NE(summary_json(run).find("\"moves\":[{\"t_s\":"), std::string::npos);
}

}  // namespace
}  // namespace firmware
