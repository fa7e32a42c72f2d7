#pragma once
/// Builds the controller a controller file names ([controller] type = pid_linear | pid_model_based | lqr | lqi).
/// Start-up only: LQR/LQI gains are designed here (CARE solved before the loop) unless the file names a gains
/// file; nothing of the design runs in the loop.
#include <memory>
#include <string>

#include "control/vehicle_params.hpp"
#include "firmware/loop/controller_slot.hpp"

namespace firmware {

struct BuiltController {
  std::unique_ptr<ControllerSlot> slot;
  std::string type;  ///< pid_linear | pid_model_based | lqr | lqi
  std::string file;
};

/// `model`: the controller's own vehicle (the plant may differ). Throws config::ConfigError naming file and key.
[[nodiscard]] BuiltController make_controller(const std::string& controller_file, const control::VehicleParams& model,
                                              const std::string& vehicle_file);

}  // namespace firmware
