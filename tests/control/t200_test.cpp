// The T200 table (control/thrusters/t200.hpp): Blue Robotics' published rows it is built from, its dead band
// and asymmetry, and the inverse the output stage uses.
#include "control/thrusters/t200.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace thrusters;

TEST(T200Table, FullThrustIsThePublishedFigureAtEachVoltage) {
  EXPECT_NEAR(t200_max_forward_n(12.0), 3.71 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_max_forward_n(16.0), 5.25 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_max_forward_n(20.0), 6.72 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_max_reverse_n(12.0), 2.92 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_reference_thrust_n(), 6.72 * kKgfN, 1e-9);
  // The sheets' largest force on each side: 10 V 2.93 / 2.31 kgf, 14 V 4.53 (at 1896 µs) / 3.52, 18 V 6.02
  // / 4.59.
  EXPECT_NEAR(t200_max_forward_n(10.0), 2.93 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_max_reverse_n(10.0), 2.31 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_max_forward_n(14.0), 4.53 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_max_reverse_n(14.0), 3.52 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_max_forward_n(18.0), 6.02 * kKgfN, 1e-9);
  EXPECT_NEAR(t200_max_reverse_n(18.0), 4.59 * kKgfN, 1e-9);
  // Between the sheets: linear in the voltage (14.8 V: 0.6 of 14 V + 0.4 of 16 V).
  EXPECT_NEAR(t200_max_forward_n(14.8), (0.6 * 4.53 + 0.4 * 5.25) * kKgfN, 1e-9);
  // Reverse is weaker at every voltage; more voltage, more thrust.
  for (double v = 10.0; v < 20.0; v += 0.5) {
    EXPECT_LT(t200_max_reverse_n(v), 0.8 * t200_max_forward_n(v)) << v;
    EXPECT_GT(t200_max_forward_n(v + 0.5), t200_max_forward_n(v)) << v;
  }
  // Outside 10…20 V the end columns hold.
  EXPECT_DOUBLE_EQ(t200_max_forward_n(25.0), t200_max_forward_n(20.0));
  EXPECT_DOUBLE_EQ(t200_max_forward_n(3.0), t200_max_forward_n(10.0));
}

TEST(T200Table, DeadBandGivesNoThrustAndNoCurrent) {
  // The published dead band narrows with the voltage: zero rows 1460…1540 µs at 10 V, 1476…1528 µs at 20 V.
  struct Band {
    double v, lo_us, hi_us;
  };
  for (const Band& b : {Band{10.0, 1460.0, 1540.0}, Band{14.0, 1468.0, 1532.0}, Band{20.0, 1476.0, 1528.0}}) {
    for (double us = b.lo_us; us <= b.hi_us; us += 1.0) {
      EXPECT_EQ(t200_thrust_n(us, b.v), 0.0) << b.v << " " << us;
      EXPECT_EQ(t200_current_a(us, b.v), 0.0) << b.v << " " << us;
    }
    EXPECT_GT(t200_thrust_n(b.hi_us + 4.0, b.v), 0.0) << b.v;
    EXPECT_LT(t200_thrust_n(b.lo_us - 4.0, b.v), 0.0) << b.v;
  }
  // Between sheets only where both are zero: at 14.8 V (14 and 16 V) 1472…1528 µs.
  EXPECT_EQ(t200_thrust_n(1472.0, 14.8), 0.0);
  EXPECT_EQ(t200_thrust_n(1528.0, 14.8), 0.0);
  EXPECT_LT(t200_thrust_n(1468.0, 14.8), 0.0);
  EXPECT_GT(t200_thrust_n(1532.0, 14.8), 0.0);
}

TEST(T200Table, GridPointsAreThePublishedRows) {
  // A few rows of the spreadsheet, force and current, at their own voltage (no interpolation on the grid).
  struct Row {
    double v, us, kgf, amps;
  };
  for (const Row& r :
       {Row{10.0, 1700.0, 0.98, 2.7},  // force lifted from the published 0.97 (monotone)
        Row{12.0, 1300.0, -1.02, 3.3}, Row{14.0, 1800.0, 2.99, 10.6}, Row{14.0, 1100.0, -3.52, 20.71},
        Row{16.0, 1600.0, 0.60, 0.8}, Row{16.0, 1900.0, 5.25, 23.83}, Row{18.0, 1400.0, -0.53, 0.8},
        Row{20.0, 1532.0, 0.06, 0.05}, Row{20.0, 1100.0, -5.04, 32.17}}) {
    EXPECT_NEAR(t200_thrust_n(r.us, r.v), r.kgf * kKgfN, 1e-9) << r.v << " " << r.us;
    EXPECT_NEAR(t200_current_a(r.us, r.v), r.amps, 1e-12) << r.v << " " << r.us;
  }
  // Between grid points the table is linear in the pulse: 1802 µs at 16 V is halfway from 3.42 to 3.51 kgf.
  EXPECT_NEAR(t200_thrust_n(1802.0, 16.0), 0.5 * (3.42 + 3.51) * kKgfN, 1e-9);
}

