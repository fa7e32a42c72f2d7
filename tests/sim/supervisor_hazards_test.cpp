// The supervisor checks that catch a vehicle out of control (docs/failsafes.md, "Causes"), each flown: a
// tumble from a gyro bias that appears after arming, an estimate whose angular rate runs away, a vehicle
// swept away faster than it can move, and a controller whose output stops being finite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "control/allocation/allocator.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/app/sim_runner.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/loop/loop.hpp"
#include "host_sim/sim_devices.hpp"
#include "platform/linux/linux_clock.hpp"
#include "tests/support/sim_events.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::src;

config::Scenario hazard_scenario(const std::string& name, const std::string& body) {
  const std::string text = "[scenario]\nname = \"" + name + "\"\nvehicle = \"" +
                           src("firmware/config/bluerov2_heavy.toml") + "\"\ncontroller = \"" +
                           src("firmware/config/lqi_default.toml") + "\"\n" + body;
  const std::string path = (std::filesystem::temp_directory_path() / ("hazard_" + name + ".toml")).string();
  std::ofstream(path) << text;
  return config::load_scenario(path);
}

// The example: a large gyro bias after arming (sensors mode) rolls the vehicle over and over; the
// roll error keeps passing zero, so no single excursion beyond 30° lasts 2 s. The window count trips the
// crash check.
TEST(SupervisorHazards, ATumbleFromAGyroBiasAfterArmingIsCaught) {
  const auto sc = hazard_scenario(
      "tumble",
      "duration_s = 20.0\nestimator = \"sensors\"\narm_at_s = 2.5\n[initial]\neta = [0.0, 0.0, "
      "2.0, 0.0, 0.0, 0.0]\n[[setpoint]]\nt_s = 0.0\neta_d = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]\n"
      "[failsafe]\nmax_rate_dps = 3600\n"  // only the attitude check here
      "[[fault]]\nt_s = 5.0\nkind = \"gyro_bias_radps\"\nvalue = [1.2, 0.0, 0.0]\n");
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), SimOptions{});
  const Event* e = rov_test::first_event(r, EventCode::kCrash);
  ASSERT_NE(e, nullptr) << "no crash event";
  EXPECT_EQ(e->detail, 1) << "the estimate stays level: the gravity check catches it";
  std::printf("[ figure ] gyro bias 1.2 rad/s at 5 s: crash check tripped at %.2f s\n", e->t_s);
  EXPECT_GT(e->t_s, 5.0);
  EXPECT_LT(e->t_s, 10.0);
  EXPECT_TRUE(rov_test::neutral_from(r, e->t_s));
}

// A gyro bias of 8 rad/s about z: the estimate turns faster than full thrust can turn the vehicle (about
// 4.4 rad/s in yaw) and far beyond max_rate_dps (180°/s): rate runaway.
TEST(SupervisorHazards, AnAngularRateRunawayDisarmsAfterRunawayTime) {
  const auto sc = hazard_scenario(
      "rate_runaway",
      "duration_s = 12.0\nestimator = \"sensors\"\narm_at_s = 2.5\n[initial]\neta = [0.0, 0.0, "
      "2.0, 0.0, 0.0, 0.0]\n[[setpoint]]\nt_s = 0.0\neta_d = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]\n"
      "[[fault]]\nt_s = 5.0\nkind = \"gyro_bias_radps\"\nvalue = [0.0, 0.0, 8.0]\n");
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), SimOptions{});
  const Event* e = rov_test::first_event(r, EventCode::kRateRunaway);
  ASSERT_NE(e, nullptr) << "no rate_runaway event";
  std::printf("[ figure ] 8 rad/s gyro bias at 5 s: rate_runaway at %.2f s\n", e->t_s);
  EXPECT_NEAR(e->t_s, 6.0, 0.1) << "runaway_time_s = 1 s after the bias";
  EXPECT_TRUE(rov_test::neutral_from(r, e->t_s));
}

