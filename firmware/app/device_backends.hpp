#pragma once
/// Which device implementations rov-sim puts behind the loop (`--devices`):
///   ideal — host_sim's SimImu/SimDepth/SimLeak/SimThrusters read and write the plant directly;
///   chips — the real drivers (Icm20602, Ms5837, LeakProbe, Pca9685 + EscPwm) on the register-level fakes of
///           host_sim/chips, the PCA9685 pulse widths decoded back into the plant's commands;
///   can   — the real DroneCanEsc over a CAN segment (in memory, or SocketCAN with SimCanIfaces: see
///           sim_can_segment.hpp) to host_sim::CanEscNode, whose received
///           RawCommand drives the plant (sensors stay ideal).
/// Feeding: the fakes are fed from the plant at each control step, at the moment the loop reads the device
/// (the same instant the ideal SimImu samples the plant), with the scenario's IMU/depth noise added to the
/// state that is fed — a noiseless chip would read identical frames at rest, which the IMU driver rightly
/// declares stuck. The DVL stays the simulated one in every mode.
#include <memory>
#include <random>
#include <string>

#include "control/vehicle_params.hpp"
#include "drivers/dronecan/esc.hpp"
#include "drivers/dronecan/memory_bus.hpp"
#include "firmware/app/sim_can_segment.hpp"
#include "firmware/configio/hardware_config.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/loop/loop.hpp"
#include "hal/clock.hpp"
#include "host_sim/can_esc_node.hpp"
#include "host_sim/chips/chip_backed_devices.hpp"
#include "host_sim/world.hpp"

namespace firmware {

enum class SimDevices : uint8_t { kIdeal, kChips, kCan };
[[nodiscard]] const char* to_string(SimDevices d) noexcept;
/// "ideal" | "chips" | "can"; anything else is a config::ConfigError naming `what` and the value.
[[nodiscard]] SimDevices parse_sim_devices(const std::string& value, const std::string& what = "--devices");

class DeviceBackend {
 public:
  /// Builds and initialises the backend's devices (chips: every driver's start-up against its fake; this
  /// advances the simulated time by the drivers' start-up waits). Throws std::runtime_error naming the device
  /// whose start-up failed.
  /// `hw`: chips are configured (addresses, PWM, ESC range, IMU axes, depth OSR, leak polarity, magnetometer chip)
  /// as this hardware file says, and the DroneCAN ESC driver and the simulated ESCs as its [hardware.dronecan]
  /// says; null: the Navigator's defaults, the scenario's magnetometer chip and the driver's default node.
  DeviceBackend(SimDevices kind, const config::Scenario& sc, host_sim::World& world, hal::Clock& clock,
                const control::VehicleParams& truth, const SimCanIfaces& can_ifaces = {},
                const config::HardwareConfig* hw = nullptr);
  ~DeviceBackend();
  DeviceBackend(const DeviceBackend&) = delete;
  DeviceBackend& operator=(const DeviceBackend&) = delete;

  /// ideal: leaves `dev` as built by the caller; chips: replaces thrusters, imu, depth, leak and (when the caller
  /// set one) mag; can: thrusters.
  void wire(LoopDevices& dev) noexcept;

  [[nodiscard]] SimDevices kind() const noexcept { return kind_; }
  /// For tests and reports; null when the backend is not that kind.
  [[nodiscard]] host_sim::chips::ChipBackedDevices* chips() noexcept;
  [[nodiscard]] drivers::dronecan::DroneCanEsc* can_esc() noexcept;
  [[nodiscard]] host_sim::CanEscNode* can_node() noexcept;

  struct Chips;
  struct Can;

 private:
  SimDevices kind_;
  std::unique_ptr<Chips> chips_;
  std::unique_ptr<Can> can_;
};

}  // namespace firmware
