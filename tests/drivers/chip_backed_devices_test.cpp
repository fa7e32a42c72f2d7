#include "host_sim/chips/chip_backed_devices.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "control/vehicle_params.hpp"
#include "host_sim/chips/manual_clock.hpp"
#include "host_sim/plant.hpp"

namespace {

using hal::Status;
using host_sim::chips::ChipBackedDevices;

TEST(ChipBackedDevices, SensorsFollowThePlantAndThrustersRoundTrip) {
  const control::VehicleParams vehicle = control::bluerov2_heavy_defaults();
  host_sim::Plant plant(vehicle, 0.001);
  host_sim::chips::ManualClock clock;
  ChipBackedDevices dev(clock, vehicle, {});
  const char* failed = nullptr;
  ASSERT_EQ(dev.init(&failed), Status::kOk) << (failed ? failed : "");
  EXPECT_FALSE(dev.output_enable_line().level());  // outputs enabled
  control::Vec6 eta = control::Vec6::Zero();
  eta[2] = 2.5;
  eta[3] = 0.1;
  control::Vec6 nu = control::Vec6::Zero();
  nu[3] = 0.2;  // roll rate
  plant.set_state(eta, nu);
  dev.feed(plant.state(), control::Vec6::Zero());
  hal::ImuSample imu;
  ASSERT_EQ(dev.imu().read(imu), Status::kOk);
  EXPECT_NEAR(imu.gyro_radps[0], 0.2, 1.0 / 16.4 * M_PI / 180.0);
  // Static, rolled by 0.1 rad: specific force = −Rᵀ g = −g·[−sinθ, sinφ cosθ, cosφ cosθ] with θ = 0.
  EXPECT_NEAR(imu.accel_mps2[1], -9.81 * std::sin(0.1), 0.01);
  EXPECT_NEAR(imu.accel_mps2[2], -9.81 * std::cos(0.1), 0.01);
  hal::DepthSample depth;
  Status s = Status::kNotReady;
  for (int i = 0; i < 100 && s == Status::kNotReady; ++i) {
    s = dev.depth().read(depth);
    clock.advance_ns(1'000'000);
  }
  ASSERT_EQ(s, Status::kOk);
  EXPECT_NEAR(depth.depth_m, 2.5 * 9.81 / 9.80665, 0.003);  // sensor uses standard gravity, the fake 9.81

  // Thrusters: disarmed → zero whatever is written; armed → the plant gets the command (reversed ones
  // flipped).
  std::array<double, 8> u{0.5, -0.25, 1.0, -1.0, 0.1, -0.1, 0.0, 0.75};
  ASSERT_EQ(dev.thrusters().write(u), Status::kOk);
  EXPECT_EQ(dev.commands(), control::ThrusterCommands::Zero());
  ASSERT_EQ(dev.thrusters().arm(), Status::kOk);
  ASSERT_EQ(dev.thrusters().write(u), Status::kOk);
  const control::ThrusterCommands wire = dev.commands();
  for (int i = 0; i < 8; ++i) {
    const double expect = vehicle.thrusters[static_cast<std::size_t>(i)].reversed
                              ? -u[static_cast<std::size_t>(i)]
                              : u[static_cast<std::size_t>(i)];
    EXPECT_NEAR(wire[i], expect, 0.002) << i;  // one 0.61 µs count at 400 Hz = 0.0015 of the half range
  }
  dev.thrusters().disarm();
  EXPECT_EQ(dev.commands(), control::ThrusterCommands::Zero());
}

TEST(ChipBackedDevices, DepthHoldThroughRealDrivers) {
  // Closed loop through the real MS5837 and ESC drivers and their fakes: a P+D heave law on the measured
  // depth drives the vertical thrusters; the plant must settle at the set-point.
  const control::VehicleParams vehicle = control::bluerov2_heavy_defaults();
  host_sim::Plant plant(vehicle, 0.001);
  host_sim::chips::ManualClock clock;
  ChipBackedDevices dev(clock, vehicle, {});
  ASSERT_EQ(dev.init(), Status::kOk);
  ASSERT_EQ(dev.thrusters().arm(), Status::kOk);
  const double z_d = 1.5;
  hal::DepthSample depth;
  double z_meas = 0.0;
  for (int k = 0; k < 40000; ++k) {  // 40 s at 1 kHz
    dev.feed(plant.state(), plant.nu_dot());
    if (dev.depth().read(depth) == Status::kOk) z_meas = depth.depth_m;
    const double w = plant.state().nu[2];
    const double heave = 0.8 * (z_d - z_meas) - 1.0 * w;  // normalised "down" effort
    std::array<double, 8> u{};
    for (std::size_t i = 0; i < 8; ++i) {
      const double dz = vehicle.thrusters[i].direction[2];
      if (std::abs(dz) > 0.9) {
        u[i] = heave * (dz > 0 ? 1.0 : -1.0);  // physical sense; EscPwm applies `reversed` on the wire
      }
    }
    ASSERT_EQ(dev.thrusters().write(u), Status::kOk);
    plant.set_commands(dev.commands());
    plant.step();
    clock.advance_ns(1'000'000);
  }
  EXPECT_NEAR(plant.state().eta[2], z_d, 0.1);
  EXPECT_NEAR(z_meas, z_d, 0.1);
  EXPECT_EQ(dev.ms5837_chip().early_reads(), 0);
}

}  // namespace