// A 4 m/s current sweeps the vehicle away faster than max_speed_mps (3 m/s): speed runaway.
TEST(SupervisorHazards, ASpeedRunawayDisarms) {
  const auto sc =
      hazard_scenario("speed_runaway",
                      "duration_s = 20.0\nestimator = \"truth\"\n[initial]\neta = [0.0, 0.0, 2.0, 0.0, 0.0, "
                      "0.0]\n[[setpoint]]\nt_s = 0.0\neta_d = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]\n"
                      "[[fault]]\nt_s = 3.0\nkind = \"current_ned_mps\"\nvalue = [4.0, 0.0, 0.0]\n");
  const SimRun r = run_scenario(sc, sc.controller_files.at(0), SimOptions{});
  const Event* e = rov_test::first_event(r, EventCode::kSpeedRunaway);
  ASSERT_NE(e, nullptr) << "no speed_runaway event";
  double speed_at = 0.0;
  for (std::size_t k = 0; k < r.records.size(); ++k)
    if (r.records[k].t_s <= e->t_s) speed_at = r.nu_true[k].head<3>().norm();
  std::printf("[ figure ] 4 m/s current at 3 s: speed_runaway at %.2f s (speed %.2f m/s)\n", e->t_s,
              speed_at);
  EXPECT_GT(speed_at, 3.0);
  EXPECT_TRUE(rov_test::neutral_from(r, e->t_s));
}

// The controller-output guard, on the loop itself: a controller whose τ becomes NaN must trip the failsafe
// (hold, with the controller started afresh) instead of flying τ = 0 while armed; when the output stays NaN
// the loop disarms after sensor_timeout_s. No non-finite command reaches a thruster.
class Poisoned final : public ControllerSlot {
 public:
  Poisoned(std::unique_ptr<ControllerSlot> inner, double from_s, int steps) noexcept
      : inner_(std::move(inner)), from_s_(from_s), steps_(steps) {}
  control::ControlOutput step(const control::ControlInput& in,
                              const control::Setpoint& sp) noexcept override {
    control::ControlOutput o = inner_->step(in, sp);
    t_s_ += in.dt_s;
    if (t_s_ >= from_s_ && bad_ < steps_) {
      ++bad_;
      o.tau(2) = std::nan("");
    }
    return o;
  }
  void reset(const control::ControlInput& in, const control::Setpoint& sp) noexcept override {
    ++resets;
    inner_->reset(in, sp);
  }
  const char* name() const noexcept override { return "poisoned"; }
  int resets = 0;

 private:
  std::unique_ptr<ControllerSlot> inner_;
  double from_s_, t_s_ = 0.0;
  int steps_, bad_ = 0;
};

struct HazardRig {
  /// The LQI, NaN from 2 s on for `bad_steps` steps; or `slot` instead.
  explicit HazardRig(int bad_steps, std::unique_ptr<ControllerSlot> slot = nullptr,
                     LoopConfig cfg = LoopConfig{})
      : vehicle(config::load_vehicle(src("firmware/config/bluerov2_heavy.toml"))),
        world(vehicle, host_sim::EnvironmentParams{}, 0.001),
        nav(world),
        thr(world),
        alloc(vehicle),
        clock(world, false) {
    control::Setpoint s;
    s.eta_d << 0, 0, 1, 0, 0, 0;
    (void)sp.add(0.0, s);
    auto ctl = make_controller(src("firmware/config/lqi_default.toml"), vehicle,
                               src("firmware/config/bluerov2_heavy.toml"), kDesignAtStartAllowed);
    auto p = std::make_unique<Poisoned>(std::move(ctl.slot), 2.0, bad_steps);
    poisoned = p.get();
    loop = std::make_unique<Loop>(cfg, LoopDevices{&thr, &nav, nullptr, nullptr, nullptr, nullptr},
                                  slot ? std::move(slot) : std::move(p), alloc, sp, real);
    loop->request_arm();
  }
  /// Steps at 100 Hz up to t_end_s; false if a non-finite command ever reached the thrusters.
  bool fly(double t_end_s) {
    bool finite = true;
    for (; t_s_ < t_end_s; t_s_ += 0.01) {
      const auto t_ns = static_cast<int64_t>(std::llround(t_s_ * 1e9));
      clock.sleep_until_ns(t_ns);
      loop->step(t_ns, 0);
      finite = finite && loop->allocation().u.allFinite();
    }
    return finite;
  }
  control::VehicleParams vehicle;
  host_sim::World world;
  host_sim::SimNavigation nav;
  host_sim::SimThrusters thr;
  control::Allocator alloc;
  host_sim::SimClock clock;
  platform::linux_os::LinuxClock real;
  TimelineSetpoints sp;
  Poisoned* poisoned = nullptr;
  std::unique_ptr<Loop> loop;
  double t_s_ = 0.0;
};

