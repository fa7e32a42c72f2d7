#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "control/linalg/decompositions.hpp"
#include "control/model/model.hpp"

namespace control {
namespace {

Vec6 random_vec6(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  Vec6 v;
  for (int i = 0; i < 6; ++i) v(i) = d(rng);
  return v;
}

TEST(Model, MassMatrixIsSymmetricPositiveDefinite) {
  const Model m(bluerov2_heavy_defaults());
  EXPECT_LT((m.M() - m.M().transpose()).norm(), 1e-15);
  EXPECT_GT(control::linalg::symmetric_eigenvalues(m.M()).minCoeff(), 0.0);
  EXPECT_NEAR(m.M()(0, 0), 11.5 + 5.5, 1e-12);
  EXPECT_NEAR(m.M()(0, 4), 11.5 * 0.02, 1e-12);  // −m S(r_g) couples surge and pitch
  EXPECT_NEAR(m.M()(1, 3), -11.5 * 0.02, 1e-12);
  EXPECT_LT((m.M() * m.M_inv() - Mat6::Identity()).norm(), 1e-12);
}

TEST(Model, CoriolisMatricesAreSkewSymmetric) {
  const Model m(bluerov2_heavy_defaults());
  std::mt19937 rng(1);
  for (int i = 0; i < 500; ++i) {
    const Vec6 nu = random_vec6(rng, 2.0);
    const Vec6 x = random_vec6(rng, 1.0);
    EXPECT_LT((m.C_rb(nu) + m.C_rb(nu).transpose()).norm(), 1e-12);
    EXPECT_LT((m.C_a(nu) + m.C_a(nu).transpose()).norm(), 1e-12);
    EXPECT_NEAR(nu.dot(m.C_rb(nu) * nu), 0.0, 1e-10);
    EXPECT_NEAR(nu.dot(m.C_a(nu) * nu), 0.0, 1e-10);
    EXPECT_NEAR(x.dot(m.C_rb(nu) * x), 0.0, 1e-10);
  }
}

TEST(Model, DampingIsLinearPlusQuadratic) {
  const VehicleParams p = bluerov2_heavy_defaults();
  const Model m(p);
  Vec6 nu;
  nu << 0.5, -0.3, 0.2, 0.1, -0.4, 0.7;
  const Mat6 d = m.D(nu);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(d(i, i), p.linear_damping(i) + p.quadratic_damping(i) * std::abs(nu(i)), 1e-15);
    EXPECT_NEAR(m.damping_force(nu)(i), d(i, i) * nu(i), 1e-15);
  }
  Mat6 off = d;
  off.diagonal().setZero();
  EXPECT_EQ(off.norm(), 0.0);
}

TEST(Model, RestoringForcesAtRestAndTilted) {
  const VehicleParams p = bluerov2_heavy_defaults();
  const Model m(p);
  const Vec6 g0 = m.g(Vec6::Zero());
  // Level: net buoyancy 2 N pushes up (−z in NED): g = −(W−B) in heave, no moments.
  EXPECT_NEAR(g0(2), -(p.weight_n - p.buoyancy_n), 1e-12);
  EXPECT_NEAR(g0.head<2>().norm() + g0.tail<3>().norm(), 0.0, 1e-12);
  // Rolled: the CG below the CB makes a moment that opposes the roll (restoring term z_g W sin φ).
  Vec6 eta = Vec6::Zero();
  eta(3) = 0.3;
  EXPECT_NEAR(m.g(eta)(3), p.cg_m.z() * p.weight_n * std::sin(0.3), 1e-12);
  EXPECT_GT(m.g(eta)(3), 0.0);  // g is on the left side: ν̇ ∝ −g, so the roll rate is driven negative.
}

TEST(Model, ThrusterMatrixMatchesTheLayout) {
  const Model m(bluerov2_heavy_defaults());
  const Mat68& t = m.T();
  Vec6 col1;
  col1 << 0.7071068, -0.7071068, 0.0, 0.085 * 0.7071068, 0.085 * 0.7071068, -(0.156 + 0.111) * 0.7071068;
  EXPECT_LT((t.col(0) - col1).norm(), 1e-6);
  EXPECT_NEAR(t(3, 0), 0.060, 5e-4);
  EXPECT_NEAR(t(4, 0), 0.060, 5e-4);
  EXPECT_NEAR(t(5, 0), -0.189, 5e-4);
  // Vertical thrusters: 5 (0.12, 0.218, 0) pointing up (−z): column [0 0 −1 −0.218 0.12 0].
  Vec6 col5;
  col5 << 0, 0, -1, -0.218, 0.12, 0;
  EXPECT_LT((t.col(4) - col5).norm(), 1e-12);
  Vec6 col8;
  col8 << 0, 0, -1, 0.218, -0.12, 0;
  EXPECT_LT((t.col(7) - col8).norm(), 1e-12);
  EXPECT_GT(control::linalg::singular_values(t)(5), 0.1);
}

TEST(Model, CurrentIsRotatedIntoBody) {
  Vec6 eta = Vec6::Zero();
  eta(5) = std::numbers::pi / 2;  // heading east
  const Vec6 nu_c = Model::current_in_body(eta, Vec3(1.0, 0.0, 0.0));  // current flowing north
  EXPECT_NEAR(nu_c(0), 0.0, 1e-12);
  EXPECT_NEAR(nu_c(1), -1.0, 1e-12);  // north is to port when heading east
}

}  // namespace
}  // namespace control

namespace control {
namespace {
TEST(Model, FastPathsAgreeWithTheMatrixForms) {
  const Model m(bluerov2_heavy_defaults());
  std::mt19937 rng(9);
  for (int i = 0; i < 200; ++i) {
    const Vec6 nu = random_vec6(rng, 1.5), eta = random_vec6(rng, 1.2), tau = random_vec6(rng, 30.0);
    const Vec3 vc = random_vec6(rng, 0.5).head<3>();
    EXPECT_LT((coriolis_force(m.M_rb(), nu) - m.C_rb(nu) * nu).norm(), 1e-12);
    EXPECT_LT((coriolis_force(m.M_a(), nu) - m.C_a(nu) * nu).norm(), 1e-12);
    // The diagonal form skips only products with zero: the same values (±0 compare equal).
    const Vec6 diag = coriolis_force_diagonal(m.params().added_mass, nu), full = coriolis_force(m.M_a(), nu);
    for (int k = 0; k < 6; ++k) EXPECT_EQ(diag(k), full(k)) << "row " << k;
    const StateDerivative d = m.derivative(eta, nu, tau, vc);
    EXPECT_LT((d.nu_dot - m.nu_dot(eta, nu, tau, vc)).norm(), 1e-10);
    EXPECT_LT((d.eta_dot - jacobian(eta).j * nu).norm(), 1e-12);
  }
}
}  // namespace
}  // namespace control
