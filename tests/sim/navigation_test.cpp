// Navigation acceptance on the nonlinear plant (docs/navigation.md): the sensors-mode estimate against the
// plant's truth on a survey box with current, the default mission's hold, and sensors-mode settling against
// truth feedback.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/app/metrics.hpp"
#include "firmware/app/scoreboard.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::kRoot;

double xy_error(const LogRecord& r) {
  return std::hypot(r.eta(0) - r.eta_true(0), r.eta(1) - r.eta_true(1));
}

TEST(Navigation, SurveyBoxEstimateWithinPointThreePercentOfDistanceAndNoTurnAddsACentimetre) {
  const config::Scenario sc = config::load_scenario(kRoot + "/host_sim/scenarios/navigation/survey_box.toml");
  const SimRun run = run_scenario(sc, sc.controller_files.at(0), SimOptions{});
  ASSERT_EQ(run.status, "complete") << run.failure;
  ASSERT_FALSE(run.records.empty());
  double distance = 0.0, worst = 0.0;
  for (std::size_t i = 1; i < run.records.size(); ++i) {
    const auto& a = run.records[i - 1].eta_true;
    const auto& b = run.records[i].eta_true;
    distance += std::hypot(b(0) - a(0), b(1) - a(1));
    worst = std::max(worst, xy_error(run.records[i]));
  }
  const double final_err = xy_error(run.records.back());
  RecordProperty("distance_m", std::to_string(distance));
  RecordProperty("final_xy_error_m", std::to_string(final_err));
  RecordProperty("max_xy_error_m", std::to_string(worst));
  EXPECT_GT(distance, 11.0);  // the four 3 m sides
  EXPECT_LE(worst, 0.003 * distance) << "distance " << distance << " m";
  // Each side turns 90° while it translates: the error added over the side (its start to the next command).
  for (std::size_t m = 1; m < run.moves.size(); ++m) {
    const double t0 = run.moves[m].t_s;
    const double t1 = m + 1 < run.moves.size() ? run.moves[m + 1].t_s : run.records.back().t_s;
    double e0 = -1.0, e1 = 0.0;
    for (const LogRecord& r : run.records) {
      if (r.t_s >= t0 && e0 < 0.0) e0 = xy_error(r);
      if (r.t_s <= t1) e1 = xy_error(r);
    }
    RecordProperty("side_" + std::to_string(m) + "_added_m", std::to_string(e1 - e0));
    EXPECT_LT(e1 - e0, 0.01) << "side " << m << " from " << t0 << " s";
  }
  EXPECT_EQ(run.deadline_misses, 0u);
  EXPECT_EQ(run.heap_allocations_after_start, 0u);
}

TEST(Navigation, DefaultMissionHoldsWithinThreeCentimetresAndEveryAxisSettles) {
  const config::Scenario sc = config::load_scenario(kRoot + "/host_sim/scenarios/default_mission.toml");
  const SimRun run = run_scenario(sc, sc.controller_files.at(0), SimOptions{});
  ASSERT_EQ(run.status, "complete") << run.failure;
  const std::vector<MoveMetrics> m = move_metrics(run.records, run.moves);
  ASSERT_EQ(m.size(), run.moves.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    SCOPED_TRACE("move " + std::to_string(i));
    EXPECT_TRUE(m[i].settled_s.has_value());
    EXPECT_LE(m[i].hold_max_err_m, 0.03);
  }
  const LogRecord& end = run.records.back();
  EXPECT_LT(std::abs(end.eta_true(0) - sc.setpoints.back().sp.eta_d(0)), 0.03);
  EXPECT_LT(std::abs(end.eta_true(1) - sc.setpoints.back().sp.eta_d(1)), 0.03);
}

TEST(Navigation, SensorsModeSettlingOfTheTunedLqiWithinOnePointTwoOfTruthFeedback) {
  const scoreboard::Entry tuned{"LQI tuned + trajectory", kRoot + "/firmware/config/lqi_tuned.toml", true,
                                true};
  scoreboard::Case truth, sensors;
  for (auto& c : scoreboard::standard_cases(kRoot)) {
    if (c.name == "step") truth = c;
    if (c.name == "step_sensors") sensors = c;
  }
  ASSERT_FALSE(truth.name.empty());
  ASSERT_FALSE(sensors.name.empty());
  const scoreboard::Score t = scoreboard::run_one(tuned, truth);
  const scoreboard::Score s = scoreboard::run_one(tuned, sensors);
  ASSERT_TRUE(t.settling_s.has_value());
  ASSERT_TRUE(s.settling_s.has_value());
  RecordProperty("truth_settling_s", std::to_string(*t.settling_s));
  RecordProperty("sensors_settling_s", std::to_string(*s.settling_s));
  EXPECT_LE(*s.settling_s, 1.2 * *t.settling_s);
  EXPECT_LT(s.overshoot_pct, 2.0);
}

}  // namespace
}  // namespace firmware