bool has_event(const Loop& loop, EventCode c, int32_t detail) {
  for (std::size_t i = 0; i < loop.events().size(); ++i)
    if (loop.events()[i].code == c && loop.events()[i].detail == detail) return true;
  return false;
}

TEST(SupervisorHazards, ANonFiniteControllerOutputHoldsWithTheControllerStartedAfresh) {
  HazardRig rig(/*bad_steps=*/1);
  ASSERT_TRUE(rig.fly(1.9));
  ASSERT_EQ(rig.loop->mode(), Mode::kArmed);
  const int resets_before = rig.poisoned->resets;
  ASSERT_TRUE(rig.fly(5.0));
  EXPECT_TRUE(has_event(*rig.loop, EventCode::kNonFiniteOutput, 0));
  EXPECT_EQ(rig.loop->mode(), Mode::kFailsafe);
  EXPECT_EQ(rig.loop->failsafe_action(), FailsafeAction::kHold);
  EXPECT_EQ(rig.poisoned->resets, resets_before + 1);
  EXPECT_GT(rig.loop->allocation().u.norm(), 0.0) << "holding: the thrusters work against the buoyancy";
  EXPECT_NEAR(rig.world.plant().state().eta(2), 1.0, 0.05) << "held near the depth of the fault";
}

TEST(SupervisorHazards, AControllerOutputThatStaysNonFiniteDisarms) {
  HazardRig rig(/*bad_steps=*/1000000);
  ASSERT_TRUE(rig.fly(1.9));
  ASSERT_TRUE(rig.fly(4.0));
  EXPECT_TRUE(has_event(*rig.loop, EventCode::kNonFiniteOutput, 0));
  EXPECT_TRUE(has_event(*rig.loop, EventCode::kNonFiniteOutput, 1)) << "the disarm after sensor_timeout_s";
  EXPECT_EQ(rig.loop->failsafe_action(), FailsafeAction::kDisarm);
  EXPECT_EQ(rig.loop->allocation().u.norm(), 0.0);
  EXPECT_FALSE(rig.thr.armed());
}

/// Rolls the vehicle over and over: a constant roll moment.
class Roller final : public ControllerSlot {
 public:
  control::ControlOutput step(const control::ControlInput&, const control::Setpoint&) noexcept override {
    control::ControlOutput o;
    o.tau(3) = 15.0;
    return o;
  }
  void reset(const control::ControlInput&, const control::Setpoint&) noexcept override {}
  const char* name() const noexcept override { return "roller"; }
};

