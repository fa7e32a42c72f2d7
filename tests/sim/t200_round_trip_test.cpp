// Round trip on both output paths: a thrust asked for in newtons → the output stage's inverse T200 curve at
// the measured voltage → PWM on the fake PCA9685 (12-bit ticks) or a DroneCAN RawCommand over the CAN segment
// to the simulated ESC → the plant's T200 thrust at the same voltage. Within 2 % outside the dead band, at
// 10, 14.8 and 20 V, both directions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "control/allocation/allocator.hpp"
#include "firmware/app/device_backends.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "host_sim/sim_devices.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::src;

control::VehicleParams t200_vehicle() {
  control::VehicleParams v = config::load_vehicle(src("firmware/config/bluerov2_heavy.toml"));
  v.thruster_type = thrusters::ThrusterType::kT200;
  v.thruster_time_constant_s = 0.0;  // the step's thrust is the table's: no lag in the comparison
  for (auto& t : v.thrusters) t.max_thrust_n = thrusters::t200_reference_thrust_n();
  return v;
}

/// Worst relative error over asked thrusts of ±(5 … 100 %) of the capacity in that direction at `volts`.
double worst_round_trip(SimDevices kind, double volts) {
  const control::VehicleParams v = t200_vehicle();
  config::Scenario sc;
  host_sim::World world(v, host_sim::EnvironmentParams{}, 0.001);
  host_sim::SimClock clock(world, false);
  world.plant().set_supply_v(volts);
  DeviceBackend b(kind, sc, world, clock, v);
  LoopDevices dev;
  if (kind == SimDevices::kIdeal) dev.thrusters = nullptr;
  b.wire(dev);
  host_sim::SimThrusters ideal(world);
  hal::ThrusterOutput& out = dev.thrusters != nullptr ? *dev.thrusters : ideal;
  out.set_supply_voltage(volts);
  EXPECT_EQ(out.arm(), hal::Status::kOk);
  const control::Vec8 sign = control::thruster_scale(v).sign;
  const double k = thrusters::t200_reference_thrust_n();
  double worst = 0.0;
  for (double frac : {0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 0.9, 1.0}) {
    for (int dir : {1, -1}) {
      // Thrust asked along each thruster's forward (the wire command's sign), alternating directions across
      // thrusters so both branches run in every write.
      std::array<double, 8> asked{};
      std::array<double, 8> u{};
      for (std::size_t i = 0; i < 8; ++i) {
        const int d = (i % 2 == 0) ? dir : -dir;
        const double cap =
            d > 0 ? thrusters::t200_max_forward_n(volts) : thrusters::t200_max_reverse_n(volts);
        asked[i] = d * frac * cap;
        u[i] = asked[i] / k;
      }
      for (int n = 0; n < 3; ++n) {  // the CAN node answers after the first command
        world.advance_to(world.now_ns() + 10'000'000);
        EXPECT_EQ(out.write(u), hal::Status::kOk);
      }
      world.advance_to(world.now_ns() + 2'000'000);  // one plant step with these pulses
      const control::Vec8 f = world.plant().state().thrust_n;
      for (std::size_t i = 0; i < 8; ++i) {
        const double got = sign(static_cast<Eigen::Index>(i)) * f(static_cast<Eigen::Index>(i));
        const double err = std::abs(got - asked[i]) / std::abs(asked[i]);
        worst = std::max(worst, err);
        EXPECT_LT(err, 0.02) << to_string(kind) << " " << volts << " V thruster " << i << " asked "
                             << asked[i] << " got " << got;
      }
    }
  }
  out.disarm();
  return worst;
}

TEST(T200RoundTrip, NewtonsToPwmToPlantThrustWithinTwoPercentOnBothPaths) {
  for (SimDevices kind : {SimDevices::kChips, SimDevices::kCan, SimDevices::kIdeal}) {
    for (double volts : {10.0, 14.8, 20.0}) {
      const double worst = worst_round_trip(kind, volts);
      std::printf("[ figure ] T200 round trip %s at %.1f V: worst error %.3f %% (5-100 %% of capacity)\n",
                  to_string(kind), volts, 100.0 * worst);
    }
  }
}

// The output stage inverts at the voltage it is told: told 20 V while the pack gives 10 V, the thrust falls
// short by far more than 2 % (the measured voltage matters).
TEST(T200RoundTrip, AWrongVoltageGivesTheWrongThrust) {
  const control::VehicleParams v = t200_vehicle();
  config::Scenario sc;
  host_sim::World world(v, host_sim::EnvironmentParams{}, 0.001);
  host_sim::SimClock clock(world, false);
  world.plant().set_supply_v(10.0);
  DeviceBackend b(SimDevices::kChips, sc, world, clock, v);
  LoopDevices dev;
  b.wire(dev);
  dev.thrusters->set_supply_voltage(20.0);
  ASSERT_EQ(dev.thrusters->arm(), hal::Status::kOk);
  const double asked = 20.0;
  std::array<double, 8> u{};
  u.fill(asked / thrusters::t200_reference_thrust_n());
  ASSERT_EQ(dev.thrusters->write(u), hal::Status::kOk);
  world.advance_to(world.now_ns() + 2'000'000);
  const double got = control::thruster_scale(v).sign(0) * world.plant().state().thrust_n(0);
  EXPECT_LT(got, 0.8 * asked);
}

}  // namespace
}  // namespace firmware
