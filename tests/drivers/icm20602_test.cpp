#include "drivers/icm20602/icm20602.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "host_sim/chips/fake_icm20602.hpp"
#include "host_sim/chips/manual_clock.hpp"

namespace {

using drivers::Icm20602;
using drivers::ImuModel;
using hal::Status;
using host_sim::chips::FakeIcm20602;
using host_sim::chips::ManualClock;

TEST(Icm20602, IdentifiesSiblingsByWhoAmI) {
  for (auto [id, model] :
       {std::pair{uint8_t{0x12}, ImuModel::kIcm20602}, std::pair{uint8_t{0x98}, ImuModel::kIcm20689},
        std::pair{uint8_t{0x68}, ImuModel::kMpu6000}}) {
    ManualClock clock;
    FakeIcm20602 chip(id);
    Icm20602 imu(chip, clock, {});
    ASSERT_EQ(imu.init(), Status::kOk) << int(id);
    EXPECT_EQ(imu.model(), model);
    EXPECT_EQ(chip.resets(), 1);
    EXPECT_EQ(chip.reg(0x1B), 0x18);  // ±2000 dps
    EXPECT_EQ(chip.reg(0x1C), 0x18);  // ±16 g
    EXPECT_EQ(chip.reg(0x6B), 0x01);  // awake, PLL
    if (model == ImuModel::kIcm20602) {
      EXPECT_EQ(chip.reg(0x70), 0x40);  // I2C_IF_DIS
    } else {
      EXPECT_EQ(chip.reg(0x6A), 0x10);
    }
  }
  ManualClock clock;
  FakeIcm20602 unknown(0x42);
  Icm20602 imu(unknown, clock, {});
  EXPECT_EQ(imu.init(), Status::kNoDevice);
  hal::ImuSample s;
  EXPECT_EQ(imu.read(s), Status::kNotReady);
}

TEST(Icm20602, ScalingAndBodyAxes) {
  ManualClock clock;
  FakeIcm20602 chip;
  Icm20602 imu(chip, clock, {});
  ASSERT_EQ(imu.init(), Status::kOk);
  hal::ImuSample s;
  EXPECT_EQ(imu.read(s), Status::kNotReady);  // no data yet
  // Chip level, z up: accel +1 g on z; gyro 100 dps about chip x, 50 dps about chip y.
  const double d2r = std::numbers::pi / 180.0;
  chip.set_sample({100 * d2r, 50 * d2r, -10 * d2r}, {0.0, 0.0, 9.80665}, 31.5);
  EXPECT_EQ(chip.reg(0x43), static_cast<uint8_t>(1640 >> 8));  // 100 dps · 16.4 LSB/dps = 1640
  EXPECT_EQ(chip.reg(0x3F), static_cast<uint8_t>(2048 >> 8));  // 1 g · 2048 LSB/g
  ASSERT_EQ(imu.read(s), Status::kOk);
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.accel_mps2[2], -9.80665, 1e-12);  // body z down: specific force −g at rest
  EXPECT_NEAR(s.accel_mps2[0], 0.0, 1e-12);
  EXPECT_NEAR(s.gyro_radps[0], 100 * d2r, 1e-12);
  EXPECT_NEAR(s.gyro_radps[1], -50 * d2r, 1e-12);
  EXPECT_NEAR(s.gyro_radps[2], 10 * d2r, 1e-12);
  EXPECT_NEAR(s.temperature_c, 31.5, 1.0 / 326.8);
  EXPECT_EQ(imu.read(s), Status::kNotReady);  // DATA_RDY cleared by the read
}

TEST(Icm20602, SaturationIsFlagged) {
  ManualClock clock;
  FakeIcm20602 chip;
  Icm20602 imu(chip, clock, {});
  ASSERT_EQ(imu.init(), Status::kOk);
  chip.set_sample({0.0, 0.0, 40.0}, {0.0, 0.0, 9.8}, 25.0);  // 40 rad/s > 2000 dps
  hal::ImuSample s;
  EXPECT_EQ(imu.read(s), Status::kBadData);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(imu.saturated_count(), 1u);
  chip.set_sample({0.0, 0.0, 1.0}, {0.0, 0.0, 200.0}, 25.0);  // 20 g > 16 g
  EXPECT_EQ(imu.read(s), Status::kBadData);
}

