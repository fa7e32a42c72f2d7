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
#include "firmware/loop/envelope.hpp"
#include "firmware/loop/flight_mode.hpp"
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

/// What the channel's state hook reports: written by the loop thread after each step, read by the channel
/// thread. Fields are independent atomics (a status line, not a consistent snapshot).
struct TopsideStatus {
  std::atomic<uint8_t> loop_mode{0};    ///< firmware::Mode
  std::atomic<uint8_t> failsafe{0};     ///< firmware::FailsafeAction, meaningful when loop_mode is kFailsafe
  std::atomic<uint8_t> flight_mode{0};  ///< FlightMode
  /// Why the last `mode` request was refused (a literal from mode_refusal); null once a request is accepted.
  std::atomic<const char*> mode_refusal{nullptr};
  std::atomic<uint8_t> refused_mode{0};  ///< FlightMode the refusal is about
  std::atomic<bool> ready{false};        ///< estimator calibrated (arming possible)
  std::array<std::atomic<double>, 6> eta{};
  std::atomic<double> t_s{0.0};
  /// The state line: {"state":"armed","failsafe":"none","mode":"guided","ready":true,"t":..,"eta":[..]},
  /// with "refused":"auto: no mission" after a refused mode request.
  std::size_t format(char* buf, std::size_t cap) const noexcept;
};

struct TopsideConfig {
  CommandChannelConfig channel{};
  /// Set-points outside it are refused in the reply ("reason":"envelope"), judged against the last published
  /// pose; the loop checks them again when it flies them.
  Envelope envelope{};
};

/// Owns the mailbox and the channel; drives the vehicle's FlightModes with the `mode` messages, and its
/// setpoints() (the latest `setpoint` message) are guided mode's. The loop is built with heartbeat_ns().
/// Order: construct, build the Loop, start(), then per step before_step()/after_step().
class Topside {
 public:
  /// clock: the loop's clock with the loop's time origin (an OffsetClock when the loop steps at t − t0).
  Topside(const TopsideConfig& cfg, hal::Clock& clock, FlightModes& modes);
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

  /// Loop thread, before Loop::step: arm/disarm/mode requests from the topside (the mode to FlightModes).
  void before_step(Loop& loop) noexcept;
  /// Loop thread, after Loop::step: the status for the state hook.
  void after_step(const Loop& loop, double t_s) noexcept;

 private:
  CommandMailbox mailbox_;
  CommandChannel channel_;
  CommandSetpoints setpoints_;
  FlightModes& modes_;
  TopsideStatus status_;
};

}  // namespace firmware::link