// Rolling over and over, the roll passes zero each turn, so no single excursion beyond 30° lasts
// crash_time_s; counted over a window, the time beyond does.
TEST(SupervisorHazards, RollingOverAndOverTripsTheCrashCheckOverAWindow) {
  LoopConfig cfg;
  cfg.failsafe.max_rate_radps = 100.0;  // only the attitude check here
  HazardRig rig(0, std::make_unique<Roller>(), cfg);
  double longest = 0.0, current = 0.0, tripped_at = -1.0;
  for (int k = 0; k < 2000 && tripped_at < 0; ++k) {
    ASSERT_TRUE(rig.fly(rig.t_s_ + 0.005));
    const double roll = rig.world.plant().state().eta(3);
    current = std::abs(roll) > cfg.failsafe.crash_attitude_rad ? current + 0.01 : 0.0;
    longest = std::max(longest, current);
    if (rig.loop->mode() == Mode::kFailsafe) tripped_at = rig.t_s_;
  }
  ASSERT_GT(tripped_at, 0.0) << "never tripped";
  EXPECT_TRUE(has_event(*rig.loop, EventCode::kCrash, 0));
  std::printf("[ figure ] rolling over: crash at %.2f s; longest single excursion beyond 30 deg %.2f s\n",
              tripped_at, longest);
  EXPECT_LT(longest, cfg.failsafe.crash_time_s) << "a continuous-only check would not have tripped";
  EXPECT_EQ(rig.loop->failsafe_action(), FailsafeAction::kDisarm);
}

// The envelope in the loop: a set-point outside it (pitch π/2, the example) from a source that did
// not check it is not flown; the last accepted one is, and the refusal is logged once with its reason.
TEST(SupervisorHazards, ASetpointOutsideTheEnvelopeIsNotFlown) {
  LoopConfig cfg;
  cfg.envelope.max_pitch_rad = 1.0472;  // the shipped BlueROV2 Heavy's 60°
  HazardRig rig(0, nullptr, cfg);
  control::Setpoint bad;
  bad.eta_d << 0, 0, 1, 0, 1.5708, 0;
  (void)rig.sp.add(3.0, bad);
  control::Setpoint far;
  far.eta_d << 1e308, 0, 1, 0, 0, 0;
  (void)rig.sp.add(5.0, far);
  double max_pitch = 0.0;
  for (int k = 0; k < 800; ++k) {
    ASSERT_TRUE(rig.fly(rig.t_s_ + 0.005));
    max_pitch = std::max(max_pitch, std::abs(rig.world.plant().state().eta(4)));
  }
  int refusals = 0;
  for (std::size_t i = 0; i < rig.loop->events().size(); ++i) {
    const Event& e = rig.loop->events()[i];
    if (e.code != EventCode::kSetpointRefused) continue;
    ++refusals;
    EXPECT_TRUE(e.detail == static_cast<int32_t>(EnvelopeViolation::kPitch) ||
                e.detail == static_cast<int32_t>(EnvelopeViolation::kStep))
        << e.detail;
  }
  EXPECT_EQ(refusals, 2) << "once per refused set-point";
  EXPECT_EQ(rig.loop->mode(), Mode::kArmed);
  EXPECT_LT(max_pitch, 0.05) << "pitch π/2 was flown";
  EXPECT_NEAR(rig.world.plant().state().eta(2), 1.0, 0.05) << "the last accepted set-point is held";
  EXPECT_GT(rig.loop->allocation().u.norm(), 0.0) << "armed and holding, not τ = 0";
}

TEST(SupervisorHazards, AScenarioSetpointOutsideTheEnvelopeIsRefusedAtLoad) {
  const auto sc =
      hazard_scenario("outside",
                      "duration_s = 5.0\n[[setpoint]]\nt_s = 0.0\neta_d = [0.0, 0.0, 2.0, 0.0, 0.0, "
                      "0.0]\n[[setpoint]]\nt_s = 1.0\neta_d = [0.0, 0.0, 150.0, 0.0, 0.0, 0.0]\n");
  try {
    (void)run_scenario(sc, sc.controller_files.at(0), SimOptions{});
    FAIL() << "flown";
  } catch (const config::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("setpoint[1].eta_d = [  0   0 150   0   0   0]: below_max_depth 150 m beyond 100"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("bluerov2_heavy.toml"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace firmware
