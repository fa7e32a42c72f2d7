// Ziegler–Nichols: exact SISO simulation, oscillation detector, bisection, and the seven rules.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "control/linalg/decompositions.hpp"
#include "control/tuning/transfer_function.hpp"
#include "control/tuning/zn.hpp"

namespace {

using namespace control::tuning;

TEST(TransferFunction, CanonicalFormReproducesTheDcGainAndPoles) {
  const TransferFunction g({2.0, 1.0}, {1.0, 3.0, 3.0, 1.0});  // (2s + 1)/(s + 1)³
  const StateSpace& ss = g.state_space();
  // DC gain −C A⁻¹ B + D = 1.
  EXPECT_NEAR((-(ss.c * control::linalg::least_squares(ss.a, ss.b).x))(0, 0) + ss.d, 1.0, 1e-12);
  const Eigen::VectorXcd ev = control::linalg::eigenvalues(ss.a);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(ev(i) + 1.0), 0.0, 1e-4);
  EXPECT_THROW(TransferFunction({1, 0, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(TransferFunction({1}, {0, 0}), std::invalid_argument);
  EXPECT_THROW(TransferFunction({1}, {5}), std::invalid_argument);
  EXPECT_THROW(TransferFunction({0}, {1, 1}), std::invalid_argument);
}

TEST(TransferFunction, ExactDiscretisationMatchesTheAnalyticFirstOrderStep) {
  // K/(s+1) in a P loop with K = 3: y(t) = 0.75 (1 − e^{−4t}).
  const TransferFunction g({1.0}, {1.0, 1.0});
  TfExperimentOptions o;
  o.dt_s = 0.05;
  o.duration_s = 2.0;
  const Response r = simulate_p_loop(g, 3.0, o);
  for (std::size_t k = 0; k < r.y.size(); ++k) {
    const double t = static_cast<double>(k) * o.dt_s;
    EXPECT_NEAR(r.y[k], 0.75 * (1.0 - std::exp(-4.0 * t)), 1e-12) << t;
  }
}

TEST(Oscillation, DetectorClassifiesGrowingDecayingAndNone) {
  Response r;
  r.dt_s = 0.01;
  for (double sigma : {-0.05, 0.05}) {
    r.y.clear();
    for (int k = 0; k < 3000; ++k) {
      const double t = k * r.dt_s;
      r.y.push_back(1.0 + std::exp(sigma * t) * std::sin(2.0 * std::numbers::pi * t / 1.7 + 0.3));
    }
    const OscillationAnalysis a = analyse_oscillation(r);
    EXPECT_EQ(a.kind, sigma > 0 ? OscillationKind::kGrowing : OscillationKind::kDecaying);
    EXPECT_NEAR(a.period_s, 1.7, 1e-3);
    EXPECT_NEAR(a.growth_per_period, sigma * 1.7, 1e-3);
  }
  r.y.clear();
  for (int k = 0; k < 3000; ++k) r.y.push_back(1.0 - std::exp(-0.01 * k));
  EXPECT_EQ(analyse_oscillation(r).kind, OscillationKind::kNone);
}

TEST(ZieglerNichols, ThirdOrderLagHasKu8AndTu2PiOverSqrt3) {
  const TransferFunction g({1.0}, {1.0, 3.0, 3.0, 1.0});
  const TfExperimentOptions o;
  ZnSearchOptions so;
  const ZnResult r = find_ultimate_gain([&](double k) { return simulate_p_loop(g, k, o); }, so);
  ASSERT_TRUE(r.found) << r.reason;
  const double tu = 2.0 * std::numbers::pi / std::sqrt(3.0);
  EXPECT_NEAR(r.ku, 8.0, 0.01 * 8.0);
  EXPECT_NEAR(r.tu_s, tu, 0.01 * tu);
  // Much better than the 1 % of the acceptance in fact:
  EXPECT_NEAR(r.ku, 8.0, 2e-3);
  EXPECT_NEAR(r.tu_s, tu, 1e-3);
  EXPECT_LE(r.k_stable, 8.0 + 1e-9);  // the bisection may land on 8 exactly: marginal counts as stable
  EXPECT_GT(r.k_unstable, 8.0);
  EXPECT_LE(r.k_unstable - r.k_stable, 1e-4 * r.k_unstable);
  std::printf("K_U = %.6f, T_U = %.6f s (%d experiments)\n", r.ku, r.tu_s, r.experiments);
}

TEST(ZieglerNichols, RuleTableFollowsTheReportWithCorrectedOvershootDerivatives) {
  const double ku = 8.0, tu = 2.0 * std::numbers::pi / std::sqrt(3.0);
  const auto rules = zn_rules(ku, tu);
  auto find = [&](const char* n) {
    for (const ZnRule& r : rules)
      if (std::string(r.name) == n) return r;
    throw std::runtime_error(n);
  };
  // Each rule as K_P, T_i, T_d of the table: K_I = K_P/T_i, K_D = K_P T_d.
  struct Row {
    const char* name;
    double kp, ti, td;  // ti = 0: no I; td = 0: no D
  };
  const Row rows[] = {{"classic_pid", 0.6 * ku, tu / 2, tu / 8},
                      {"p", 0.5 * ku, 0, 0},
                      {"pi", 0.45 * ku, tu / 1.2, 0},
                      {"pd", 0.8 * ku, 0, tu / 8},
                      {"pessen_integration", 0.7 * ku, 2 * tu / 5, 3 * tu / 20},
                      {"some_overshoot", ku / 3, tu / 2, tu / 3},
                      {"no_overshoot", 0.2 * ku, tu / 2, tu / 3}};
  for (const Row& row : rows) {
    const ZnRule r = find(row.name);
    EXPECT_NEAR(r.kp, row.kp, 1e-12) << row.name;
    EXPECT_NEAR(r.ki, row.ti > 0 ? row.kp / row.ti : 0.0, 1e-12) << row.name;
    EXPECT_NEAR(r.kd, row.kp * row.td, 1e-12) << row.name;
  }
  // The classic rule with K_U = 8, T_U = 3.6276: K_P 4.8, K_I 2.6463, K_D 2.1766.
  EXPECT_NEAR(find("classic_pid").ki, 2.6463, 1e-4);
  EXPECT_NEAR(find("classic_pid").kd, 2.1766, 1e-4);
  EXPECT_NEAR(find("some_overshoot").kd, ku * tu / 9.0, 1e-12);  // not K_U/T_U as the report typesets it
  EXPECT_NEAR(find("no_overshoot").kd, ku * tu / 15.0, 1e-12);
}

TEST(ZieglerNichols, NoOscillationIsReportedNotInvented) {
  // 1/(s(s+1)): the P loop is stable for every gain (phase never reaches −180°).
  const TransferFunction g({1.0}, {1.0, 1.0, 0.0});
  TfExperimentOptions o;
  o.duration_s = 60.0;
  ZnSearchOptions so;
  so.kp_max = 1e3;
  const ZnResult r = find_ultimate_gain([&](double k) { return simulate_p_loop(g, k, o); }, so);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.ku, 0.0);
  EXPECT_NE(r.reason.find("no sustained oscillation"), std::string::npos) << r.reason;
  // An unstable plant that runs away without oscillating.
  const TransferFunction u({1.0}, {1.0, -1.0});
  const ZnResult ru = find_ultimate_gain([&](double k) { return simulate_p_loop(u, k, o); }, so);
  EXPECT_FALSE(ru.found);
  EXPECT_NE(ru.reason.find("diverges without oscillating"), std::string::npos) << ru.reason;
}

}  // namespace
