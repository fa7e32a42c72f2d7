#pragma once
/// Offline LQR/LQI design about roll/pitch operating points (used by `rov-design lqr`; allocates, never in
/// the loop).
#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "control/lqr/care.hpp"
#include "control/lqr/linearize.hpp"
#include "control/lqr/lqr_stability.hpp"
#include "control/lqr/lqr_gains.hpp"

namespace control {

struct LqrWeights {
  Eigen::MatrixXd q;           ///< 12×12 state weight (x, y in the set-point heading frame)
  Eigen::MatrixXd r;           ///< 6×6 input weight
  Eigen::MatrixXd q_integral;  ///< 6×6 weight of ξ = ∫δη dt for LQI; empty: no LQI
};

struct LqrPointDesign {
  double roll_rad = 0.0, pitch_rad = 0.0;
  Linearization lin;
  CareResult lqr;
  CareResult lqi;  ///< status kOk only when q_integral was given and the design succeeded
  bool lqi_requested = false;
  Eigen::VectorXcd open_loop_poles, closed_loop_poles, lqi_closed_loop_poles;
  [[nodiscard]] bool ok() const noexcept { return lqr.ok() && (!lqi_requested || lqi.ok()); }
};

/// Linearise (closed form) at η₀ = [0 0 0 φ₀ θ₀ 0] and solve LQR (and LQI when requested).
[[nodiscard]] LqrPointDesign design_lqr_point(const Model& m, double roll_rad, double pitch_rad,
                                              const LqrWeights& w);

/// Pack successful designs into the fixed-size firmware gains (at most kMaxLqrDesignPoints).
[[nodiscard]] LqrGains pack_gains(const std::vector<LqrPointDesign>& designs, const Vec6& integral_limit);

}  // namespace control
