#pragma once
/// What `rov-design lqr` designs and the firmware loads (or compiles in): LQR and LQI gains at a few
/// roll/pitch design points. Fixed-size: a LqrGains value is copied into the controller at start and never
/// resized.
#include <array>
#include <limits>

#include "control/types.hpp"

namespace control {

using Mat6x12 = Eigen::Matrix<double, 6, 12>;
using Mat6x18 = Eigen::Matrix<double, 6, 18>;

/// Roll/pitch set-points far from zero need their own linearisation; eight points cover every use seen so
/// far.
inline constexpr int kMaxLqrDesignPoints = 8;

/// Gains designed about one operating point η₀ = [·, ·, ·, φ₀, θ₀, 0] (position and heading do not change the
/// model: position never enters it and heading is removed by expressing the position error in the set-point's
/// heading frame, see Lqr).
struct LqrDesignPoint {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  Mat6x12 k = Mat6x12::Zero();      ///< LQR: τ = τ_trim − K δx, δx = [δη; δν]
  Mat6x18 k_lqi = Mat6x18::Zero();  ///< LQI: τ = τ_trim − K [δη; δν; ξ], ξ = ∫δη dt
};

struct LqrGains {
  int count = 0;         ///< design points in use (1…kMaxLqrDesignPoints)
  bool has_lqi = false;  ///< k_lqi was designed
  std::array<LqrDesignPoint, kMaxLqrDesignPoints> points{};
  /// |ξᵢ| is clamped to this (m·s, rad·s): bounds what the integral can ask for after a long saturation.
  Vec6 integral_limit = Vec6::Constant(std::numeric_limits<double>::infinity());
};

}  // namespace control
