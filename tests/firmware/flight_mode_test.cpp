// The flight-mode machine (firmware/loop/flight_mode.hpp): the table, the transition function for every mode
// under every combination of what the vehicle has, and the set-point each mode gives.
#include "firmware/loop/flight_mode.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace firmware {
namespace {

TEST(FlightMode, TheTableHasEveryModeOnceWithUniqueNamesAndArduSubNumbers) {
  std::set<std::string> names;
  std::set<uint32_t> numbers;
  for (std::size_t i = 0; i < kFlightModes.size(); ++i) {
    const FlightModeInfo& m = kFlightModes[i];
    EXPECT_EQ(static_cast<std::size_t>(m.mode), i) << "rows in enumerator order";
    EXPECT_TRUE(names.insert(m.name).second) << m.name;
    EXPECT_TRUE(numbers.insert(m.custom_mode).second) << m.name;
    FlightMode back{};
    ASSERT_TRUE(flight_mode_from_name(m.name, back));
    EXPECT_EQ(back, m.mode);
    ASSERT_TRUE(flight_mode_from_custom(m.custom_mode, back));
    EXPECT_EQ(back, m.mode);
  }
  // ArduSub's numbers (ArduSub/mode.h: STABILIZE 0, ALT_HOLD 2, AUTO 3, GUIDED 4, SURFACE 9, POSHOLD 16,
  // MANUAL 19).
  EXPECT_EQ(custom_mode(FlightMode::kStabilize), 0u);
  EXPECT_EQ(custom_mode(FlightMode::kDepthHold), 2u);
  EXPECT_EQ(custom_mode(FlightMode::kAuto), 3u);
  EXPECT_EQ(custom_mode(FlightMode::kGuided), 4u);
  EXPECT_EQ(custom_mode(FlightMode::kSurface), 9u);
  EXPECT_EQ(custom_mode(FlightMode::kPositionHold), 16u);
  EXPECT_EQ(custom_mode(FlightMode::kManual), 19u);
  FlightMode m{};
  EXPECT_FALSE(flight_mode_from_name("hold", m));
  EXPECT_FALSE(flight_mode_from_name("", m));
  EXPECT_FALSE(flight_mode_from_custom(7, m));
}

// Every mode × sticks × DVL × mission × position valid: refused exactly when one of its needs is missing,
// with the reason of the first missing need.
TEST(FlightMode, TheTransitionFunctionRefusesExactlyWhenANeedIsMissing) {
  int cases = 0;
  for (const FlightModeInfo& m : kFlightModes) {
    for (int bits = 0; bits < 16; ++bits) {
      ModeRules r;
      r.sticks = (bits & 1) != 0;
      r.dvl_present = (bits & 2) != 0;
      r.mission = (bits & 4) != 0;
      const bool xy = (bits & 8) != 0;
      const char* expected = nullptr;
      if ((m.needs & kNeedsSticks) != 0 && !r.sticks)
        expected = "needs a pilot's sticks (MAVLink)";
      else if ((m.needs & kNeedsPosition) != 0 && !r.dvl_present)
        expected = "no DVL";
      else if ((m.needs & kNeedsPosition) != 0 && !xy)
        expected = "no position (DVL not tracking)";
      else if ((m.needs & kNeedsMission) != 0 && !r.mission)
        expected = "no mission";
      const char* got = mode_refusal(m.mode, r, xy);
      if (expected == nullptr) {
        EXPECT_EQ(got, nullptr) << m.name << " bits " << bits << ": " << got;
      } else {
        ASSERT_NE(got, nullptr) << m.name << " bits " << bits;
        EXPECT_EQ(std::string(got), expected) << m.name << " bits " << bits;
      }

      // The machine applies it: from every other mode, entered or not; refusals leave the mode.
      for (const FlightModeInfo& from : kFlightModes) {
        if (from.mode == m.mode) continue;
        FlightModes machine(r, from.mode);
        const char* why = machine.request(m.mode, xy);
        EXPECT_EQ(why == nullptr, expected == nullptr);
        EXPECT_EQ(machine.mode(), expected == nullptr ? m.mode : from.mode);
        EXPECT_EQ(machine.entries(), expected == nullptr ? 2u : 1u);
        EXPECT_EQ(machine.refusals(), expected == nullptr ? 0u : 1u);
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 7 * 16 * 6);
}

TEST(FlightMode, RequestingTheCurrentModeIsAcceptedAndIsNoNewEntry) {
  FlightModes machine(ModeRules{}, FlightMode::kGuided);
  EXPECT_EQ(machine.request(FlightMode::kGuided, false), nullptr);
  EXPECT_EQ(machine.entries(), 1u);
  EXPECT_EQ(machine.request(FlightMode::kSurface, false), nullptr);
  EXPECT_EQ(machine.entries(), 2u);
  EXPECT_EQ(machine.request(FlightMode::kGuided, false), nullptr);
  EXPECT_EQ(machine.entries(), 3u);
}

/// A source with a fixed answer that counts its calls.
class Fixed final : public SetpointSource {
 public:
  explicit Fixed(double z, bool have = true) : z_(z), have_(have) {}
  bool setpoint_at(double, const control::VehicleState&, control::Setpoint& out) noexcept override {
    ++calls;
    if (!have_) return false;
    out = control::Setpoint{};
    out.eta_d(2) = z_;
    return true;
  }
  int calls = 0;

 private:
  double z_;
  bool have_;
};

control::VehicleState pose_at(double x, double z, double roll, double yaw) {
  control::VehicleState s;
  s.eta << x, 0.0, z, roll, 0.0, yaw;
  return s;
}

TEST(FlightMode, EachModeTakesItsSetpointFromItsSource) {
  ModeRules r;
  r.sticks = true;
  r.dvl_present = true;
  r.mission = true;
  FlightModes machine(r, FlightMode::kStabilize);
  Fixed pilot(1.0), guided(2.0), mission(3.0);
  ModeSetpoints sp(machine, {&pilot, &guided, &mission});
  control::Setpoint out;
  const auto z_in = [&](FlightMode m) {
    EXPECT_EQ(machine.request(m, true), nullptr) << flight_mode_name(m);
    EXPECT_TRUE(sp.setpoint_at(0.0, pose_at(5.0, 4.0, 0.2, 0.7), out));
    return out.eta_d(2);
  };
  EXPECT_EQ(z_in(FlightMode::kManual), 1.0);
  EXPECT_EQ(z_in(FlightMode::kStabilize), 1.0);
  EXPECT_EQ(z_in(FlightMode::kDepthHold), 1.0);
  EXPECT_EQ(z_in(FlightMode::kPositionHold), 1.0);
  EXPECT_EQ(z_in(FlightMode::kGuided), 2.0);
  EXPECT_EQ(z_in(FlightMode::kAuto), 3.0);
  EXPECT_EQ(z_in(FlightMode::kSurface), 0.0);
  EXPECT_EQ(out.eta_d(0), 5.0) << "x of the pose at entry";
  EXPECT_EQ(out.eta_d(3), 0.0) << "level";
  EXPECT_EQ(out.eta_d(5), 0.7) << "heading of the pose at entry";
  EXPECT_EQ(pilot.calls, 4);
  EXPECT_EQ(guided.calls, 1);
  EXPECT_EQ(mission.calls, 1);
}

TEST(FlightMode, WithoutASetpointTheModeHoldsThePoseAtEntryOrAtArming) {
  FlightModes machine(ModeRules{}, FlightMode::kGuided);
  Fixed none(0.0, /*have=*/false);
  ModeSetpoints sp(machine, {nullptr, &none, nullptr});
  control::Setpoint out;
  // Disarmed: the held pose follows the estimate.
  sp.follow_pose(true);
  ASSERT_TRUE(sp.setpoint_at(0.0, pose_at(0.0, 0.0, 0.0, 0.0), out));
  ASSERT_TRUE(sp.setpoint_at(0.1, pose_at(1.0, 2.0, 0.1, 0.5), out));
  EXPECT_EQ(out.eta_d(2), 2.0);
  // Armed: the pose at arming is held while the vehicle moves.
  sp.follow_pose(false);
  ASSERT_TRUE(sp.setpoint_at(0.2, pose_at(1.5, 2.5, 0.0, 0.6), out));
  EXPECT_EQ(out.eta_d(0), 1.0);
  EXPECT_EQ(out.eta_d(2), 2.0);
  EXPECT_EQ(out.eta_d(5), 0.5);
  EXPECT_TRUE(out.nu_d.isZero());
  // A new mode entry latches the pose there.
  ASSERT_EQ(machine.request(FlightMode::kSurface, false), nullptr);
  ASSERT_EQ(machine.request(FlightMode::kGuided, false), nullptr);
  ASSERT_TRUE(sp.setpoint_at(0.3, pose_at(3.0, 1.0, 0.0, -0.2), out));
  EXPECT_EQ(out.eta_d(0), 3.0);
  EXPECT_EQ(out.eta_d(2), 1.0);
  EXPECT_EQ(out.eta_d(5), -0.2);
}

}  // namespace
}  // namespace firmware
