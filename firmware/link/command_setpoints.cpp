#include "firmware/link/command_setpoints.hpp"

namespace firmware::link {

bool CommandSetpoints::setpoint_at(double, const control::VehicleState&, control::Setpoint& out) noexcept {
  CommandMailbox::SetpointMsg m;
  if (mailbox_.latest_setpoint(m)) {
    last_ = m;
    have_ = true;
  }
  if (!have_) return false;
  for (int i = 0; i < 6; ++i) {
    out.eta_d(i) = last_.eta_d[static_cast<std::size_t>(i)];
    out.nu_d(i) = last_.nu_d[static_cast<std::size_t>(i)];
  }
  out.nu_dot_d.setZero();
  return true;
}

}  // namespace firmware::link
