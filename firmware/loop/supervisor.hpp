#pragma once
/// The vehicle's arming and failsafe state machine, as data: a plain struct, the events that move it, and an
/// explicit table of every (state, event) pair with the next state and what the loop must do. transition() is
/// pure (a table look-up); Loop applies the effects (events, thrusters, the held pose). docs/failsafes.md
/// shows the same table; tests/firmware/supervisor_test.cpp checks every row.
#include <array>
#include <cstdint>

#include "firmware/loop/failsafe_config.hpp"

namespace firmware {

enum class Mode : uint8_t { kDisarmed = 0, kArmed = 1, kFailsafe = 2 };
[[nodiscard]] const char* to_string(Mode m) noexcept;

/// Where the vehicle is: disarmed, armed, or failing safe with one action (hold, surface, disarm).
enum class SupervisorState : uint8_t { kDisarmed, kArmed, kHold, kSurface, kFailsafeDisarmed, kCount };
[[nodiscard]] const char* to_string(SupervisorState s) noexcept;
[[nodiscard]] Mode mode_of(SupervisorState s) noexcept;
/// The failsafe action in force (kWarn when none).
[[nodiscard]] FailsafeAction action_of(SupervisorState s) noexcept;

/// What happens to it: the pilot's arm (after the arming checks passed and the ESCs armed) and disarm, and a
/// failsafe cause raised with its configured action.
enum class SupervisorEvent : uint8_t { kArm, kDisarm, kWarn, kHold, kSurface, kFailsafeDisarm, kCount };
[[nodiscard]] const char* to_string(SupervisorEvent e) noexcept;
[[nodiscard]] SupervisorEvent event_for(FailsafeAction a) noexcept;

/// What the loop does on a transition.
struct SupervisorEffects {
  bool armed_event = false;      ///< log `armed`; the controller was reset and the ESCs armed before
  bool disarmed_event = false;   ///< log `disarmed`
  bool failsafe_event = false;   ///< log `failsafe` (a new or more severe action)
  bool cleared_event = false;    ///< log `failsafe_cleared` (the pilot's disarm ended an action)
  bool latch_pose = false;       ///< hold/surface from the pose of this moment
  bool disarm_outputs = false;   ///< thrusters neutral and ESCs disarmed
  bool rearm_detectors = false;  ///< edge-triggered causes (depth limit, crash, link) judged afresh
};

struct SupervisorTransition {
  SupervisorState from;
  SupervisorEvent event;
  SupervisorState to;
  SupervisorEffects effects;
};

/// Every (state, event) pair once, in state-major order: the most severe action wins (disarm > surface > hold
/// > warn), a failsafe raised while disarmed is only logged, and only the pilot's disarm ends an action.
extern const std::array<SupervisorTransition, static_cast<std::size_t>(SupervisorState::kCount) *
                                                  static_cast<std::size_t>(SupervisorEvent::kCount)>
    kSupervisorTable;

[[nodiscard]] const SupervisorTransition& transition(SupervisorState s, SupervisorEvent e) noexcept;

}  // namespace firmware
