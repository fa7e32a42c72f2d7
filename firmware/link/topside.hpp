#pragma once
/// The topside command channel wired to a Loop (rov-sim --command-port, rov-fw --command-port): the channel
/// thread fills a CommandMailbox; each loop step the loop thread takes arm/disarm/mode requests from it,
/// reads the set-point through TopsideSetpoints, and publishes a status snapshot the channel's state hook
/// reports. Nothing on the loop side locks or allocates.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "firmware/link/command_channel.hpp"
#include "firmware/link/command_setpoints.hpp"
#include "firmware/loop/loop.hpp"
#include "firmware/loop/setpoint_source.hpp"
#include "hal/clock.hpp"

namespace firmware::link {

/// The loop steps at t − t0 (its own time origin); the heartbeat must be stamped on that same time line, from
/// the channel thread. base.now_ns() must be callable from another thread (Linux clock, SimClock in real
/// time).
class OffsetClock final : public hal::Clock {
 public:
  OffsetClock(hal::Clock& base, int64_t origin_ns) noexcept : base_(base), origin_ns_(origin_ns) {}
  /// Before the channel thread starts (thread creation orders it before any read there).
  void set_origin_ns(int64_t origin_ns) noexcept { origin_ns_ = origin_ns; }
  [[nodiscard]] int64_t now_ns() noexcept override { return base_.now_ns() - origin_ns_; }
  void sleep_until_ns(int64_t t_ns) noexcept override { base_.sleep_until_ns(t_ns + origin_ns_); }

 private:
  hal::Clock& base_;
  int64_t origin_ns_;
};

/// Set-points by pilot mode (docs/command-channel.md, "Wiring"):
///   hold     — the topside's latest `setpoint`; before the first one, the pose when the mode was entered
///   scenario — the fallback source (rov-sim: the scenario timeline; rov-fw: none → the pose at mode entry)
///   surface  — z = 0, roll and pitch level, x/y/heading of the pose at mode entry
class TopsideSetpoints final : public SetpointSource {
 public:
  TopsideSetpoints(const CommandMailbox& mailbox, SetpointSource* fallback) noexcept
      : command_(mailbox), fallback_(fallback) {}
  /// Loop thread, between steps.
  void set_mode(PilotMode m) noexcept {
    mode_ = m;
    latch_ = true;
  }
  [[nodiscard]] PilotMode mode() const noexcept { return mode_; }
  bool setpoint_at(double t_s, const control::VehicleState& state, control::Setpoint& out) noexcept override;

 private:
  CommandSetpoints command_;
  SetpointSource* fallback_;
  PilotMode mode_ = PilotMode::kHold;
  bool latch_ = true;
  control::Vec6 entry_eta_ = control::Vec6::Zero();
};

/// What the channel's state hook reports: written by the loop thread after each step, read by the channel
/// thread. Fields are independent atomics (a status line, not a consistent snapshot).
struct TopsideStatus {
  std::atomic<uint8_t> loop_mode{0};   ///< firmware::Mode
  std::atomic<uint8_t> failsafe{0};    ///< firmware::FailsafeAction, meaningful when loop_mode is kFailsafe
  std::atomic<uint8_t> pilot_mode{0};  ///< PilotMode
  std::atomic<bool> ready{false};      ///< estimator calibrated (arming possible)
  std::array<std::atomic<double>, 6> eta{};
  std::atomic<double> t_s{0.0};
  /// The state line: {"state":"armed","failsafe":"none","mode":"hold","ready":true,"t":..,"eta":[..]}.
  std::size_t format(char* buf, std::size_t cap) const noexcept;
};

struct TopsideConfig {
  CommandChannelConfig channel{};
};

/// Owns the mailbox, the channel and the set-point source; the loop is built with setpoints() and
/// heartbeat_ns(). Order: construct, build the Loop, start(), then per step before_step()/after_step().
class Topside {
 public:
  /// clock: the loop's clock with the loop's time origin (an OffsetClock when the loop steps at t − t0).
  Topside(const TopsideConfig& cfg, hal::Clock& clock, SetpointSource* fallback);
  ~Topside() { stop(); }
  Topside(const Topside&) = delete;
  Topside& operator=(const Topside&) = delete;

  [[nodiscard]] SetpointSource& setpoints() noexcept { return setpoints_; }
  [[nodiscard]] const std::atomic<int64_t>* heartbeat_ns() const noexcept { return &mailbox_.heartbeat_ns; }
  [[nodiscard]] CommandChannel& channel() noexcept { return channel_; }

  /// Binds and starts the channel thread (throws std::runtime_error naming address:port on failure); the
  /// heartbeat counts from here.
  void start() { channel_.start(); }
  void stop() noexcept { channel_.stop(); }
  [[nodiscard]] uint16_t port() const noexcept { return channel_.port(); }

  /// Loop thread, before Loop::step: arm/disarm/mode requests from the topside.
  void before_step(Loop& loop) noexcept;
  /// Loop thread, after Loop::step: the status for the state hook.
  void after_step(const Loop& loop, double t_s) noexcept;

 private:
  CommandMailbox mailbox_;
  CommandChannel channel_;
  TopsideSetpoints setpoints_;
  TopsideStatus status_;
};

}  // namespace firmware::link
