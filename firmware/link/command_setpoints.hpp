#pragma once
/// The topside's set-point as a firmware::SetpointSource: the latest `setpoint` message from the command
/// channel.
#include "firmware/link/command_channel.hpp"
#include "firmware/loop/setpoint_source.hpp"

namespace firmware::link {

class CommandSetpoints final : public firmware::SetpointSource {
 public:
  explicit CommandSetpoints(const CommandMailbox& mailbox) noexcept : mailbox_(mailbox) {}
  /// False until the first set-point arrived; afterwards the latest one (η_d, ν_d; ν̇_d zero). If the writer
  /// kept the seqlock busy for every retry, the previous copy is returned.
  bool setpoint_at(double t_s, const control::VehicleState& state, control::Setpoint& out) noexcept override;

 private:
  const CommandMailbox& mailbox_;
  bool have_ = false;
  CommandMailbox::SetpointMsg last_{};
};

}  // namespace firmware::link
