#pragma once
/// The CAN segment of `rov-sim --devices can`: between the firmware's DroneCanEsc and the simulated ESC nodes
/// (host_sim::CanEscNode) that drive the plant. Either in memory (drivers::dronecan::MemoryCanSegment, the
/// default) or real SocketCAN: one raw socket per side on Linux interfaces (`--can-iface`,
/// `--can-esc-iface`).
///
/// Two sockets on one vcan interface see each other's frames: the CAN core loops every sent frame back to the
/// other sockets of the host (CAN_RAW_LOOPBACK, on by default), but not to the sender (CAN_RAW_RECV_OWN_MSGS,
/// off by default); kernel Documentation/networking/can.rst, "Local Loopback of Sent Frames" and "RAW socket
/// option CAN_RAW_LOOPBACK". So the firmware's socket reads the nodes' Status and the nodes' socket reads the
/// firmware's RawCommand, as on a bus with real ESCs; candump on the same interface sees both.
#include <cstdint>
#include <string>

#include "drivers/dronecan/memory_bus.hpp"
#include "hal/buses.hpp"
#include "host_sim/can_esc_node.hpp"
#include "platform/linux/socketcan.hpp"

namespace firmware {

struct SimCanIfaces {
  std::string firmware;   ///< interface of the firmware's DroneCanEsc; empty: the in-memory segment
  std::string esc_nodes;  ///< interface of the simulated ESC nodes; empty: the same as `firmware`
};

class SimCanSegment {
 public:
  /// Opens the sockets (start-up). Throws config::ConfigError naming the option and the interface when a
  /// socket cannot be opened (no such interface, kernel without CAN), or when only esc_nodes is given.
  explicit SimCanSegment(const SimCanIfaces& ifaces);
  SimCanSegment(const SimCanSegment&) = delete;
  SimCanSegment& operator=(const SimCanSegment&) = delete;

  [[nodiscard]] hal::CanBus& firmware_bus() noexcept;
  [[nodiscard]] hal::CanBus& node_bus() noexcept;
  [[nodiscard]] bool is_socketcan() const noexcept { return socketcan_; }

  /// Called right after the firmware sent a RawCommand: polls the nodes until that command arrived. In memory
  /// it is already there; through the kernel it normally is too (the loopback runs in the sender's send()),
  /// but is waited for, at most kDeliveryWaitNs of wall time, so that a fast-time run stays deterministic.
  /// After kGiveUpAfter commands in a row that never arrived (no node on the firmware's bus, e.g.
  /// `--can-esc-iface` on another interface) it stops waiting, so such a run does not crawl; one arriving
  /// command re-arms it.
  void deliver(host_sim::CanEscNode& node, int64_t now_ns) noexcept;

  static constexpr int64_t kDeliveryWaitNs = 20'000'000;
  static constexpr int kGiveUpAfter = 5;

  /// Socket counters (zero in memory), for reports.
  [[nodiscard]] const platform::linux_os::SocketCanCounters& firmware_counters() const noexcept {
    return firmware_socket_.counters();
  }
  [[nodiscard]] const platform::linux_os::SocketCanCounters& node_counters() const noexcept {
    return node_socket_.counters();
  }
  [[nodiscard]] uint32_t undelivered_commands() const noexcept { return undelivered_; }

 private:
  bool socketcan_ = false;
  drivers::dronecan::MemoryCanSegment memory_;
  platform::linux_os::SocketCan firmware_socket_, node_socket_;
  int missed_in_a_row_ = 0;
  uint32_t undelivered_ = 0;
};

}  // namespace firmware