TEST(Icm20602, StuckDataAndMisoHighAreFlagged) {
  ManualClock clock;
  FakeIcm20602 chip;
  drivers::Icm20602Config cfg;
  cfg.stuck_frames = 5;
  Icm20602 imu(chip, clock, cfg);
  ASSERT_EQ(imu.init(), Status::kOk);
  hal::ImuSample s;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < 10; ++i) {
    chip.set_sample({noise(rng), noise(rng), noise(rng)}, {noise(rng), noise(rng), 9.8 + noise(rng)}, 25.0);
    ASSERT_EQ(imu.read(s), Status::kOk) << i;
  }
  chip.set_stuck(true);
  int bad = 0;
  for (int i = 0; i < 10; ++i) {
    chip.set_sample({noise(rng), 0.0, 0.0}, {0.0, 0.0, 9.8}, 25.0);
    if (imu.read(s) == Status::kBadData) ++bad;
  }
  // The last good frame plus 10 stuck copies are 11 identical frames; the 5th..11th are flagged.
  EXPECT_EQ(bad, 7);
  EXPECT_EQ(imu.stuck_count(), 7u);
  chip.set_stuck(false);
  chip.set_sample({0.1, 0.0, 0.0}, {0.0, 0.0, 9.8}, 25.0);
  EXPECT_EQ(imu.read(s), Status::kOk);
  chip.set_miso_stuck_high(true);
  EXPECT_EQ(imu.read(s), Status::kBadData);
  EXPECT_FALSE(s.valid);
  chip.set_miso_stuck_high(false);
  chip.fail_next(1, Status::kBusError);
  EXPECT_EQ(imu.read(s), Status::kBusError);
}

TEST(Icm20602, YAccelOffsetQuirkIsRepaired) {
  ManualClock clock;
  FakeIcm20602 chip;
  drivers::Icm20602Config cfg;
  cfg.y_offset_check_period = 10;
  Icm20602 imu(chip, clock, cfg);
  ASSERT_EQ(imu.init(), Status::kOk);
  const uint8_t factory = chip.reg(0x7A);
  chip.poke(0x7A, static_cast<uint8_t>(factory ^ 0x5A));  // the chip rewrites its own Y offset
  hal::ImuSample s;
  for (int i = 0; i < 10; ++i) {
    chip.set_sample({0.0, 0.001 * i, 0.0}, {0.0, 0.0, 9.8}, 25.0);
    (void)imu.read(s);
  }
  EXPECT_EQ(chip.reg(0x7A), factory);
  EXPECT_EQ(imu.y_offset_restores(), 1u);
}

TEST(Icm20602, InitReadbackMismatchIsBadData) {
  ManualClock clock;
  FakeIcm20602 chip;
  chip.set_miso_stuck_high(true);  // WHO_AM_I reads 0xFF → unknown
  Icm20602 imu(chip, clock, {});
  EXPECT_EQ(imu.init(), Status::kNoDevice);
}

TEST(ImuFuzz, RandomBurstsDecodeFinite) {
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 100000; ++i) {
    uint8_t b[15];
    for (auto& x : b) x = static_cast<uint8_t>(byte(rng));
    const auto f = drivers::decode_imu_burst(b);
    for (auto m : {ImuModel::kIcm20602, ImuModel::kMpu6000}) {
      ASSERT_TRUE(std::isfinite(drivers::imu_temperature_c(m, f.temp)));
    }
  }
  // Random register contents through the driver: every returned sample is finite.
  ManualClock clock;
  FakeIcm20602 chip;
  Icm20602 imu(chip, clock, {});
  ASSERT_EQ(imu.init(), Status::kOk);
  for (int i = 0; i < 20000; ++i) {
    for (uint8_t a = 0x3A; a <= 0x48; ++a) chip.poke(a, static_cast<uint8_t>(byte(rng)));
    hal::ImuSample s;
    const Status st = imu.read(s);
    if (st == Status::kOk || st == Status::kBadData) {
      for (double v : s.gyro_radps) ASSERT_TRUE(std::isfinite(v));
      for (double v : s.accel_mps2) ASSERT_TRUE(std::isfinite(v));
      ASSERT_TRUE(std::isfinite(s.temperature_c));
    }
  }
}

}  // namespace
