#pragma once
/// A SISO transfer function G(s) = num(s)/den(s) and the exact simulation of its P-only closed loop, for the
/// Ziegler–Nichols search. Offline design code: allocates, throws std::invalid_argument on a bad polynomial.
#include <Eigen/Core>
#include <vector>

#include "control/tuning/response.hpp"

namespace control::tuning {

/// State-space realisation ẋ = A x + B u, y = C x + D u.
struct StateSpace {
  Eigen::MatrixXd a, b, c;
  double d = 0.0;
};

class TransferFunction {
 public:
  /// Coefficients in descending powers of s: num = {1}, den = {1, 3, 3, 1} is 1/(s+1)³. Requires a non-zero
  /// leading denominator coefficient, deg num ≤ deg den, deg den ≥ 1 and finite coefficients.
  TransferFunction(std::vector<double> num, std::vector<double> den);

  [[nodiscard]] const std::vector<double>& num() const noexcept { return num_; }
  [[nodiscard]] const std::vector<double>& den() const noexcept { return den_; }
  /// Controllable canonical form (den normalised to a monic polynomial).
  [[nodiscard]] const StateSpace& state_space() const noexcept { return ss_; }

 private:
  std::vector<double> num_, den_;
  StateSpace ss_;
};

struct TfExperimentOptions {
  double dt_s = 1e-3;             ///< sample spacing of the recorded output (the loop itself is continuous)
  double duration_s = 200.0;      ///< longest record
  double amplitude = 1.0;         ///< reference step r
  double divergence_bound = 1e6;  ///< stop when |y| > bound·|r|
};

/// Step response of the continuous loop u = K(r − y) around G, from rest. The closed loop is linear time
/// invariant, so sampling its exact discretisation loses nothing (no sample-and-hold is added to the loop).
[[nodiscard]] Response simulate_p_loop(const TransferFunction& g, double kp, const TfExperimentOptions& o);

}  // namespace control::tuning
