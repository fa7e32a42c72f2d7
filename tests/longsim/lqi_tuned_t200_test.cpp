// The tuned LQI with trajectories on the T200 vehicle and its battery (docs/scoreboard.md, "T200 + battery"),
// on the scoreboard's own scenarios and scoring: the [1, 2, 1] move at 14.8 V against the time-optimal bound,
// and a 20-minute dive on a sagging pack during which the vehicle keeps holding and the trajectory's limits
// follow the capacity at the measured voltage.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "control/allocation/allocator.hpp"
#include "control/trajectory/trajectory.hpp"
#include "firmware/app/scoreboard.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware::scoreboard {
namespace {

using rov_test::kRoot;

Entry tuned_t200() {
  for (auto& e : standard_entries(kRoot))
    if (e.vehicle == "bluerov2_heavy_t200" && e.label == "LQI tuned + trajectory") return e;
  ADD_FAILURE() << "no T200 LQI entry on the board";
  return {};
}

Case named(const std::string& name) {
  for (auto& c : standard_cases(kRoot))
    if (c.name == name) return c;
  ADD_FAILURE() << "no scoreboard case " << name;
  return {};
}

std::string text_from(const std::string& file, const std::string& from) {
  std::ifstream f(file);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string t = ss.str();
  const auto at = t.find(from);
  return at == std::string::npos ? std::string() : t.substr(at);
}

// One tuning: the T200 controller file differs from lqi_tuned.toml only in its name and its gains file.
TEST(LqiTunedT200Sim, WeightsAreLqiTunedWeights) {
  const std::string t200 = text_from(kRoot + "/firmware/config/lqi_tuned_t200.toml", "\n[lqr]\n");
  ASSERT_FALSE(t200.empty());
  EXPECT_EQ(t200, text_from(kRoot + "/firmware/config/lqi_tuned.toml", "\n[lqr]\n"));
}

TEST(LqiTunedT200Sim, SettlesTheStepAtFourteenPointEightVoltsWithinTwoBounds) {
  const Case c = named("step_t200");
  EXPECT_EQ(c.vehicle, "bluerov2_heavy_t200");
  const Score s = run_one(tuned_t200(), c);
  ASSERT_TRUE(s.settling_s.has_value());
  EXPECT_GT(s.bound_s, 1.0);
  EXPECT_LE(*s.settling_s, 2.0 * s.bound_s) << "bound " << s.bound_s;
  EXPECT_LT(s.overshoot_pct, 2.0);
  EXPECT_LT(s.ss_err_m, 1e-3);
  EXPECT_LT(s.ss_err_rad, 1e-3);
  EXPECT_TRUE(s.armed_to_end);
  EXPECT_EQ(s.heap_allocations_after_start, 0u);
  // The pack: 14.80 V open-circuit at the start, sagging under the move's thrust.
  ASSERT_TRUE(s.has_pack);
  EXPECT_NEAR(s.pack_v_first, 14.8, 0.1);
  EXPECT_LT(s.pack_v_min, s.pack_v_first - 0.05);
  std::printf(
      "[ figure ] T200 step at 14.8 V: settle %.2f s, bound %.3f s (%.2fx), overshoot %.2f %%, ss %.2g m; "
      "pack %.2f V, lowest %.2f V, %.1f mAh\n",
      *s.settling_s, s.bound_s, *s.settling_s / s.bound_s, s.overshoot_pct, s.ss_err_m, s.pack_v_first,
      s.pack_v_min, s.pack_used_mah);
}

// 20 minutes of simulated time (the plant at 250 Hz): the vehicle holds 3 m in a 0.5 m/s current while the
// pack sags; the last move is planned at the sagged pack's capacity and still settles within two bounds, no
// overshoot.
TEST(LqiTunedT200Sim, TwentyMinuteDiveOnASaggingPackKeepsHoldingAndPlansAtTheMeasuredVoltage) {
  const Case c = named("dive_t200");
  ASSERT_EQ(c.scenario.setpoints.size(), 2u);
  SimRun run;
  const Score s = run_one(tuned_t200(), c, &run);
  ASSERT_EQ(run.status, "complete") << run.failure;
  EXPECT_TRUE(s.armed_to_end);
  EXPECT_EQ(s.heap_allocations_after_start, 0u);
  EXPECT_GE(run.records.back().t_s, 1199.0);
  // Holding 3 m from 10 s until the last move: every record within 2 cm (position) of the set-point.
  const control::Vec6 hold = c.scenario.setpoints[0].sp.eta_d;
  const double last_move_s = c.scenario.setpoints[1].t_s;
  double worst_m = 0.0, worst_rad = 0.0;
  for (const LogRecord& r : run.records) {
    if (r.t_s < 10.0 || r.t_s >= last_move_s) continue;
    for (int d = 0; d < 3; ++d) worst_m = std::max(worst_m, std::abs(r.eta_true(d) - hold(d)));
    for (int d = 3; d < 6; ++d)
      worst_rad = std::max(worst_rad, std::abs(control::wrap_angle(r.eta_true(d) - hold(d))));
  }
  EXPECT_LT(worst_m, 0.02);
  EXPECT_LT(worst_rad, 0.02);
  // The last move, planned on the sagged pack, settles.
  ASSERT_TRUE(s.settling_s.has_value());
  EXPECT_LE(*s.settling_s, 2.0 * s.bound_s) << "bound " << s.bound_s;
  EXPECT_LT(s.overshoot_pct, 2.0);
  EXPECT_LT(s.ss_err_m, 1e-3);
  // The pack sagged, and each move was planned with the capacity at the voltage measured then: the
  // allocator's limits at the pack's voltage at that time (within the loop's 0.2 % reporting step and the
  // monitor's noise).
  ASSERT_TRUE(s.has_pack);
  EXPECT_LT(s.pack_v_last, s.pack_v_first - 0.3);
  ASSERT_EQ(run.planned_moves.size(), 2u);
  const control::VehicleParams v = config::load_vehicle(c.scenario.vehicle_file);
  const control::Model model(v);
  const auto planned_at = [&](double volts) {
    control::Allocator a(v);
    a.set_supply_voltage(volts);
    return control::limits_from_allocation(model, a, c.scenario.trajectory_margin,
                                           c.scenario.trajectory_jerk_time_s);
  };
  const control::TrajectoryLimits& first = run.planned_moves.front().limits;
  const control::TrajectoryLimits& last = run.planned_moves.back().limits;
  EXPECT_LT(last.max_acc(2), first.max_acc(2) * 0.99);  // less capacity: a gentler move
  EXPECT_NEAR(last.max_acc(2), planned_at(s.pack_v_last).max_acc(2), 0.01 * first.max_acc(2));
  std::printf(
      "[ figure ] T200 20-minute dive: pack %.2f V -> %.2f V (lowest %.2f V), %.0f mAh; hold worst %.4f m "
      "%.4f rad; heave a_max first move %.4f, last move %.4f m/s^2 (at %.2f V: %.4f); last move settle "
      "%.2f s (bound %.3f s), overshoot %.2f %%\n",
      s.pack_v_first, s.pack_v_last, s.pack_v_min, s.pack_used_mah, worst_m, worst_rad, first.max_acc(2),
      last.max_acc(2), s.pack_v_last, planned_at(s.pack_v_last).max_acc(2), *s.settling_s, s.bound_s,
      s.overshoot_pct);
}

}  // namespace
}  // namespace firmware::scoreboard
