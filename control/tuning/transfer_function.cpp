#include "control/tuning/transfer_function.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

#include "control/linalg/decompositions.hpp"

namespace control::tuning {

namespace {
std::vector<double> strip_leading_zeros(std::vector<double> p) {
  std::size_t k = 0;
  while (k + 1 < p.size() && p[k] == 0.0) ++k;
  p.erase(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(k));
  return p;
}
}  // namespace

TransferFunction::TransferFunction(std::vector<double> num, std::vector<double> den) {
  for (double v : num)
    if (!std::isfinite(v)) throw std::invalid_argument("numerator coefficients must be finite");
  for (double v : den)
    if (!std::isfinite(v)) throw std::invalid_argument("denominator coefficients must be finite");
  if (num.empty()) throw std::invalid_argument("numerator is empty");
  if (den.empty()) throw std::invalid_argument("denominator is empty");
  num_ = strip_leading_zeros(std::move(num));
  den_ = strip_leading_zeros(std::move(den));
  if (den_.front() == 0.0) throw std::invalid_argument("denominator is zero");
  if (den_.size() < 2)
    throw std::invalid_argument("denominator must have degree >= 1 (a pure gain has no K_U)");
  if (num_.size() > den_.size())
    throw std::invalid_argument("improper transfer function: degree of numerator " +
                                std::to_string(num_.size() - 1) + " > degree of denominator " +
                                std::to_string(den_.size() - 1));
  bool all_zero = true;
  for (double v : num_) all_zero = all_zero && v == 0.0;
  if (all_zero) throw std::invalid_argument("numerator is zero");

  const int n = static_cast<int>(den_.size()) - 1;
  const double a0 = den_.front();
  std::vector<double> a(den_.size()), b(den_.size(), 0.0);
  for (std::size_t i = 0; i < den_.size(); ++i) a[i] = den_[i] / a0;
  // Numerator padded to degree n: b[0] s^n + ... + b[n].
  for (std::size_t i = 0; i < num_.size(); ++i) b[den_.size() - num_.size() + i] = num_[i] / a0;
  ss_.a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) ss_.a(i, i + 1) = 1.0;
  for (int j = 0; j < n; ++j) ss_.a(n - 1, j) = -a[static_cast<std::size_t>(n - j)];
  ss_.b = Eigen::MatrixXd::Zero(n, 1);
  ss_.b(n - 1, 0) = 1.0;
  ss_.c = Eigen::MatrixXd::Zero(1, n);
  ss_.d = b[0];
  for (int j = 0; j < n; ++j) {
    const auto k = static_cast<std::size_t>(n - j);
    ss_.c(0, j) = b[k] - a[k] * b[0];
  }
}

Response simulate_p_loop(const TransferFunction& g, double kp, const TfExperimentOptions& o) {
  if (!(o.dt_s > 0.0) || !(o.duration_s > o.dt_s)) throw std::invalid_argument("dt and duration must be > 0");
  const StateSpace& ss = g.state_space();
  const double den = 1.0 + kp * ss.d;
  if (std::abs(den) < 1e-12) throw std::invalid_argument("1 + K·D = 0: the loop is algebraically ill-posed");
  // u = K(r − y), y = Cx + Du  ⇒  u = K(r − Cx)/(1 + KD).
  const Eigen::MatrixXd a_cl = ss.a - ss.b * (kp / den) * ss.c;
  const Eigen::MatrixXd b_cl = ss.b * (kp / den);
  const linalg::ZeroOrderHold zoh = linalg::zero_order_hold(a_cl, b_cl, o.dt_s);
  const Eigen::MatrixXd &phi = zoh.phi, &gamma = zoh.gamma;
  const Eigen::MatrixXd c_cl = ss.c * (1.0 / den);  // y = Cx + D K (r − Cx)/(1+KD) = Cx/(1+KD) + KD r/(1+KD)
  const double d_cl = kp * ss.d / den;

  Response r;
  r.dt_s = o.dt_s;
  const auto steps = static_cast<std::size_t>(o.duration_s / o.dt_s);
  r.y.reserve(steps + 1);
  // Both states allocated once: `x = phi * x + ...` would allocate a temporary on the heap at every step
  // (28 experiments of 200 000 steps for one K_U).
  Eigen::VectorXd x = Eigen::VectorXd::Zero(ss.a.rows()), x_next(ss.a.rows());
  const Eigen::VectorXd step_input = gamma.col(0) * o.amplitude;
  const double bound = o.divergence_bound * std::max(std::abs(o.amplitude), 1e-300);
  for (std::size_t k = 0; k <= steps; ++k) {
    const double y = c_cl.row(0).dot(x) + d_cl * o.amplitude;
    r.y.push_back(y);
    if (!std::isfinite(y) || std::abs(y) > bound) {
      r.diverged = true;
      break;
    }
    x_next.noalias() = phi * x;
    x_next += step_input;
    x.swap(x_next);
  }
  return r;
}

}  // namespace control::tuning
