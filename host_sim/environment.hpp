#pragma once
/// Water and disturbances around the simulated vehicle (report: "Band Limited White Noise" on τ and a random
/// current of mean 0.25 m/s per axis, variance 0.01).
#include <cstdint>
#include <random>

#include "control/types.hpp"

namespace host_sim {

struct EnvironmentParams {
  control::Vec3 current_ned_mps = control::Vec3::Zero();  ///< constant part of the current (world frame)
  /// No current before this time (the vehicle calibrates on deck or in still water, then meets the current).
  double current_start_s = 0.0;
  /// Slowly varying part: first-order Gauss–Markov per axis (std dev, time constant).
  double current_gm_std_mps = 0.0;
  double current_gm_tau_s = 60.0;
  /// Random current like the report's Random Number block: every `random_current_sample_s` a new value per axis
  /// drawn from N(random_current_mean, random_current_variance), held until the next sample.
  bool random_current = false;
  control::Vec3 random_current_mean_mps = control::Vec3::Constant(0.25);
  double random_current_variance = 0.01;
  double random_current_sample_s = 0.1;
  /// Band-limited white noise on τ: samples of std `tau_noise_std` every `tau_noise_sample_s`, through a first-order
  /// low-pass at `tau_noise_cutoff_hz` (the report's 1 Hz filter).
  control::Vec6 tau_noise_std = control::Vec6::Zero();
  double tau_noise_sample_s = 0.01;
  double tau_noise_cutoff_hz = 1.0;
  uint64_t seed = 1;
};

class Environment {
 public:
  explicit Environment(const EnvironmentParams& p) noexcept;
  /// Advance by dt and return the current (NED) and disturbance wrench (body) for the next plant step.
  void advance(double dt_s) noexcept;
  [[nodiscard]] const control::Vec3& current_ned() const noexcept { return current_; }
  [[nodiscard]] const control::Wrench& disturbance() const noexcept { return tau_filtered_; }
  void set_constant_current(const control::Vec3& c) noexcept { p_.current_ned_mps = c; }
  [[nodiscard]] const EnvironmentParams& params() const noexcept { return p_; }

 private:
  EnvironmentParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  control::Vec3 gm_ = control::Vec3::Zero();
  control::Vec3 random_part_ = control::Vec3::Zero();
  double random_timer_s_ = 0.0;
  control::Wrench tau_sample_ = control::Wrench::Zero();
  control::Wrench tau_filtered_ = control::Wrench::Zero();
  double tau_timer_s_ = 0.0;
  control::Vec3 current_ = control::Vec3::Zero();
  double t_s_ = 0.0;
};

}  // namespace host_sim
