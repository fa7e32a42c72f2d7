// The set-point envelope (firmware/loop/envelope.hpp): each limit swept inside and outside, the order of the
// checks, the reason text, the vehicle file's [envelope] keys, and the command channel's reply through
// Topside (and its state line before the loop's first step).
#include "firmware/loop/envelope.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "firmware/configio/vehicle_config.hpp"
#include "firmware/link/topside.hpp"
#include "tests/support/udp_topside.hpp"

namespace firmware {
namespace {

control::Setpoint at(double x, double y, double z, double roll = 0, double pitch = 0, double yaw = 0) {
  control::Setpoint s;
  s.eta_d << x, y, z, roll, pitch, yaw;
  return s;
}

TEST(Envelope, EachLimitIsInclusiveAndRefusedJustBeyond) {
  const Envelope e;  // defaults: depth 0…100 m, roll/pitch 45°, step 100 m, 2 m/s, 120°/s
  const control::Vec6 here = control::Vec6::Zero();
  struct Case {
    control::Setpoint sp;
    EnvelopeViolation expect;
  };
  control::Setpoint fast = at(0, 0, 1), spin = at(0, 0, 1), fast_ok = at(0, 0, 1), spin_ok = at(0, 0, 1);
  fast.nu_d << 1.5, 1.5, 0, 0, 0, 0;     // 2.12 m/s
  fast_ok.nu_d << 1.2, 1.6, 0, 0, 0, 0;  // 2.0 m/s
  spin.nu_d << 0, 0, 0, 0, 0, 2.1;
  spin_ok.nu_d << 0, 0, 0, 0, 0, 2.09;
  const double nan = std::nan("");
  for (const Case& c :
       {Case{at(0, 0, 0), EnvelopeViolation::kNone}, Case{at(0, 0, -0.01), EnvelopeViolation::kAboveMinDepth},
        Case{at(0, 0, 100), EnvelopeViolation::kNone},
        Case{at(0, 0, 100.01), EnvelopeViolation::kBelowMaxDepth},
        Case{at(0, 0, 1, 0.785), EnvelopeViolation::kNone},
        Case{at(0, 0, 1, -0.786), EnvelopeViolation::kRoll},
        Case{at(0, 0, 1, 0, 1.5708), EnvelopeViolation::kPitch},
        Case{at(0, 0, 1, 0, -0.785), EnvelopeViolation::kNone},
        Case{at(0, 0, 1, 2 * 3.14159265358979), EnvelopeViolation::kNone},  // a full turn is level
        Case{at(99, 0, 1), EnvelopeViolation::kNone}, Case{at(1e308, 0, 1), EnvelopeViolation::kStep},
        Case{at(80, 80, 10), EnvelopeViolation::kStep}, Case{fast, EnvelopeViolation::kSpeed},
        Case{fast_ok, EnvelopeViolation::kNone}, Case{spin, EnvelopeViolation::kRate},
        Case{spin_ok, EnvelopeViolation::kNone}, Case{at(nan, 0, 1), EnvelopeViolation::kNonFinite},
        Case{at(0, 0, HUGE_VAL), EnvelopeViolation::kNonFinite}}) {
    const EnvelopeCheck r = check_setpoint(c.sp, here, e);
    EXPECT_EQ(r.violation, c.expect) << c.sp.eta_d.transpose() << " | " << c.sp.nu_d.transpose() << ": "
                                     << to_string(r.violation);
  }
}

TEST(Envelope, TheStepIsFromTheEstimatedPosition) {
  const Envelope e;
  control::Vec6 far = control::Vec6::Zero();
  far(0) = 500.0;
  EXPECT_EQ(check_setpoint(at(450, 0, 1), far, e).violation, EnvelopeViolation::kNone);
  EXPECT_EQ(check_setpoint(at(0, 0, 1), far, e).violation, EnvelopeViolation::kStep);
  far(0) = std::nan("");  // no estimate: the step is not judged (the loop's own checks handle that estimate)
  EXPECT_EQ(check_setpoint(at(0, 0, 1), far, e).violation, EnvelopeViolation::kNone);
}

TEST(Envelope, TheReasonFitsAStatustext) {
  char buf[50];
  const EnvelopeCheck r = check_setpoint(at(0, 0, 1, 0, 1.5708), control::Vec6::Zero(), Envelope{});
  EXPECT_STREQ(describe(r, buf, sizeof buf), "pitch 1.571 rad beyond 0.7854");
  EXPECT_STREQ(describe(check_setpoint(at(0, 0, 150), control::Vec6::Zero(), Envelope{}), buf, sizeof buf),
               "below_max_depth 150 m beyond 100");
}

TEST(Envelope, TheVehicleFileSaysTheLimitsAndBadOnesAreRefusedByKey) {
  const Envelope shipped =
      config::load_vehicle_envelope(std::string(ROV_SOURCE_DIR) + "/firmware/config/bluerov2_heavy.toml");
  EXPECT_NEAR(shipped.max_roll_rad, 3.14159265358979 / 2, 1e-12);
  EXPECT_NEAR(shipped.max_pitch_rad, 3.14159265358979 / 3, 1e-12);
  EXPECT_EQ(shipped.max_depth_m, 100.0);
  for (const auto& [text, key] : {std::pair{"max_pitch_deg = 85.0", "envelope.max_pitch_deg"},
                                  std::pair{"max_depth_m = -5.0", "envelope.max_depth_m"},
                                  std::pair{"max_speed_mps = 0.0", "envelope.max_speed_mps"},
                                  std::pair{"max_step = 3.0", "envelope.max_step"}}) {
    try {
      (void)config::parse_envelope(
          config::TomlDoc::parse(std::string("[envelope]\n") + text + "\n", "v.toml"));
      ADD_FAILURE() << "accepted " << text;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("v.toml: ") + key), std::string::npos) << e.what();
    }
  }
}

