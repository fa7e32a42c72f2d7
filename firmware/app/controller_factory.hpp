#pragma once
/// Builds the controller a controller file names ([controller] type = pid_linear | pid_model_based | lqr |
/// lqi). Start-up only. LQR/LQI gains come from the gains file the controller file names ([controller]
/// gains_file, written by `rov-design lqr`), checked against the vehicle and controller files, the design's
/// W/B/added mass and closed-loop stability (config::load_flight_gains); without one they are designed here
/// (CARE solved before the loop) when the caller allows it. Nothing of the design or the checks runs in the
/// loop.
#include <memory>
#include <string>

#include "control/lqr/lqr_gains.hpp"
#include "control/vehicle_params.hpp"
#include "firmware/configio/lqr_config.hpp"
#include "firmware/loop/controller_slot.hpp"

namespace firmware {

struct BuiltController {
  std::unique_ptr<ControllerSlot> slot;
  std::string type;  ///< pid_linear | pid_model_based | lqr | lqi
  std::string file;
  /// LQR/LQI: true when the gains were designed here (no gains file), false when loaded from gains_file.
  /// PID: false (nothing is designed).
  bool designed_at_start = false;
  std::string gains_file;  ///< the gains file loaded (resolved path); empty when none was
};

/// Designs LQR/LQI gains at start from the controller file's weights: the simulator and the tools pass
/// kDesignAtStartAllowed (config::design_lqr_gains, lqr_design_config.hpp: the CARE, design library); the
/// vehicle passes kGainsFileRequired and flies only gains files made (and checked) offline.
using LqrDesigner = control::LqrGains (*)(const control::VehicleParams& model, const config::LqrConfig& cfg,
                                          const config::TomlDoc& doc);
inline constexpr LqrDesigner kGainsFileRequired = nullptr;

/// Loop rate the gains' sampled closed loop is checked at when the caller does not give its own.
inline constexpr double kDefaultLoopRateHz = 100.0;

/// `model`: the controller's own vehicle, loaded from `vehicle_file` (the plant may differ).
/// `designer` null (kGainsFileRequired): an LQR/LQI controller file without [controller] gains_file is
/// refused, naming the file and the rov-design command that makes one.
/// `loop_rate_hz`: the rate the controller runs at; LQR/LQI gains whose loop sampled at it is unstable are
/// refused. Throws config::ConfigError naming file and key.
[[nodiscard]] BuiltController make_controller(const std::string& controller_file,
                                              const control::VehicleParams& model,
                                              const std::string& vehicle_file,
                                              LqrDesigner designer,
                                              double loop_rate_hz = kDefaultLoopRateHz);

}  // namespace firmware
