#include "control/lqr/lqr_design.hpp"

#include "control/linalg/decompositions.hpp"


namespace control {

LqrPointDesign design_lqr_point(const Model& m, double roll_rad, double pitch_rad, const LqrWeights& w) {
  LqrPointDesign d;
  d.roll_rad = roll_rad;
  d.pitch_rad = pitch_rad;
  Vec6 eta0 = Vec6::Zero();
  eta0(kRoll) = roll_rad;
  eta0(kPitch) = pitch_rad;
  d.lin = linearize_analytic(m, eta0);
  const Eigen::MatrixXd a = d.lin.a, b = d.lin.b;
  d.open_loop_poles = linalg::eigenvalues(a);
  d.lqr = solve_care(a, b, w.q, w.r);
  if (d.lqr.ok())
    d.closed_loop_poles = linalg::eigenvalues(a - b * d.lqr.k);
  d.lqi_requested = w.q_integral.size() > 0;
  if (d.lqi_requested) {
    Eigen::MatrixXd a_aug, b_aug;
    augment_integral(d.lin.a, d.lin.b, a_aug, b_aug);
    Eigen::MatrixXd q_aug = Eigen::MatrixXd::Zero(18, 18);
    if (w.q.rows() == 12 && w.q.cols() == 12) q_aug.topLeftCorner(12, 12) = w.q;
    if (w.q_integral.rows() == 6 && w.q_integral.cols() == 6) q_aug.bottomRightCorner(6, 6) = w.q_integral;
    d.lqi = solve_care(a_aug, b_aug, q_aug, w.r);
    if (d.lqi.ok())
      d.lqi_closed_loop_poles =
          linalg::eigenvalues(a_aug - b_aug * d.lqi.k);
  }
  return d;
}

LqrGains pack_gains(const std::vector<LqrPointDesign>& designs, const Vec6& integral_limit) {
  LqrGains g;
  g.integral_limit = integral_limit;
  g.has_lqi = !designs.empty();
  for (const auto& d : designs) {
    if (g.count >= kMaxLqrDesignPoints || !d.lqr.ok()) continue;
    auto& p = g.points[static_cast<std::size_t>(g.count++)];
    p.roll_rad = d.roll_rad;
    p.pitch_rad = d.pitch_rad;
    p.k = d.lqr.k;
    if (d.lqi.ok()) {
      p.k_lqi = d.lqi.k;
    } else {
      g.has_lqi = false;
    }
  }
  if (g.count == 0) g.has_lqi = false;
  return g;
}

}  // namespace control
