#include "drivers/ms5837/ms5837.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "host_sim/chips/fake_i2c.hpp"
#include "host_sim/chips/fake_ms5837.hpp"
#include "host_sim/chips/manual_clock.hpp"

namespace {

using drivers::Ms5837;
using drivers::Ms5837Prom;
using hal::Status;
using host_sim::chips::FakeI2cBus;
using host_sim::chips::FakeMs5837;
using host_sim::chips::ManualClock;

const Ms5837Prom kExample = {0x0000, 34982, 36352, 20328, 22354, 26646, 26146};

TEST(Ms5837Math, DatasheetExampleExact) {
  const auto r = drivers::ms5837_compensate(kExample, 4958179, 6815414);
  EXPECT_EQ(r.d_t, -5962);
  EXPECT_EQ(r.temp_first, 1981);  // truncating division would give 1982
  EXPECT_EQ(r.p_first, 39998);
  // 19.81 °C < 20 °C: low-temperature second order, Ti = 3·dT²/2^33 = 0, OFFi = 541, SENSi = 225.
  EXPECT_EQ(r.temp, 1981);
  EXPECT_EQ(r.p, 39998);
}

TEST(Ms5837Math, SecondOrderBranches) {
  // Pick D2 for each temperature range and check the branch terms against a direct evaluation of the
  // datasheet formulas (written out independently here with floor division).
  auto floordiv = [](int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
  auto expected = [&](uint32_t d1, uint32_t d2) {
    const int64_t dt = static_cast<int64_t>(d2) - 26646LL * 256;
    const int64_t temp = 2000 + floordiv(dt * 26146, 8388608);
    const int64_t off = 36352LL * 65536 + floordiv(22354LL * dt, 128);
    const int64_t sens = 34982LL * 32768 + floordiv(20328LL * dt, 256);
    int64_t ti, offi, sensi;
    if (temp < 2000) {
      ti = floordiv(3 * dt * dt, 8589934592LL);
      offi = floordiv(3 * (temp - 2000) * (temp - 2000), 2);
      sensi = floordiv(5 * (temp - 2000) * (temp - 2000), 8);
      if (temp < -1500) {
        offi += 7 * (temp + 1500) * (temp + 1500);
        sensi += 4 * (temp + 1500) * (temp + 1500);
      }
    } else {
      ti = floordiv(2 * dt * dt, 137438953472LL);
      offi = floordiv((temp - 2000) * (temp - 2000), 16);
      sensi = 0;
    }
    const int64_t p =
        floordiv(floordiv(static_cast<int64_t>(d1) * (sens - sensi), 2097152) - (off - offi), 8192);
    return std::pair<int64_t, int64_t>{temp - ti, p};
  };
  struct C {
    uint32_t d2;
    const char* branch;
  };
  // D2 = C5·2^8 + dT with dT = (TEMP − 2000)·2^23 / C6: +40 °C, +5 °C, −18 °C.
  auto d2_for = [](double temp_c) {
    return static_cast<uint32_t>(26646 * 256 + std::llround((temp_c * 100.0 - 2000.0) * 8388608.0 / 26146.0));
  };
  for (const C& c : {C{d2_for(40.0), "high"}, C{d2_for(5.0), "low"}, C{d2_for(-18.0), "very low"}}) {
    const auto r = drivers::ms5837_compensate(kExample, 4958179, c.d2);
    const auto e = expected(4958179, c.d2);
    EXPECT_EQ(r.temp, e.first) << c.branch;
    EXPECT_EQ(r.p, e.second) << c.branch;
  }
  const auto hot = drivers::ms5837_compensate(kExample, 4958179, d2_for(40.0));
  EXPECT_GT(hot.temp_first, 2000);
  EXPECT_LT(hot.temp, hot.temp_first);  // Ti > 0 at +40 °C
  const auto cold = drivers::ms5837_compensate(kExample, 4958179, d2_for(-18.0));
  EXPECT_LT(cold.temp_first, -1500);
  // Very-low branch adds 7·(T+1500)² to OFFi: pressure differs from the low-branch-only value.
  EXPECT_NE(cold.p, cold.p_first);
}

TEST(Ms5837Math, Crc4AcceptsAndRejects) {
  Ms5837Prom p = kExample;
  const uint8_t crc = drivers::ms5837_crc4(p);
  EXPECT_LT(crc, 16);
  p[0] = static_cast<uint16_t>(crc << 12);
  EXPECT_EQ(drivers::ms5837_crc4(p), crc);  // the CRC nibble itself is excluded
  for (int w = 1; w < 7; ++w) {
    for (int b = 0; b < 16; ++b) {
      Ms5837Prom q = p;
      q[static_cast<std::size_t>(w)] ^= static_cast<uint16_t>(1u << b);
      EXPECT_NE(drivers::ms5837_crc4(q), crc)
          << "word " << w << " bit " << b;  // CRC-4 catches single-bit errors
    }
  }
}

struct Ms5837Rig {
  ManualClock clock;
  FakeI2cBus bus;
  FakeMs5837 chip{clock};
  Ms5837Rig() { bus.attach(0x76, &chip); }
};

/// Steps the driver every `step_ns` until a sample arrives (bounded).
Status run_until_sample(Ms5837Rig& r, Ms5837& d, hal::DepthSample& out, int64_t step_ns,
                        int* calls = nullptr) {
  for (int i = 0; i < 1000; ++i) {
    const Status s = d.read(out);
    if (calls) ++*calls;
    if (s != Status::kNotReady) return s;
    r.clock.advance_ns(step_ns);
  }
  return Status::kTimeout;
}

TEST(Ms5837Driver, InitReadsPromAndChecksCrc) {
  Ms5837Rig r;
  Ms5837 d(r.bus, r.clock, {});
  ASSERT_EQ(d.init(), Status::kOk);
  EXPECT_EQ(d.prom()[1], 34982);
  EXPECT_EQ(d.prom()[6], 26146);
  Ms5837Rig bad;
  bad.chip.corrupt_prom_bit(3, 5);
  Ms5837 refused(bad.bus, bad.clock, {});
  EXPECT_EQ(refused.init(), Status::kBadData);
  hal::DepthSample s;
  EXPECT_EQ(refused.read(s), Status::kNotReady);  // refuses to run
  Ms5837Rig zeros;
  zeros.chip.set_prom({0, 0, 0, 0, 0, 0, 0}, false);
  Ms5837 z(zeros.bus, zeros.clock, {});
  EXPECT_EQ(z.init(), Status::kBadData);
  Ms5837Rig nack;
  nack.bus.fail_next(3, Status::kNack);
  Ms5837 n(nack.bus, nack.clock, {});
  EXPECT_EQ(n.init(), Status::kNack);
}

TEST(Ms5837Driver, NonBlockingConversionGivesDatasheetExample) {
  Ms5837Rig r;
  r.bus.set_recording(true);
  Ms5837 d(r.bus, r.clock, {});
  ASSERT_EQ(d.init(), Status::kOk);
  r.bus.clear_log();
  hal::DepthSample s;
  int calls = 0;
  // Loop at 1 kHz: OSR 4096 needs 9.04 ms per conversion → two conversions ≈ 19–20 calls.
  ASSERT_EQ(run_until_sample(r, d, s, 1'000'000, &calls), Status::kOk);
  EXPECT_GE(calls, 19);
  EXPECT_LE(calls, 21);
  EXPECT_EQ(r.chip.early_reads(), 0);
  EXPECT_EQ(d.zero_reads(), 0u);
  EXPECT_DOUBLE_EQ(s.pressure_pa, 399980.0);
  EXPECT_DOUBLE_EQ(s.temperature_c, 19.81);
  EXPECT_NEAR(s.depth_m, (399980.0 - 101325.0) / (997.0 * 9.80665), 1e-9);
  EXPECT_TRUE(s.valid);
  // The loop never waited: every call did at most one command or one ADC read + one command.
  for (const auto& t : r.bus.log()) EXPECT_LE(t.tx.size(), 1u);
  EXPECT_EQ(r.bus.log()[0].tx[0], 0x48);  // D1 OSR 4096
}

TEST(Ms5837Driver, ZeroReadIsCountedAndNeverUsed) {
  Ms5837Rig r;
  Ms5837 d(r.bus, r.clock, {});
  ASSERT_EQ(d.init(), Status::kOk);
  r.chip.force_zero_reads(1);
  hal::DepthSample s;
  ASSERT_EQ(run_until_sample(r, d, s, 1'000'000), Status::kOk);
  EXPECT_EQ(d.zero_reads(), 1u);
  EXPECT_EQ(s.pressure_pa, 399980.0);  // the sample after the restart is the real one
  EXPECT_GE(r.chip.conversions(), 3);
}

TEST(Ms5837Driver, FollowsEnvironmentAndSurfaceCalibration) {
  Ms5837Rig r;
  drivers::Ms5837Config cfg;
  cfg.osr = drivers::Ms5837Osr::k1024;
  cfg.fluid_density_kgpm3 = 1029.0;
  Ms5837 d(r.bus, r.clock, cfg);
  ASSERT_EQ(d.init(), Status::kOk);
  r.chip.set_environment(101325.0, 12.0);
  hal::DepthSample s;
  ASSERT_EQ(run_until_sample(r, d, s, 500'000), Status::kOk);
  EXPECT_NEAR(s.pressure_pa, 101325.0, 20.0);  // 0.1 mbar resolution, inverse rounding
  EXPECT_NEAR(s.temperature_c, 12.0, 0.02);
  ASSERT_EQ(d.calibrate_surface(), Status::kOk);
  const double depth = 10.0;
  r.chip.set_environment(101325.0 + 1029.0 * 9.80665 * depth, 8.0);
  ASSERT_EQ(run_until_sample(r, d, s, 500'000), Status::kOk);
  EXPECT_NEAR(s.depth_m, depth, 0.005);
  EXPECT_NEAR(s.temperature_c, 8.0, 0.02);
}

TEST(Ms5837Driver, BusErrorMidConversionRestarts) {
  Ms5837Rig r;
  Ms5837 d(r.bus, r.clock, {});
  ASSERT_EQ(d.init(), Status::kOk);
  hal::DepthSample s;
  EXPECT_EQ(d.read(s), Status::kNotReady);  // D1 started
  r.clock.advance_ns(10'000'000);
  r.bus.fail_next(1, Status::kTimeout);
  EXPECT_EQ(d.read(s), Status::kTimeout);
  EXPECT_EQ(d.bus_errors(), 1u);
  ASSERT_EQ(run_until_sample(r, d, s, 1'000'000), Status::kOk);
  EXPECT_EQ(s.pressure_pa, 399980.0);
}

TEST(Ms5837Fuzz, RandomAdcAndPromNeverNonFinite) {
  std::mt19937_64 rng(1234);
  std::uniform_int_distribution<uint32_t> adc(0, 0xFFFFFF);
  std::uniform_int_distribution<uint32_t> word(0, 0xFFFF);
  for (int i = 0; i < 200000; ++i) {
    Ms5837Prom p;
    for (auto& w : p) w = static_cast<uint16_t>(word(rng));
    const auto r = drivers::ms5837_compensate(i % 2 ? p : kExample, adc(rng), adc(rng));
    // Integer path: no UB (UBSan in the asan preset) and bounded results.
    EXPECT_LT(std::abs(static_cast<double>(r.temp)), 1e9);
    (void)drivers::ms5837_crc4(p);
  }
  // Driver end to end with random raw ADC values: either a finite valid sample or kBadData, never a NaN.
  Ms5837Rig r;
  Ms5837 d(r.bus, r.clock, {});
  ASSERT_EQ(d.init(), Status::kOk);
  for (int i = 0; i < 300; ++i) {
    r.chip.set_raw(adc(rng), adc(rng));
    hal::DepthSample s;
    const Status st = run_until_sample(r, d, s, 1'000'000);
    ASSERT_TRUE(st == Status::kOk || st == Status::kBadData) << hal::to_string(st);
    EXPECT_TRUE(std::isfinite(s.pressure_pa) && std::isfinite(s.depth_m) && std::isfinite(s.temperature_c));
    if (st == Status::kBadData) {
      EXPECT_FALSE(s.valid);
    }
  }
}

}  // namespace
