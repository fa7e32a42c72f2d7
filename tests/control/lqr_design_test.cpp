#include <gtest/gtest.h>

#include <cmath>

#include "control/linalg/decompositions.hpp"
#include "control/lqr/care.hpp"
#include "control/lqr/linearize.hpp"
#include "control/lqr/lqr_design.hpp"
#include "control/model/kinematics.hpp"

namespace control {
namespace {

// The report's vehicle for its LQR section: W = 110 N, B = 120 N, no added mass, linearised at the origin.
VehicleParams report_vehicle() {
  VehicleParams p = bluerov2_heavy_defaults();
  p.weight_n = 110.0;
  p.buoyancy_n = 120.0;
  p.added_mass.setZero();
  return p;
}

// The report's A and B ("Implementation", 1a), transcribed row by row.
Mat12 report_a() {
  Mat12 a = Mat12::Zero();
  a.topRightCorner<6, 6>().setIdentity();
  a(6, 4) = 1.1784, a(6, 6) = -0.3608, a(6, 10) = 0.0090;
  a(7, 3) = -1.1784, a(7, 7) = -0.5569, a(7, 9) = -0.0090;
  a(8, 8) = -0.4504;
  a(9, 3) = -15.4440, a(9, 7) = -0.8005, a(9, 9) = -0.4505;
  a(10, 4) = -15.4440, a(10, 6) = 0.5187, a(10, 10) = -0.4505;
  a(11, 11) = -0.4375;
  return a;
}
Mat12x6 report_b() {
  Mat12x6 b = Mat12x6::Zero();
  b(6, 0) = 0.0895, b(6, 4) = -0.1287;
  b(7, 1) = 0.0895, b(7, 3) = 0.1287;
  b(8, 2) = 0.0870;
  b(9, 1) = 0.1287, b(9, 3) = 6.4350;
  b(10, 0) = -0.1287, b(10, 4) = 6.4350;
  b(11, 5) = 6.2500;
  return b;
}
// The report's K for Q = I₁₂, R = 0.9·I₆ + 0.1·ones(6) (its column layout is garbled in the text; rows
// rebuilt from the printed column positions).
Eigen::Matrix<double, 6, 12> report_k() {
  Eigen::Matrix<double, 6, 12> k;
  k << 0.2257, 0.0466, -0.0694, -0.0395, 0.1086, -0.0778, 0.3981, 0.0775, -0.1335, -0.0820, -0.0690, -0.0835,
      -0.1061, 0.3582, -0.0989, -0.1746, -0.0732, -0.0777, -0.2105, 0.5498, -0.1950, -0.0917, -0.0869,
      -0.0844, -0.0841, 0.0426, 1.0110, -0.0416, -0.0681, -0.0769, -0.1525, 0.0686, 1.9685, -0.0807, -0.0832,
      -0.0822, -0.0616, -0.9758, -0.0392, 0.7201, -0.0528, -0.0415, -0.1152, -1.5787, -0.0741, 1.0806,
      -0.0440, -0.0449, 0.9717, 0.0209, 0.0057, -0.0482, 0.8252, -0.0402, 1.9287, 0.0292, 0.0182, -0.0403,
      1.1059, -0.0417, -0.0315, 0.0317, 0.0000, -0.0998, -0.0997, 1.0173, -0.0579, 0.0474, 0.0007, -0.0431,
      -0.0422, 1.0986;
  return k;
}

Mat6 report_r(double diag, double all) {
  return diag * Mat6::Identity() + all * Mat6::Ones();
}

TEST(LqrDesign, ReproducesReportAandB) {
  const Model m(report_vehicle());
  const Linearization l = linearize_analytic(m, Vec6::Zero());
  EXPECT_LT((l.a - report_a()).cwiseAbs().maxCoeff(), 1e-4) << "A =\n" << l.a;
  EXPECT_LT((l.b - report_b()).cwiseAbs().maxCoeff(), 1e-4) << "B =\n" << l.b;
}

TEST(LqrDesign, ReproducesReportK) {
  const Model m(report_vehicle());
  const Linearization l = linearize_analytic(m, Vec6::Zero());
  const CareResult c = solve_care(l.a, l.b, Mat12::Identity(), report_r(0.9, 0.1));
  ASSERT_TRUE(c.ok()) << c.message;
  const Eigen::MatrixXd dk = c.k - Eigen::MatrixXd(report_k());
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 12; ++j)
      EXPECT_NEAR(c.k(i, j), report_k()(i, j), 1e-4) << "K(" << i << "," << j << ")";
  EXPECT_LT(c.residual_rel, 1e-9);
}

TEST(LqrDesign, AnalyticAndNumericLinearisationAgree) {
  const Model m(bluerov2_heavy_defaults());  // added mass on, default W and B
  for (const Vec6& eta0 :
       {Vec6::Zero().eval(), (Vec6() << 1, -2, 3, 0.5, 0, 0).finished(),
        (Vec6() << 0, 0, 0, 0, -0.3, 0).finished(), (Vec6() << 0, 0, 0, 0.4, 0.6, 1.0).finished(),
        (Vec6() << 0, 0, 0, 1.571, 0, -2.5).finished()}) {
    const Linearization an = linearize_analytic(m, eta0), nu = linearize_numeric(m, eta0);
    EXPECT_LT((an.a - nu.a).cwiseAbs().maxCoeff(), 1e-6) << "eta0 " << eta0.transpose();
    EXPECT_LT((an.b - nu.b).cwiseAbs().maxCoeff(), 1e-6) << "eta0 " << eta0.transpose();
    // τ₀ holds the operating point: f(x₀, τ₀) = 0.
    Vec12 x0;
    x0 << eta0, Vec6::Zero();
    EXPECT_LT(state_derivative(m, x0, an.tau0).norm(), 1e-12);
  }
}

TEST(LqrDesign, HeadingDoesNotChangeTheDesign) {
  // A(ψ₀) = P A(0) Pᵀ, B(ψ₀) = P B(0) with P = diag(R_z(ψ₀), I): gains designed at ψ = 0 are exact at any
  // heading once the position error is expressed in the heading frame (what Lqr does).
  const Model m(bluerov2_heavy_defaults());
  const double psi = 1.1;
  Vec6 eta0 = Vec6::Zero();
  eta0(3) = 0.3;
  const Linearization l0 = linearize_analytic(m, eta0);
  eta0(5) = psi;
  const Linearization l1 = linearize_analytic(m, eta0);
  Mat12 pm = Mat12::Identity();
  pm.topLeftCorner<3, 3>() = rotation_zyx(0, 0, psi);
  EXPECT_LT((l1.a - pm * l0.a * pm.transpose()).norm(), 1e-12);
  EXPECT_LT((l1.b - pm * l0.b).norm(), 1e-12);
  const Mat12 q = Mat12::Identity();
  const CareResult c0 = solve_care(l0.a, l0.b, q, Mat6::Identity()),
                   c1 = solve_care(l1.a, l1.b, q, Mat6::Identity());
  ASSERT_TRUE(c0.ok() && c1.ok());
  EXPECT_LT((c1.k - c0.k * pm.transpose()).norm(), 1e-8);
}

struct Weights {
  const char* name;
  Mat12 q;
  Mat6 r;
};

TEST(LqrDesign, EveryReportWeightingSolvesAndStabilises) {
  const Model m(report_vehicle());
  const Linearization l = linearize_analytic(m, Vec6::Zero());
  const std::vector<Weights> all = {{"Q=I R=0.9I+0.1", Mat12::Identity(), report_r(0.9, 0.1)},
                                    {"Q=I R=1.9I+1.1", Mat12::Identity(), report_r(1.9, 1.1)},
                                    {"Q=I R=0.1I+0.01", Mat12::Identity(), report_r(0.1, 0.01)},
                                    {"Q=1000I R=1.2I+0.8", 1000.0 * Mat12::Identity(), report_r(1.2, 0.8)}};
  for (const auto& w : all) {
    const CareResult c = solve_care(l.a, l.b, w.q, w.r);
    ASSERT_TRUE(c.ok()) << w.name << ": " << c.message;
    EXPECT_LT(c.residual_rel, 1e-9) << w.name;
    EXPECT_LT(care_residual(l.a, l.b, w.q, w.r, c.s), 1e-9) << w.name;
    EXPECT_LT((c.s - c.s.transpose()).norm(), 1e-12 * c.s.norm()) << w.name;
    EXPECT_GT(control::linalg::symmetric_eigenvalues(c.s).minCoeff(), 0.0) << w.name;  // Q > 0 ⇒ S > 0
    EXPECT_LT((c.k - control::linalg::least_squares(w.r, l.b.transpose() * c.s).x).norm(), 1e-9 * c.k.norm())
        << w.name;
    EXPECT_LT(control::linalg::eigenvalues(l.a - l.b * c.k).real().maxCoeff(), 0.0) << w.name << ": closed loop not Hurwitz";
  }
}

TEST(LqrDesign, TheReportsPoleListDoesNotComeFromItsOwnMatrices) {
  // The report lists open-loop poles −0.2740 ± 4.3867i and closed-loop poles −3.2047 ± 3.1841i; eig(A) and
  // eig(A − BK) of its own A, B, K (reproduced above) are elsewhere. docs/ records the computed ones.
  const Model m(report_vehicle());
  const Linearization l = linearize_analytic(m, Vec6::Zero());
  const CareResult c = solve_care(l.a, l.b, Mat12::Identity(), report_r(0.9, 0.1));
  ASSERT_TRUE(c.ok());
  auto distance = [](const Eigen::VectorXcd& ev, std::complex<double> z) {
    double d = 1e300;
    for (Eigen::Index i = 0; i < ev.size(); ++i) d = std::min(d, std::abs(ev(i) - z));
    return d;
  };
  const Eigen::VectorXcd ol = control::linalg::eigenvalues(l.a);
  const Eigen::VectorXcd cl = control::linalg::eigenvalues(l.a - l.b * c.k);
  EXPECT_GT(distance(ol, {-0.2740, 4.3867}), 0.1);
  EXPECT_GT(distance(cl, {-3.2047, 3.1841}), 0.1);
  // What they are: (computed, rounded) −0.2556 ± 3.9203i open loop; −3.2388 ± 2.4765i closed loop.
  EXPECT_LT(distance(ol, {-0.255606, 3.92029}), 1e-4);
  EXPECT_LT(distance(cl, {-3.23875, 2.47652}), 1e-4);
  // Some of the report's closed-loop values do match (−6.3274 is not, −1.0104 and −0.2170 are).
  EXPECT_LT(distance(cl, {-1.0104, 0.0}), 1e-4);
  EXPECT_LT(distance(cl, {-0.2170, 0.0}), 1e-3);
}

TEST(LqrDesign, IllPosedProblemsAreRefused) {
  const Model m(report_vehicle());
  const Linearization l = linearize_analytic(m, Vec6::Zero());
  const Eigen::MatrixXd a = l.a, b = l.b;
  // No weight on x: the x integrator is a marginal mode the cost never sees.
  Mat12 q = Mat12::Identity();
  q(0, 0) = 0.0;
  EXPECT_EQ(solve_care(a, b, q, Mat6::Identity()).status, CareStatus::kNotDetectable);
  // No heave input: z is a marginal mode no input reaches.
  Eigen::MatrixXd b2 = b;
  b2.col(kHeave).setZero();
  const CareResult ns = solve_care(a, b2, Mat12::Identity(), Mat6::Identity());
  EXPECT_EQ(ns.status, CareStatus::kNotStabilizable);
  EXPECT_NE(ns.message.find("stabilisable"), std::string::npos);
  Mat6 r = Mat6::Identity();
  r(2, 2) = 0.0;
  EXPECT_EQ(solve_care(a, b, Mat12::Identity(), r).status, CareStatus::kRNotPositiveDefinite);
  r = Mat6::Identity();
  r(0, 1) = 0.3;
  EXPECT_EQ(solve_care(a, b, Mat12::Identity(), r).status, CareStatus::kRNotSymmetric);
  q = Mat12::Identity();
  q(3, 3) = -1.0;
  EXPECT_EQ(solve_care(a, b, q, Mat6::Identity()).status, CareStatus::kQNotPositiveSemidefinite);
  q = Mat12::Identity();
  q(1, 4) = 0.5;
  EXPECT_EQ(solve_care(a, b, q, Mat6::Identity()).status, CareStatus::kQNotSymmetric);
  EXPECT_EQ(solve_care(a, b.leftCols(5), Mat12::Identity(), Mat6::Identity()).status,
            CareStatus::kBadDimensions);
}

// PBH at a complex eigenvalue: an oscillator (λ = ±2i) beside a real unstable mode. Reached by the input or
// seen by the output only through the real mode, the oscillator is not stabilisable (not detectable); an input
// (output) on it makes it so.
TEST(LqrDesign, PbhTestsDecideAtComplexEigenvalues) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3, 3);
  a(0, 1) = 2.0;
  a(1, 0) = -2.0;
  a(2, 2) = 0.5;
  Eigen::MatrixXd b_real_only = Eigen::MatrixXd::Zero(3, 1), b_both = Eigen::MatrixXd::Zero(3, 2);
  b_real_only(2, 0) = 1.0;
  b_both(2, 0) = 1.0;
  b_both(1, 1) = 1.0;
  std::string why;
  EXPECT_FALSE(is_stabilizable(a, b_real_only, &why));
  EXPECT_NE(why.find("lambda = 0 + 2i"), std::string::npos) << why;
  EXPECT_TRUE(is_stabilizable(a, b_both));
  EXPECT_FALSE(is_detectable(a, b_real_only.transpose(), &why));
  EXPECT_NE(why.find("no weight in q"), std::string::npos) << why;
  EXPECT_TRUE(is_detectable(a, b_both.transpose()));
  // A stable oscillator needs neither.
  Eigen::MatrixXd damped = a;
  damped(0, 0) = damped(1, 1) = -0.1;
  EXPECT_TRUE(is_stabilizable(damped, b_real_only));
  EXPECT_TRUE(is_detectable(damped, b_real_only.transpose()));
}

