#pragma once
/// Ziegler–Nichols tuning as the report does it, automated: P-only control, raise K_P until the loop
/// oscillates steadily (bisection on K_P between a stable and an unstable gain, judged by the growth of the
/// oscillation's swings), read the ultimate gain K_U and period T_U, apply the rules of the report's table.
/// Offline code.
#include <array>
#include <functional>
#include <string>

#include "control/tuning/response.hpp"

namespace control::tuning {

struct ZnRule {
  const char* name;  ///< key in JSON / `--rule`
  double kp, ki, kd;
};
inline constexpr int kZnRules = 7;

/// The seven rules of the report's table (K_I = K_P/T_i, K_D = K_P·T_d). "some_overshoot"/"no_overshoot" use
/// the Ziegler–Nichols K_D = K_U·T_U/9 and K_U·T_U/15 (the report typesets them as K_U/T_U).
[[nodiscard]] std::array<ZnRule, kZnRules> zn_rules(double ku, double tu) noexcept;

struct ZnSearchOptions {
  double kp_min = 1e-3;   ///< first gain tried (must give a stable loop)
  double kp_max = 1e6;    ///< no oscillation up to here: the search reports none
  double rel_tol = 1e-4;  ///< bisection stops when (k_hi − k_lo) ≤ rel_tol · k_hi
  double growth = 2.0;    ///< factor of the bracketing sweep
};

struct ZnResult {
  bool found = false;
  double ku = 0.0, tu_s = 0.0;
  double k_stable = 0.0, k_unstable = 0.0;  ///< the final bracket
  int experiments = 0;
  bool saturated = false;  ///< some experiment hit an actuator limit
  std::string reason;      ///< why nothing was found (empty when found)
  OscillationAnalysis at_ku{};
};

/// `experiment(kp)` runs one P-only closed loop from rest with a step and returns its output.
using Experiment = std::function<Response(double kp)>;

[[nodiscard]] ZnResult find_ultimate_gain(const Experiment& experiment, const ZnSearchOptions& o);

}  // namespace control::tuning
