#include "firmware/loop/trajectory_setpoints.hpp"

#include "control/model/kinematics.hpp"

namespace firmware {

TrajectorySetpoints::TrajectorySetpoints(SetpointSource& inner,
                                         const control::TrajectoryLimits& limits) noexcept
    : inner_(inner) {
  (void)gen_.configure(limits);  // the caller checked the limits (limits_from_allocation gives valid ones)
}

bool TrajectorySetpoints::setpoint_at(double t_s, const control::VehicleState& state,
                                      control::Setpoint& out) noexcept {
  control::Setpoint in;
  if (!inner_.setpoint_at(t_s, state, in)) {
    started_ = false;
    return false;
  }
  if (!started_) {
    // Start where the vehicle is, moving as it moves: no jump in η_d or ν_d.
    const control::Vec6 eta_dot = control::jacobian(state.eta).j * state.nu;
    gen_.reset(state.eta, eta_dot.allFinite() ? eta_dot : control::Vec6::Zero());
    last_t_s_ = t_s;
    started_ = true;
    last_target_ = in.eta_d;
    gen_.set_target(in.eta_d);
  } else if (!(in.eta_d == last_target_)) {
    last_target_ = in.eta_d;
    gen_.set_target(in.eta_d);
  }
  out = gen_.step(t_s - last_t_s_);
  last_t_s_ = t_s;
  return true;
}

}  // namespace firmware