TEST(T200Table, ThrustIsMonotoneAndCurrentGrowsWithThrust) {
  for (double v : {10.0, 12.0, 14.8, 17.3, 20.0}) {
    double last = -1e9;
    for (double us = 1100.0; us <= 1900.0; us += 1.0) {
      const double f = t200_thrust_n(us, v);
      EXPECT_GE(f, last) << v << " " << us;
      last = f;
    }
  }
  // Steeper than linear away from the dead band: half the pulse offset gives well under half the thrust.
  EXPECT_LT(t200_thrust_n(1700.0, 16.0) / t200_max_forward_n(16.0), 0.4);
  // Several amps per thruster near full throttle, none of it negative.
  EXPECT_GT(t200_current_a(1900.0, 16.0), 15.0);
  EXPECT_GT(t200_current_a(1100.0, 16.0), 15.0);
  EXPECT_LT(t200_current_a(1600.0, 16.0), 2.0);
  for (double us = 1100.0; us <= 1900.0; us += 2.0) EXPECT_GE(t200_current_a(us, 14.8), 0.0) << us;
}

TEST(T200Table, InverseIsExactOnTheTableAtAnyVoltage) {
  double worst = 0.0;
  for (double v : {10.0, 11.3, 14.8, 16.0, 18.7, 20.0}) {
    for (double frac = -1.0; frac <= 1.0; frac += 0.01) {
      const double f = frac * (frac > 0 ? t200_max_forward_n(v) : t200_max_reverse_n(v));
      if (f == 0.0) continue;
      const double us = t200_pulse_us(f, v);
      const double back = t200_thrust_n(us, v);
      worst = std::max(worst, std::abs(back - f));
      EXPECT_NEAR(back, f, 1e-9 * std::max(1.0, std::abs(f))) << v << " " << frac;
      // Beyond the dead band (its narrowest, at 20 V: zero rows 1476…1528 µs).
      EXPECT_TRUE(us > 1528.0 || us < 1476.0) << v << " " << frac << " " << us;
    }
  }
  std::printf("[ figure ] T200 inverse, worst |F(F^-1(f)) - f| over 10..20 V: %.3g N\n", worst);
}

TEST(T200Table, InverseSaturatesAndRefusesNonsense) {
  EXPECT_EQ(t200_pulse_us(0.0, 14.8), kT200NeutralUs);
  EXPECT_EQ(t200_pulse_us(std::nan(""), 14.8), kT200NeutralUs);
  EXPECT_EQ(t200_pulse_us(1e6, 14.8), kT200MaxUs);
  EXPECT_EQ(t200_pulse_us(-1e6, 14.8), kT200MinUs);
  EXPECT_EQ(t200_thrust_n(std::nan(""), 14.8), 0.0);
  EXPECT_TRUE(std::isfinite(t200_thrust_n(1700.0, std::nan(""))));
  ThrusterType t{};
  EXPECT_TRUE(parse_thruster_type("t200", t));
  EXPECT_EQ(t, ThrusterType::kT200);
  EXPECT_FALSE(parse_thruster_type("T200x", t));
  EXPECT_STREQ(to_string(ThrusterType::kLinear), "linear");
}

// The thruster model of a command (the plant's and identification's): the command's thrust within the
// capacity at the voltage, the table's end beyond it; linear: u · max thrust. Both clamp u to ±1.
TEST(T200Table, CommandThrustIsTheCommandWithinTheCapacityAndTheTablesEndBeyondIt) {
  using thrusters::ThrusterType;
  const double k = thrusters::t200_reference_thrust_n();
  for (double v : {10.0, 12.6, 14.8, 16.0, 19.3}) {
    SCOPED_TRACE(v);
    for (double u : {-0.9, -0.3, -0.01, 0.0, 0.004, 0.2, 0.5}) {
      if (u * k > thrusters::t200_max_forward_n(v) || -u * k > thrusters::t200_max_reverse_n(v)) continue;
      EXPECT_NEAR(thrusters::command_thrust_n(ThrusterType::kT200, u, k, v), u * k, 1e-9 * k) << u;
    }
    EXPECT_NEAR(thrusters::command_thrust_n(ThrusterType::kT200, 1.0, k, v), thrusters::t200_max_forward_n(v),
                1e-9);
    EXPECT_NEAR(thrusters::command_thrust_n(ThrusterType::kT200, -3.0, k, v),
                -thrusters::t200_max_reverse_n(v), 1e-9);
  }
  EXPECT_LT(thrusters::t200_max_forward_n(12.0), 0.7 * k);  // what a linear model would overstate there
  EXPECT_EQ(thrusters::command_thrust_n(ThrusterType::kLinear, 0.5, 40.0, 12.0), 20.0);
  EXPECT_EQ(thrusters::command_thrust_n(ThrusterType::kLinear, -2.0, 40.0, 12.0), -40.0);
  EXPECT_EQ(thrusters::command_thrust_n(ThrusterType::kLinear, std::nan(""), 40.0, 12.0), 0.0);
  EXPECT_EQ(thrusters::command_thrust_n(ThrusterType::kT200, std::nan(""), k, 12.0), 0.0);
  EXPECT_EQ(thrusters::command_pulse_us(0.0, k, 12.0), thrusters::kT200NeutralUs);
}

TEST(T200Table, RawCommandScalingSpansThePulseRange) {
  EXPECT_DOUBLE_EQ(raw_command_from_pulse_us(1900.0), 8191.0);
  EXPECT_DOUBLE_EQ(raw_command_from_pulse_us(1100.0), -8191.0);
  EXPECT_DOUBLE_EQ(pulse_us_from_raw_command(raw_command_from_pulse_us(1612.5)), 1612.5);
}

}  // namespace
