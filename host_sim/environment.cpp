#include "host_sim/environment.hpp"

#include <cmath>
#include <numbers>

namespace host_sim {

Environment::Environment(const EnvironmentParams& p) noexcept : p_(p), rng_(p.seed) {
  if (p_.random_current) {
    for (int i = 0; i < 3; ++i)
      random_part_(i) = p_.random_current_mean_mps(i) + std::sqrt(p_.random_current_variance) * n01_(rng_);
  }
  current_ = p_.current_start_s > 0.0 ? control::Vec3::Zero() : control::Vec3(p_.current_ned_mps + random_part_);
}

void Environment::advance(double dt_s) noexcept {
  t_s_ += dt_s;
  if (p_.current_gm_std_mps > 0.0 && p_.current_gm_tau_s > 0.0) {
    // Exact discretisation of dx = −x/τ dt + σ√(2/τ) dW: stationary std σ.
    const double a = std::exp(-dt_s / p_.current_gm_tau_s);
    const double s = p_.current_gm_std_mps * std::sqrt(1.0 - a * a);
    for (int i = 0; i < 3; ++i) gm_(i) = a * gm_(i) + s * n01_(rng_);
  }
  if (p_.random_current) {
    random_timer_s_ += dt_s;
    if (random_timer_s_ >= p_.random_current_sample_s) {
      random_timer_s_ -= p_.random_current_sample_s;
      for (int i = 0; i < 3; ++i)
        random_part_(i) = p_.random_current_mean_mps(i) + std::sqrt(p_.random_current_variance) * n01_(rng_);
    }
  }
  current_ = t_s_ >= p_.current_start_s ? control::Vec3(p_.current_ned_mps + gm_ + random_part_) : control::Vec3::Zero();
  if (p_.tau_noise_std.squaredNorm() > 0.0) {
    tau_timer_s_ += dt_s;
    if (tau_timer_s_ >= p_.tau_noise_sample_s) {
      tau_timer_s_ -= p_.tau_noise_sample_s;
      for (int i = 0; i < 6; ++i) tau_sample_(i) = p_.tau_noise_std(i) * n01_(rng_);
    }
    const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * p_.tau_noise_cutoff_hz * dt_s);
    tau_filtered_ += alpha * (tau_sample_ - tau_filtered_);
  }
}

}  // namespace host_sim
