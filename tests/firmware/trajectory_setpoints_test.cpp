// The trajectory set-point source: steps of the inner source become smooth trajectories, allocation-free; the
// scenario keys that enable it are strict.
#include "firmware/loop/trajectory_setpoints.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "control/allocation/allocator.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "tests/support/alloc_counter.hpp"

namespace firmware {
namespace {

control::TrajectoryLimits vehicle_limits() {
  const control::VehicleParams p = control::bluerov2_heavy_defaults();
  return control::limits_from_allocation(control::Model(p), control::Allocator(p), 0.8, 0.15);
}

TEST(TrajectorySetpoints, StepsBecomeSmoothTrajectoriesWithoutAllocating) {
  TimelineSetpoints timeline;
  control::Setpoint a, b;
  a.eta_d << 1.0, 2.0, 1.0, 0.0, 0.0, 0.0;
  b.eta_d << 0.0, 2.0, 1.5, 0.0, 0.0, 1.0;
  ASSERT_TRUE(timeline.add(0.0, a));
  ASSERT_TRUE(timeline.add(2.0, b));  // mid-move: replans
  auto src = std::make_unique<TrajectorySetpoints>(timeline, vehicle_limits());
  control::VehicleState st;
  control::Setpoint out, prev;
  alloc::reset();
  double max_jump = 0.0;
  {
    alloc::CountingScope counting;
    for (int k = 0; k <= 1500; ++k) {
      ASSERT_TRUE(src->setpoint_at(0.01 * k, st, out));
      if (k == 0) {
        EXPECT_LT(out.eta_d.norm(), 1e-12);  // starts where the vehicle is, not at the target
      } else {
        max_jump = std::max(max_jump, (out.eta_d - prev.eta_d).cwiseAbs().maxCoeff());
      }
      prev = out;
    }
  }
  EXPECT_EQ(alloc::count(), 0u);
  const control::TrajectoryLimits l = vehicle_limits();
  EXPECT_LE(max_jump, l.max_vel.maxCoeff() * 0.01 + 1e-12);
  EXPECT_TRUE(src->generator().done());
  EXPECT_LT((out.eta_d - b.eta_d).norm(), 1e-9);
  EXPECT_LT(out.nu_d.norm(), 1e-9);
}

TEST(TrajectorySetpoints, NoInnerSetpointMeansNone) {
  TimelineSetpoints timeline;
  control::Setpoint a;
  a.eta_d(2) = 1.0;
  ASSERT_TRUE(timeline.add(1.0, a));
  TrajectorySetpoints src(timeline, vehicle_limits());
  control::VehicleState st;
  st.eta(2) = 0.4;
  control::Setpoint out;
  EXPECT_FALSE(src.setpoint_at(0.5, st, out));
  ASSERT_TRUE(src.setpoint_at(1.0, st, out));
  EXPECT_DOUBLE_EQ(out.eta_d(2), 0.4);  // begins at the state when the first set-point appears
}

config::Scenario parse(const std::string& extra) {
  const std::string text = "[scenario]\nname = \"t\"\nvehicle = \"" + std::string(ROV_SOURCE_DIR) +
                           "/firmware/config/bluerov2_heavy.toml\"\n" + extra;
  return config::parse_scenario(config::TomlDoc::parse(text, "t.toml"));
}

TEST(TrajectorySetpoints, ScenarioKeys) {
  EXPECT_FALSE(parse("").trajectory);
  const config::Scenario s = parse("[setpoints]\ntrajectory = true\nmargin = 0.6\njerk_time_s = 0.2\n");
  EXPECT_TRUE(s.trajectory);
  EXPECT_DOUBLE_EQ(s.trajectory_margin, 0.6);
  EXPECT_DOUBLE_EQ(s.trajectory_jerk_time_s, 0.2);
  auto error_of = [&](const std::string& extra) {
    try {
      (void)parse(extra);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("[setpoints]\nmargin = 1.5\n").find("setpoints.margin"), std::string::npos);
  EXPECT_NE(error_of("[setpoints]\njerk_time_s = 0\n").find("setpoints.jerk_time_s"), std::string::npos);
  EXPECT_NE(error_of("[setpoints]\ntrajectroy = true\n").find("trajectroy"), std::string::npos);
}

}  // namespace
}  // namespace firmware
