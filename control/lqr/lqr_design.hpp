#pragma once
/// Offline LQR/LQI design about roll/pitch operating points (used by `rov-design lqr`; allocates, never in
/// the loop).
#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "control/lqr/care.hpp"
#include "control/lqr/linearize.hpp"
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

/// The LQI plant: [A 0; C 0], [B; 0] with C = [I₆ 0] (integral of the pose error).
void augment_integral(const Mat12& a, const Mat12x6& b, Eigen::MatrixXd& a_aug, Eigen::MatrixXd& b_aug);

/// Linearise (closed form) at η₀ = [0 0 0 φ₀ θ₀ 0] and solve LQR (and LQI when requested).
[[nodiscard]] LqrPointDesign design_lqr_point(const Model& m, double roll_rad, double pitch_rad,
                                              const LqrWeights& w);

/// Stability of given gains at one design point, on the linearisation there (offline: checks loaded gains
/// before they are flown). Continuous: the eigenvalue of A − B·K with the largest real part. Sampled: the
/// eigenvalue of largest modulus of the loop as the firmware runs it at period T, τ computed from the state
/// at t_k and held until t_k + T (zero-order hold, discretised exactly: [A_d B_d; 0 I] = exp([A B; 0 0]·T));
/// for LQI the integral is advanced first, ξ_k = ξ_{k−1} + T·δη_k, then τ_k = −K_x δx_k − K_ξ ξ_k (as
/// Lqi::step).
struct ClosedLoopStability {
  std::complex<double> slowest_pole;  ///< continuous closed loop: the eigenvalue with the largest real part
  std::complex<double> largest_sampled_pole;  ///< sampled closed loop: the eigenvalue of largest modulus
  [[nodiscard]] double max_real_part() const noexcept { return slowest_pole.real(); }
  [[nodiscard]] double spectral_radius() const noexcept { return std::abs(largest_sampled_pole); }
};

/// LQR gains K (τ = −K δx) on the plant (A, B); period_s > 0.
[[nodiscard]] ClosedLoopStability lqr_closed_loop_stability(const Linearization& lin, const Mat6x12& k,
                                                            double period_s);
/// LQI gains [K_x K_ξ] on the plant (A, B) with the six pose integrals (augment_integral); period_s > 0.
[[nodiscard]] ClosedLoopStability lqi_closed_loop_stability(const Linearization& lin, const Mat6x18& k,
                                                            double period_s);

/// Pack successful designs into the fixed-size firmware gains (at most kMaxLqrDesignPoints).
[[nodiscard]] LqrGains pack_gains(const std::vector<LqrPointDesign>& designs, const Vec6& integral_limit);

}  // namespace control
