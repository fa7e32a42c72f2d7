#pragma once
/// A SetpointSource that turns another source's set-points (steps) into smooth trajectories: each new η_d of
/// the inner source becomes the target of a control::TrajectoryGenerator, whose η_d(t), ν_d(t), ν̇_d(t) go to
/// the controller. Enabled in scenarios by `[setpoints] trajectory = true` (docs/config.md,
/// docs/trajectory.md). Allocation-free and noexcept in the loop; the generator lives inside this object (no
/// heap).
#include "control/trajectory/trajectory.hpp"
#include "firmware/loop/setpoint_source.hpp"

namespace firmware {

class TrajectorySetpoints final : public SetpointSource {
 public:
  TrajectorySetpoints(SetpointSource& inner, const control::TrajectoryLimits& limits) noexcept;
  /// The inner source's set-point as the target. The first call (and the first after the inner source had
  /// none) starts the trajectory at the present state; the inner ν_d / ν̇_d are replaced by the trajectory's.
  bool setpoint_at(double t_s, const control::VehicleState& state, control::Setpoint& out) noexcept override;
  [[nodiscard]] const control::TrajectoryGenerator& generator() const noexcept { return gen_; }

 private:
  SetpointSource& inner_;
  control::TrajectoryGenerator gen_;
  bool started_ = false;
  double last_t_s_ = 0.0;
  control::Vec6 last_target_ = control::Vec6::Zero();
};

}  // namespace firmware
