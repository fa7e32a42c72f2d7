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

// On a T200 vehicle the capacity follows the supply voltage: the loop reports it (capacity_changed) and the
// next move is planned with the limits at that capacity; a move in flight keeps the limits it was planned
// with.
TEST(TrajectorySetpoints, LimitsFollowTheCapacityFromTheNextMove) {
  control::VehicleParams p = control::bluerov2_heavy_defaults();
  p.thruster_type = thrusters::ThrusterType::kT200;
  const control::Model model(p);
  control::Allocator at16(p), at12(p);
  at16.set_supply_voltage(16.0);
  at12.set_supply_voltage(12.0);
  const control::TrajectoryLimits l16 = control::limits_from_allocation(model, at16, 0.8, 0.15);
  const control::TrajectoryLimits l12 = control::limits_from_allocation(model, at12, 0.8, 0.15);
  ASSERT_LT(l12.max_acc(2), 0.9 * l16.max_acc(2));  // 3.71 against 5.25 kgf a thruster

  TimelineSetpoints timeline;
  control::Setpoint a, b;
  a.eta_d << 0.0, 0.0, 1.0, 0.0, 0.0, 0.0;
  b.eta_d << 0.0, 0.0, 2.0, 0.0, 0.0, 0.0;
  ASSERT_TRUE(timeline.add(0.0, a));
  ASSERT_TRUE(timeline.add(20.0, b));
  TrajectorySetpoints src(timeline, model, at16, 0.8, 0.15);
  EXPECT_DOUBLE_EQ(src.generator().limits().max_acc(2), l16.max_acc(2));
  control::VehicleState st;
  control::Setpoint out;
  ASSERT_TRUE(src.setpoint_at(0.0, st, out));
  ASSERT_TRUE(src.setpoint_at(0.5, st, out));
  ASSERT_FALSE(src.generator().done());
  alloc::reset();
  {
    alloc::CountingScope counting;
    src.capacity_changed(at12);  // mid-move: for the next move
  }
  EXPECT_EQ(alloc::count(), 0u);
  EXPECT_DOUBLE_EQ(src.generator().limits().max_acc(2), l16.max_acc(2));
  EXPECT_DOUBLE_EQ(src.next_limits().max_acc(2), l12.max_acc(2));
  for (int k = 51; k < 2000; ++k) ASSERT_TRUE(src.setpoint_at(0.01 * k, st, out));  // to 20 s: at rest
  ASSERT_TRUE(src.generator().done());
  ASSERT_TRUE(src.setpoint_at(20.0, st, out));  // the second move
  EXPECT_DOUBLE_EQ(src.generator().limits().max_acc(2), l12.max_acc(2));
  // At rest a new capacity applies at once; fixed limits (the other constructor) ignore it.
  for (int k = 2001; k < 4000; ++k) ASSERT_TRUE(src.setpoint_at(0.01 * k, st, out));
  src.capacity_changed(at16);
  EXPECT_DOUBLE_EQ(src.generator().limits().max_acc(2), l16.max_acc(2));
  TrajectorySetpoints fixed(timeline, l16);
  fixed.capacity_changed(at12);
  EXPECT_DOUBLE_EQ(fixed.generator().limits().max_acc(2), l16.max_acc(2));
}

config::Scenario parse_trajectory_scenario(const std::string& extra) {
  const std::string text = "[scenario]\nname = \"t\"\nvehicle = \"" + std::string(ROV_SOURCE_DIR) +
                           "/firmware/config/bluerov2_heavy.toml\"\n" + extra;
  return config::parse_scenario(config::TomlDoc::parse(text, "t.toml"));
}

TEST(TrajectorySetpoints, ScenarioKeys) {
  EXPECT_FALSE(parse_trajectory_scenario("").trajectory);
  const config::Scenario s =
      parse_trajectory_scenario("[setpoints]\ntrajectory = true\nmargin = 0.6\njerk_time_s = 0.2\n");
  EXPECT_TRUE(s.trajectory);
  EXPECT_DOUBLE_EQ(s.trajectory_margin, 0.6);
  EXPECT_DOUBLE_EQ(s.trajectory_jerk_time_s, 0.2);
  auto error_of = [&](const std::string& extra) {
    try {
      (void)parse_trajectory_scenario(extra);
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
