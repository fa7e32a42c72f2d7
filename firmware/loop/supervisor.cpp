#include "firmware/loop/supervisor.hpp"

namespace firmware {

namespace {
using S = SupervisorState;
using E = SupervisorEvent;
constexpr SupervisorEffects kNone{};
constexpr SupervisorEffects kArmed{.armed_event = true, .rearm_detectors = true};
constexpr SupervisorEffects kDisarmedByPilot{.disarmed_event = true, .disarm_outputs = true};
constexpr SupervisorEffects kClearedByPilot{.disarmed_event = true, .cleared_event = true, .disarm_outputs = true};
constexpr SupervisorEffects kFirstAction{.failsafe_event = true, .latch_pose = true};
constexpr SupervisorEffects kFirstDisarm{.failsafe_event = true, .latch_pose = true, .disarm_outputs = true};
constexpr SupervisorEffects kEscalate{.failsafe_event = true};
constexpr SupervisorEffects kEscalateToDisarm{.failsafe_event = true, .disarm_outputs = true};
}  // namespace

// clang-format off
const std::array<SupervisorTransition, 30> kSupervisorTable{{
    // Disarmed: arming starts flying; a failsafe cause is logged (arming checks refuse while it stands).
    {S::kDisarmed, E::kArm,            S::kArmed,            kArmed},
    {S::kDisarmed, E::kDisarm,         S::kDisarmed,         kNone},
    {S::kDisarmed, E::kWarn,           S::kDisarmed,         kNone},
    {S::kDisarmed, E::kHold,           S::kDisarmed,         kNone},
    {S::kDisarmed, E::kSurface,        S::kDisarmed,         kNone},
    {S::kDisarmed, E::kFailsafeDisarm, S::kDisarmed,         kNone},
    // Armed.
    {S::kArmed,    E::kArm,            S::kArmed,            kNone},
    {S::kArmed,    E::kDisarm,         S::kDisarmed,         kDisarmedByPilot},
    {S::kArmed,    E::kWarn,           S::kArmed,            kNone},
    {S::kArmed,    E::kHold,           S::kHold,             kFirstAction},
    {S::kArmed,    E::kSurface,        S::kSurface,          kFirstAction},
    {S::kArmed,    E::kFailsafeDisarm, S::kFailsafeDisarmed, kFirstDisarm},
    // Holding the pose latched when the failsafe began.
    {S::kHold,     E::kArm,            S::kHold,             kNone},
    {S::kHold,     E::kDisarm,         S::kDisarmed,         kClearedByPilot},
    {S::kHold,     E::kWarn,           S::kHold,             kNone},
    {S::kHold,     E::kHold,           S::kHold,             kNone},
    {S::kHold,     E::kSurface,        S::kSurface,          kEscalate},
    {S::kHold,     E::kFailsafeDisarm, S::kFailsafeDisarmed, kEscalateToDisarm},
    // Surfacing from the latched pose, level.
    {S::kSurface,  E::kArm,            S::kSurface,          kNone},
    {S::kSurface,  E::kDisarm,         S::kDisarmed,         kClearedByPilot},
    {S::kSurface,  E::kWarn,           S::kSurface,          kNone},
    {S::kSurface,  E::kHold,           S::kSurface,          kNone},
    {S::kSurface,  E::kSurface,        S::kSurface,          kNone},
    {S::kSurface,  E::kFailsafeDisarm, S::kFailsafeDisarmed, kEscalateToDisarm},
    // Disarmed by a failsafe: neutral until the pilot's disarm acknowledges it (then arming is possible).
    {S::kFailsafeDisarmed, E::kArm,            S::kFailsafeDisarmed, kNone},
    {S::kFailsafeDisarmed, E::kDisarm,         S::kDisarmed,         kClearedByPilot},
    {S::kFailsafeDisarmed, E::kWarn,           S::kFailsafeDisarmed, kNone},
    {S::kFailsafeDisarmed, E::kHold,           S::kFailsafeDisarmed, kNone},
    {S::kFailsafeDisarmed, E::kSurface,        S::kFailsafeDisarmed, kNone},
    {S::kFailsafeDisarmed, E::kFailsafeDisarm, S::kFailsafeDisarmed, kNone},
}};
// clang-format on

const SupervisorTransition& transition(SupervisorState s, SupervisorEvent e) noexcept {
  const auto i = static_cast<std::size_t>(s) * static_cast<std::size_t>(SupervisorEvent::kCount) +
                 static_cast<std::size_t>(e);
  return kSupervisorTable[i < kSupervisorTable.size() ? i : 0];
}

Mode mode_of(SupervisorState s) noexcept {
  return s == S::kDisarmed ? Mode::kDisarmed : s == S::kArmed ? Mode::kArmed : Mode::kFailsafe;
}

FailsafeAction action_of(SupervisorState s) noexcept {
  switch (s) {
    case S::kHold: return FailsafeAction::kHold;
    case S::kSurface: return FailsafeAction::kSurface;
    case S::kFailsafeDisarmed: return FailsafeAction::kDisarm;
    default: return FailsafeAction::kWarn;
  }
}

SupervisorEvent event_for(FailsafeAction a) noexcept {
  switch (a) {
    case FailsafeAction::kHold: return E::kHold;
    case FailsafeAction::kSurface: return E::kSurface;
    case FailsafeAction::kDisarm: return E::kFailsafeDisarm;
    case FailsafeAction::kWarn: break;
  }
  return E::kWarn;
}

const char* to_string(SupervisorState s) noexcept {
  switch (s) {
    case S::kDisarmed: return "disarmed";
    case S::kArmed: return "armed";
    case S::kHold: return "failsafe hold";
    case S::kSurface: return "failsafe surface";
    case S::kFailsafeDisarmed: return "failsafe disarm";
    case S::kCount: break;
  }
  return "unknown";
}

const char* to_string(SupervisorEvent e) noexcept {
  switch (e) {
    case E::kArm: return "arm";
    case E::kDisarm: return "disarm";
    case E::kWarn: return "cause (warn)";
    case E::kHold: return "cause (hold)";
    case E::kSurface: return "cause (surface)";
    case E::kFailsafeDisarm: return "cause (disarm)";
    case E::kCount: break;
  }
  return "unknown";
}

}  // namespace firmware