class WallClock final : public hal::Clock {
 public:
  int64_t now_ns() noexcept override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  void sleep_until_ns(int64_t) noexcept override {}
};

// The command channel's reply names the reason, and the refused set-point never reaches the mailbox.
TEST(Envelope, TheCommandChannelRefusesASetpointOutsideWithTheReason) {
  WallClock clock;
  FlightModes modes(ModeRules{}, FlightMode::kGuided);
  link::TopsideConfig cfg;
  cfg.channel.port = 0;
  link::Topside topside(cfg, clock, modes);
  topside.start();
  rov_test::UdpTopside top(topside.port());
  // Each datagram gets its reply, then the state line.
  const auto exchange = [&](const std::string& d) {
    EXPECT_TRUE(top.send(d));
    const std::string reply = top.recv();
    EXPECT_NE(top.recv().find("\"state\":"), std::string::npos);
    return reply;
  };
  EXPECT_EQ(exchange(R"({"type":"setpoint","eta_d":[0,0,1,0,1.5708,0]})"),
            "{\"ok\":false,\"reason\":\"envelope\",\"field\":\"eta_d\",\"detail\":\"pitch 1.571 rad beyond "
            "0.7854\"}\n");
  EXPECT_NE(exchange(R"({"type":"setpoint","eta_d":[1e308,0,1,0,0,0]})")
                .find("\"detail\":\"step 1e+308 m beyond 100\""),
            std::string::npos);
  control::Setpoint sp;
  EXPECT_FALSE(topside.setpoints().setpoint_at(0.0, control::VehicleState{}, sp)) << "nothing published";
  EXPECT_EQ(exchange(R"({"type":"setpoint","eta_d":[1,2,3,0,0,0]})"),
            "{\"ok\":true,\"type\":\"setpoint\"}\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(topside.setpoints().setpoint_at(0.0, control::VehicleState{}, sp));
  EXPECT_EQ(sp.eta_d(2), 3.0);
  EXPECT_EQ(topside.channel().rejected(link::RejectReason::kEnvelope), 2u);
  topside.stop();
}

// Before the loop's first step the state line is the vehicle's: disarmed, not ready, in its initial mode.
TEST(Envelope, TheStateLineBeforeTheFirstStepNamesTheInitialMode) {
  WallClock clock;
  for (const FlightMode initial : {FlightMode::kGuided, FlightMode::kStabilize}) {
    ModeRules rules;
    rules.sticks = true;
    FlightModes modes(rules, initial);
    link::TopsideConfig cfg;
    cfg.channel.port = 0;
    link::Topside topside(cfg, clock, modes);
    topside.start();
    rov_test::UdpTopside top(topside.port());
    EXPECT_TRUE(top.send(R"({"type":"heartbeat"})"));
    EXPECT_EQ(top.recv(), "{\"ok\":true,\"type\":\"heartbeat\"}\n");
    const std::string state = top.recv();
    EXPECT_NE(state.find(std::string("\"state\":\"disarmed\",\"failsafe\":\"none\",\"mode\":\"") +
                         flight_mode_name(initial) + "\",\"ready\":false"),
              std::string::npos)
        << state;
    topside.stop();
  }
}

}  // namespace
}  // namespace firmware
