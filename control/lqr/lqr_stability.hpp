#pragma once
/// Closed-loop stability of given LQR/LQI gains on the vehicle's linearisation: what the flight program
/// checks a gains file against at load (start-up only: dynamic-size eigen-solves, never in the loop). No
/// design here: the CARE lives in lqr_design (rov_design), which the flight program does not link.
#include <Eigen/Dense>
#include <complex>

#include "control/lqr/linearize.hpp"
#include "control/lqr/lqr_gains.hpp"
#include "control/types.hpp"

namespace control {

/// The LQI plant: [A 0; C 0], [B; 0] with C = [I₆ 0] (integral of the pose error).
void augment_integral(const Mat12& a, const Mat12x6& b, Eigen::MatrixXd& a_aug, Eigen::MatrixXd& b_aug);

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

}  // namespace control
