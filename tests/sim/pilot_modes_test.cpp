// Pilot modes closed loop (docs/pilot.md): a scripted ground station writes the pilot inbox each step (the
// same inbox the MAVLink thread fills), rov-sim's runner flies the plant in simulated time.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/scenario_config.hpp"

namespace firmware {
namespace {

using link::PilotInbox;
using link::PilotRequest;

config::Scenario pilot_scenario(const std::string& name, const std::string& body) {
  const std::string text = "[scenario]\nname = \"" + name + "\"\nvehicle = \"" + std::string(ROV_SOURCE_DIR) +
                           "/firmware/config/bluerov2_heavy.toml\"\ncontroller = \"" +
                           std::string(ROV_SOURCE_DIR) + "/firmware/config/lqi_default.toml\"\n" + body;
  const std::string path = (std::filesystem::temp_directory_path() / ("pilot_" + name + ".toml")).string();
  std::ofstream(path) << text;
  return config::load_scenario(path);
}

struct Script {
  double arm_at_s = 0.5;
  double mode_at_s = 0.2;
  int custom_mode = -1;  ///< -1: stay in the initial mode
  /// Stick z (MANUAL_CONTROL, 500 = centre) as a function of time; x the same.
  double z_from_s = 1e9, z_to_s = 1e9;
  int16_t z_value = 500;
  double x_from_s = 1e9, x_to_s = 1e9;
  int16_t x_value = 0;
  double target_at_s = 1e9;  ///< SET_POSITION_TARGET_LOCAL_NED (x, y, z, yaw)
  std::array<float, 4> target{};
};

SimOptions with_script(const Script& s) {
  SimOptions opt;
  auto state = std::make_shared<std::array<bool, 3>>();
  opt.pilot_script = [s, state](double t_s, int64_t t_ns, PilotInbox& in) {
    in.heartbeat_ns.store(t_ns, std::memory_order_relaxed);
    if (!(*state)[0] && s.custom_mode >= 0 && t_s >= s.mode_at_s) {
      (*state)[0] = true;
      PilotRequest r;
      r.kind = PilotRequest::Kind::kSetMode;
      r.command = 176;
      r.custom_mode = static_cast<uint32_t>(s.custom_mode);
      (void)in.requests.push(r);
    }
    if (!(*state)[1] && t_s >= s.arm_at_s) {
      (*state)[1] = true;
      PilotRequest r;
      r.kind = PilotRequest::Kind::kArm;
      r.command = 400;
      (void)in.requests.push(r);
    }
    if (!(*state)[2] && t_s >= s.target_at_s) {
      (*state)[2] = true;
      link::PositionTarget pt;
      pt.x_m = s.target[0];
      pt.y_m = s.target[1];
      pt.z_m = s.target[2];
      pt.yaw_rad = s.target[3];
      in.position_target.write(pt);
    }
    link::ManualInput mi;
    mi.z = (t_s >= s.z_from_s && t_s < s.z_to_s) ? s.z_value : 500;
    mi.x = (t_s >= s.x_from_s && t_s < s.x_to_s) ? s.x_value : 0;
    mi.t_ns = t_ns;
    in.manual.write(mi);
  };
  return opt;
}

bool printed(const SimRun& r, const std::string& text) {
  return std::find(r.pilot_messages.begin(), r.pilot_messages.end(), text) != r.pilot_messages.end();
}

double max_tilt_after(const SimRun& r, double t0) {
  double m = 0.0;
  for (const auto& rec : r.records)
    if (rec.t_s >= t0) m = std::max({m, std::abs(rec.eta_true(3)), std::abs(rec.eta_true(4))});
  return m;
}

// Making way against a 0.5 m/s current (full surge stick), drag and thrust act at different heights and tilt
// the vehicle; stabilize must keep roll and pitch level. Manual (no feedback) in the same run shows the
// moment is there.
TEST(PilotModes, StabilizeHoldsLevelAgainstACurrentInducedMoment) {
  const auto sc = pilot_scenario("stabilize",
                                 "duration_s = 30.0\nestimator = \"truth\"\n[initial]\neta = [0.0, 0.0, "
                                 "3.0, 0.0, 0.0, 0.0]\n[environment]\ncurrent_ned_mps = [0.4, 0.3, 0.0]\n");
  Script s;
  s.x_from_s = 1.0;  // full stick forward into the current
  s.x_to_s = 30.0;
  s.x_value = 1000;
  const SimRun stab = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  Script m = s;
  m.custom_mode = 19;  // manual
  const SimRun man = run_scenario(sc, sc.controller_files.at(0), with_script(m));
  ASSERT_TRUE(printed(stab, "ack 400 0")) << "armed";
  ASSERT_TRUE(printed(man, "ack 176 0")) << "manual accepted";
  EXPECT_EQ(stab.final_flight_mode, "stabilize");
  const double tilt_stab = max_tilt_after(stab, 5.0);
  const double tilt_man = max_tilt_after(man, 5.0);
  std::printf(
      "[ figure ] 0.5 m/s current, full surge stick: max |roll|,|pitch| after 5 s: stabilize %.4f rad, "
      "manual %.4f rad\n",
      tilt_stab, tilt_man);
  EXPECT_GT(tilt_man, 0.02) << "the current must produce a moment for this test to mean anything";
  EXPECT_LT(tilt_stab, 0.01);
  EXPECT_LT(tilt_stab, tilt_man / 3.0);
  // And stabilize moved forward with the stick (no position hold, a velocity demand).
  EXPECT_GT(stab.records.back().eta_true(0), 2.0);
}

TEST(PilotModes, DepthHoldDivesWithTheStickAndHoldsWithin5cmWhenCentred) {
  const auto sc = pilot_scenario("depth_hold",
                                 "duration_s = 30.0\nestimator = \"truth\"\n[initial]\neta = [0.0, 0.0, "
                                 "1.0, 0.0, 0.0, 0.0]\n[environment]\ncurrent_ned_mps = [0.2, 0.0, 0.0]\n");
  Script s;
  s.custom_mode = 2;  // depth_hold
  s.z_from_s = 2.0;
  s.z_to_s = 6.0;
  s.z_value = 100;  // below centre: descend
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  ASSERT_TRUE(printed(r, "ack 176 0"));
  ASSERT_TRUE(printed(r, "ack 400 0"));
  EXPECT_EQ(r.final_flight_mode, "depth_hold");
  double z_centre = 0.0;
  for (const auto& rec : r.records)
    if (rec.t_s <= 6.0) z_centre = rec.eta_true(2);  // where the stick centred
  double worst = 0.0;
  for (const auto& rec : r.records)
    if (rec.t_s >= 12.0) worst = std::max(worst, std::abs(rec.eta_true(2) - z_centre));
  std::printf(
      "[ figure ] depth_hold: z 1.00 m -> %.3f m at stick centre, max |z - z_centre| over 12-30 s %.4f m\n",
      z_centre, worst);
  EXPECT_GT(z_centre, 2.0) << "dove with the stick";
  EXPECT_LT(worst, 0.05);
}

TEST(PilotModes, PositionHoldIsRefusedWithoutADvl) {
  const auto sc =
      pilot_scenario("poshold_nodvl", "duration_s = 5.0\nestimator = \"sensors\"\n[sensors]\ndvl = false\n");
  Script s;
  s.custom_mode = 16;
  s.arm_at_s = 1e9;
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  EXPECT_TRUE(printed(r, "position_hold refused: no DVL"));
  EXPECT_TRUE(printed(r, "ack 176 2")) << "MAV_RESULT_DENIED";
  EXPECT_EQ(r.final_flight_mode, "stabilize");
}

TEST(PilotModes, PositionHoldHoldsWithin10cmWithADvlInACurrent) {
  const auto sc =
      pilot_scenario("poshold",
                     "duration_s = 40.0\nestimator = \"sensors\"\nseed = 11\n[initial]\neta = [0.0, "
                     "0.0, 2.0, 0.0, 0.0, 0.0]\n[environment]\ncurrent_ned_mps = [0.2, 0.1, 0.0]\n"
                     "current_start_s = 3.0\n");
  Script s;
  s.custom_mode = 16;
  s.mode_at_s = 2.6;  // after the 2 s calibration, when the estimate has a position
  s.arm_at_s = 2.7;
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  ASSERT_TRUE(printed(r, "ack 176 0")) << (r.pilot_messages.empty() ? "" : r.pilot_messages.front());
  ASSERT_TRUE(printed(r, "ack 400 0"));
  EXPECT_EQ(r.final_flight_mode, "position_hold");
  control::Vec3 p0 = control::Vec3::Zero();
  for (const auto& rec : r.records)
    if (rec.t_s <= 2.7) p0 = rec.eta_true.head<3>();
  double worst = 0.0;
  for (const auto& rec : r.records)
    if (rec.t_s >= 10.0) worst = std::max(worst, (rec.eta_true.head<3>() - p0).norm());
  std::printf(
      "[ figure ] position_hold (sensors, DVL, 0.22 m/s current): max |p - p_hold| over 10-40 s %.4f m\n",
      worst);
  EXPECT_LT(worst, 0.10);
}

// guided: a 2 m / 1 m / 90° step from SET_POSITION_TARGET_LOCAL_NED goes through the trajectory generator
// (limits from the allocation's capacity): reached, and the allocation never saturates on the way.
TEST(PilotModes, GuidedReachesAPositionTargetThroughTheTrajectoryWithoutSaturating) {
  const auto sc = pilot_scenario("guided",
                                 "duration_s = 40.0\nestimator = \"truth\"\n[initial]\neta = [0.0, 0.0, 1.0, "
                                 "0.0, 0.0, 0.0]\n");
  Script s;
  s.custom_mode = 4;
  s.target_at_s = 1.0;
  s.target = {2.0f, 1.0f, 2.0f, 1.5708f};
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  ASSERT_TRUE(printed(r, "ack 176 0"));
  ASSERT_TRUE(printed(r, "ack 400 0"));
  EXPECT_EQ(r.final_flight_mode, "guided");
  std::size_t saturated = 0;
  for (const auto& rec : r.records) saturated += rec.saturated ? 1 : 0;
  const LogRecord& end = r.records.back();
  const double pos_err = (end.eta_true.head<3>() - control::Vec3(2.0, 1.0, 2.0)).norm();
  std::printf(
      "[ figure ] guided 2 m/1 m/1 m/90 deg step: final position error %.4f m, yaw %.4f rad, saturated "
      "steps %zu of %zu\n",
      pos_err, end.eta_true(5), saturated, r.records.size());
  EXPECT_LT(pos_err, 0.05);
  EXPECT_NEAR(end.eta_true(5), 1.5708, 0.03);
  EXPECT_EQ(saturated, 0u);
  EXPECT_EQ(r.heap_allocations_after_start, 0u) << "pilot set-points and controller wrapper on the loop path";
}

// The pilot and the command channel drive one flight-mode machine (firmware/loop/flight_mode.hpp): the
// MAVLink pilot can also select the modes the command channel has, surface (ArduSub 9) and auto (3: the
// scenario's timeline), by their ArduSub numbers.
TEST(PilotModes, SurfaceFromSetModeClimbsToTheSurface) {
  const auto sc =
      pilot_scenario("surface",
                     "duration_s = 30.0\nestimator = \"truth\"\n[initial]\neta = [0.5, -0.5, 2.0, "
                     "0.0, 0.0, 0.3]\n");
  Script s;
  s.custom_mode = 9;
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  ASSERT_TRUE(printed(r, "ack 176 0"));
  ASSERT_TRUE(printed(r, "mode surface"));
  ASSERT_TRUE(printed(r, "ack 400 0"));
  EXPECT_EQ(r.final_flight_mode, "surface");
  const LogRecord& end = r.records.back();
  std::printf("[ figure ] surface from 2 m: z %.3f m after 30 s, x/y moved %.3f m, heading %.3f rad\n",
              end.eta_true(2), (end.eta_true.head<2>() - control::Vec2(0.5, -0.5)).norm(), end.eta_true(5));
  EXPECT_LT(end.eta_true(2), 0.1);
  EXPECT_LT((end.eta_true.head<2>() - control::Vec2(0.5, -0.5)).norm(), 0.1) << "x/y of the pose at entry";
  EXPECT_NEAR(end.eta_true(5), 0.3, 0.05) << "heading of the pose at entry";
}

TEST(PilotModes, AutoFromSetModeFliesTheScenarioTimeline) {
  const auto sc =
      pilot_scenario("auto",
                     "duration_s = 40.0\nestimator = \"truth\"\n[initial]\neta = [0.0, 0.0, 1.0, "
                     "0.0, 0.0, 0.0]\n[[setpoint]]\nt_s = 0.0\neta_d = [0.0, 0.0, 1.5, 0.0, 0.0, 0.0]\n"
                     "[[setpoint]]\nt_s = 10.0\neta_d = [1.0, 0.0, 1.5, 0.0, 0.0, 0.0]\n");
  Script s;
  s.custom_mode = 3;
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  ASSERT_TRUE(printed(r, "ack 176 0"));
  EXPECT_EQ(r.final_flight_mode, "auto");
  const LogRecord& end = r.records.back();
  const double err = (end.eta_true.head<3>() - control::Vec3(1.0, 0.0, 1.5)).norm();
  std::printf("[ figure ] auto (scenario timeline) from SET_MODE 3: final position error %.4f m\n", err);
  EXPECT_LT(err, 0.05);
}

TEST(PilotModes, AnUnknownModeNumberIsDeniedAndTheModeStays) {
  const auto sc = pilot_scenario("mode_unknown", "duration_s = 1.0\nestimator = \"truth\"\n");
  Script s;
  s.custom_mode = 7;  // ArduSub has no 7 (CIRCLE is a copter mode)
  s.arm_at_s = 1e9;
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  EXPECT_TRUE(printed(r, "mode 7 unknown"));
  EXPECT_TRUE(printed(r, "ack 176 2")) << "MAV_RESULT_DENIED";
  EXPECT_EQ(r.final_flight_mode, "stabilize");
}

// A guided target outside the vehicle's envelope (150 m, the Heavy's is 100 m) is refused with the reason,
// and the vehicle holds where it was.
TEST(PilotModes, AGuidedTargetOutsideTheEnvelopeIsRefusedWithTheReason) {
  const auto sc = pilot_scenario("guided_outside",
                                 "duration_s = 10.0\nestimator = \"truth\"\n[initial]\neta = [0.0, 0.0, 1.0, "
                                 "0.0, 0.0, 0.0]\n");
  Script s;
  s.custom_mode = 4;
  s.target_at_s = 1.0;
  s.target = {0.0f, 0.0f, 150.0f, 0.0f};
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  EXPECT_TRUE(printed(r, "target refused: below_max_depth 150 m beyond 100"))
      << (r.pilot_messages.empty() ? "" : r.pilot_messages.back());
  EXPECT_NEAR(r.records.back().eta_true(2), 1.0, 0.05);
}

TEST(PilotModes, ArmingIsRefusedWithAReasonWhileCalibrating) {
  const auto sc = pilot_scenario("arm_cal", "duration_s = 3.0\nestimator = \"sensors\"\n");
  Script s;
  s.arm_at_s = 0.5;  // calibration takes 2 s
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), with_script(s));
  EXPECT_TRUE(printed(r, "Arm refused: sensors calibrating"));
  EXPECT_TRUE(printed(r, "ack 400 1")) << "MAV_RESULT_TEMPORARILY_REJECTED: waiting fixes it";
  for (const auto& rec : r.records) EXPECT_EQ(rec.mode, static_cast<uint8_t>(Mode::kDisarmed));
}

}  // namespace
}  // namespace firmware