TEST(LqrDesign, LyapunovSolverSolves) {
  Eigen::MatrixXd a(3, 3), c(3, 3);
  a << -1, 2, 0, 0, -3, 1, 0.5, 0, -2;
  c << 2, 0.1, 0, 0.1, 1, 0.3, 0, 0.3, 4;
  const Eigen::MatrixXd x = solve_lyapunov(a, c);
  EXPECT_LT((a.transpose() * x + x * a + c).norm(), 1e-12);
  // The LQI's size, a closed loop with lightly damped and well damped modes (eigenvalues −0.05 … −20).
  const int n = 18;
  Eigen::MatrixXd v = Eigen::MatrixXd::Identity(n, n), d = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    d(i, i) = -0.05 * std::pow(400.0, static_cast<double>(i) / (n - 1));
    for (int j = 0; j < n; ++j) v(i, j) += 0.3 * std::sin(1.0 + i * 7.0 + j * 3.0);
  }
  const Eigen::MatrixXd a18 = v * d * control::linalg::least_squares(v, Eigen::MatrixXd::Identity(n, n)).x;
  const Eigen::MatrixXd c18 = Eigen::MatrixXd::Identity(n, n) + v.transpose() * v;
  const Eigen::MatrixXd x18 = solve_lyapunov(a18, c18);
  EXPECT_LT((a18.transpose() * x18 + x18 * a18 + c18).norm(), 1e-9 * c18.norm());
  EXPECT_LT((x18 - x18.transpose()).norm(), 1e-12 * x18.norm());
  // An unstable A has no such solution from the sign function: NaN, not a wrong answer.
  Eigen::MatrixXd unstable = a;
  unstable(0, 0) = 1.0;
  EXPECT_FALSE(solve_lyapunov(unstable, c).allFinite());
}

TEST(LqrDesign, LqiAugmentationSolvesAndStabilises) {
  const Model m(bluerov2_heavy_defaults());
  LqrWeights w;
  w.q = Mat12::Identity() * 10.0;
  w.r = Mat6::Identity() * 0.01;
  w.q_integral = Mat6::Identity() * 2.0;
  for (double roll : {0.0, 0.785, 1.571}) {
    const LqrPointDesign d = design_lqr_point(m, roll, 0.0, w);
    ASSERT_TRUE(d.ok()) << d.lqr.message << d.lqi.message;
    EXPECT_LT(d.lqi.residual_rel, 1e-9);
    EXPECT_EQ(d.lqi.k.rows(), 6);
    EXPECT_EQ(d.lqi.k.cols(), 18);
    EXPECT_LT(d.lqi_closed_loop_poles.real().maxCoeff(), 0.0);
    EXPECT_LT(d.closed_loop_poles.real().maxCoeff(), 0.0);
  }
  // Without weight on the integral states they are undetectable marginal modes: refused.
  w.q_integral = Mat6::Zero();
  EXPECT_EQ(design_lqr_point(m, 0.0, 0.0, w).lqi.status, CareStatus::kNotDetectable);
}

}  // namespace
}  // namespace control
