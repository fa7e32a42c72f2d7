#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "control/lqr/care.hpp"
#include "control/lqr/linearize.hpp"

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

}  // namespace
}  // namespace control
