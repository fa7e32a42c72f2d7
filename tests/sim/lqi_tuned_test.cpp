// Acceptance of the tuned LQI with trajectories, on the scoreboard's own scenarios and scoring:
// settling against the time-optimal bound, overshoot, holding against current, model mismatch, a failed
// thruster.
#include <gtest/gtest.h>

#include "firmware/app/scoreboard.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware::scoreboard {
namespace {

using rov_test::kRoot;

Entry tuned() {
  return {"LQI tuned + trajectory", kRoot + "/firmware/config/lqi_tuned.toml", true, true};
}

Case named(const std::string& name) {
  for (auto& c : standard_cases(kRoot))
    if (c.name == name) return c;
  ADD_FAILURE() << "no scoreboard case " << name;
  return {};
}

TEST(LqiTunedSim, SettlesTheStepWithinThreeBoundsWithoutOvershoot) {
  const Score s = run_one(tuned(), named("step"));
  ASSERT_TRUE(s.settling_s.has_value());
  EXPECT_GT(s.bound_s, 1.0);
  EXPECT_LE(*s.settling_s, 3.0 * s.bound_s) << "bound " << s.bound_s;
  EXPECT_LT(s.overshoot_pct, 2.0);
  EXPECT_LT(s.ss_err_m, 1e-3);
  EXPECT_EQ(s.heap_allocations_after_start, 0u);  // trajectory, feed-forward and LQI in the loop
}

TEST(LqiTunedSim, HoldsWithinTwoCentimetresAgainstTheCurrent) {
  const Score s = run_one(tuned(), named("current"));
  EXPECT_LT(s.hold_max_err_m, 0.02);
  EXPECT_LT(s.ss_err_m, 1e-3);
}

TEST(LqiTunedSim, ToleratesTwentyPercentMassAndDampingMismatch) {
  for (const char* name : {"mismatch_heavy", "mismatch_light"}) {
    const Score s = run_one(tuned(), named(name));
    ASSERT_TRUE(s.settling_s.has_value()) << name;
    EXPECT_LE(*s.settling_s, 3.0 * s.bound_s) << name;
    EXPECT_LT(s.overshoot_pct / 100.0 * 2.0, 0.10) << name;  // beyond the 2 m sway target by less than 10 cm
    EXPECT_LT(s.hold_max_err_m, 0.10) << name;
  }
}

TEST(LqiTunedSim, LosesThrusterThreeAtFiveSecondsAndStaysWithinTenCentimetres) {
  const Score s = run_one(tuned(), named("thruster_fail"));
  ASSERT_TRUE(s.settling_s.has_value());
  EXPECT_LE(*s.settling_s, 3.0 * s.bound_s);
  EXPECT_LT(s.hold_max_err_m, 0.10);  // from the failure on
  EXPECT_TRUE(s.armed_to_end);
}

}  // namespace
}  // namespace firmware::scoreboard
