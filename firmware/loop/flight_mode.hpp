#pragma once
/// The vehicle's one flight-mode machine (docs/pilot.md, "Flight modes"): the MAVLink pilot (SET_MODE,
/// MAV_CMD_DO_SET_MODE, stick buttons) and the command channel (`mode` messages) request modes of the same
/// table from the same FlightModes; ModeSetpoints turns the current mode into the loop's set-point. Failsafe
/// actions are the supervisor's (supervisor.hpp) and override whatever the mode asks for. Loop thread only,
/// allocation-free.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "control/types.hpp"
#include "firmware/loop/setpoint_source.hpp"

namespace firmware {

enum class FlightMode : uint8_t { kManual, kStabilize, kDepthHold, kPositionHold, kGuided, kAuto, kSurface };

/// What a mode needs before it may be entered.
enum ModeNeeds : uint8_t {
  kNeedsNothing = 0,
  kNeedsSticks = 1u << 0,    ///< a pilot's sticks (the MAVLink link)
  kNeedsPosition = 1u << 1,  ///< a DVL on board and a valid horizontal position now
  kNeedsMission = 1u << 2,   ///< a mission (rov-sim: the scenario's timeline; rov-fw has none)
};

/// One row per mode. custom_mode follows ArduSub's numbers (MANUAL 19, STABILIZE 0, ALT_HOLD 2, POSHOLD 16,
/// GUIDED 4, AUTO 3, SURFACE 9) so the numbers a BlueROV2 pilot and a ground station know keep their meaning.
struct FlightModeInfo {
  FlightMode mode;
  const char* name;  ///< the name on the command channel, in STATUSTEXT and in the run summary
  uint32_t custom_mode;
  uint8_t needs;  ///< ModeNeeds
};
inline constexpr std::array<FlightModeInfo, 7> kFlightModes{{
    {FlightMode::kManual, "manual", 19, kNeedsSticks},
    {FlightMode::kStabilize, "stabilize", 0, kNeedsSticks},
    {FlightMode::kDepthHold, "depth_hold", 2, kNeedsSticks},
    {FlightMode::kPositionHold, "position_hold", 16, kNeedsSticks | kNeedsPosition},
    {FlightMode::kGuided, "guided", 4, kNeedsNothing},
    {FlightMode::kAuto, "auto", 3, kNeedsMission},
    {FlightMode::kSurface, "surface", 9, kNeedsNothing},
}};

[[nodiscard]] const FlightModeInfo& info(FlightMode m) noexcept;
[[nodiscard]] const char* flight_mode_name(FlightMode m) noexcept;
[[nodiscard]] uint32_t custom_mode(FlightMode m) noexcept;
[[nodiscard]] bool flight_mode_from_custom(uint32_t custom, FlightMode& out) noexcept;
[[nodiscard]] bool flight_mode_from_name(std::string_view name, FlightMode& out) noexcept;

/// What the vehicle has, fixed at start-up.
struct ModeRules {
  bool sticks = false;       ///< a pilot link (MAVLink or a scripted pilot)
  bool dvl_present = false;  ///< a DVL on the board
  bool mission = false;      ///< a mission to fly in auto
};

/// The transition function: may `to` be entered now? nullptr: yes; otherwise why not (fits a STATUSTEXT).
/// Every mode may be left for any other; re-requesting the current mode is accepted and changes nothing.
[[nodiscard]] const char* mode_refusal(FlightMode to, const ModeRules& rules, bool xy_valid) noexcept;

class FlightModes {
 public:
  FlightModes(const ModeRules& rules, FlightMode initial) noexcept : rules_(rules), mode_(initial) {}

  /// Enter `m` (nullptr), or stay and say why not. xy_valid: the estimate's horizontal position now.
  const char* request(FlightMode m, bool xy_valid) noexcept;
  [[nodiscard]] FlightMode mode() const noexcept { return mode_; }
  /// Counts mode entries (starts at 1: the initial mode is entered at start-up). A consumer that latches
  /// something at mode entry compares it with the count it saw last.
  [[nodiscard]] uint32_t entries() const noexcept { return entries_; }
  [[nodiscard]] uint32_t refusals() const noexcept { return refusals_; }
  [[nodiscard]] const ModeRules& rules() const noexcept { return rules_; }

 private:
  ModeRules rules_;
  FlightMode mode_;
  uint32_t entries_ = 1;
  uint32_t refusals_ = 0;
};

/// The loop's set-point source for the current mode:
///   manual, stabilize, depth_hold, position_hold — `pilot` (the sticks: pilot.hpp)
///   guided  — `guided` (MAVLink position/attitude targets, or the command channel's set-points)
///   auto    — `mission` (the scenario's timeline)
///   surface — z = 0, level, x/y/heading of the pose at mode entry (control::surface_setpoint)
/// A source that is absent or has no set-point yet gives the hold set-point of the pose at mode entry (or at
/// arming, when the mode was entered before).
class ModeSetpoints final : public SetpointSource {
 public:
  struct Sources {
    SetpointSource* pilot = nullptr;
    SetpointSource* guided = nullptr;
    SetpointSource* mission = nullptr;
  };
  ModeSetpoints(const FlightModes& modes, const Sources& sources) noexcept : modes_(modes), src_(sources) {}
  bool setpoint_at(double t_s, const control::VehicleState& state, control::Setpoint& out) noexcept override;
  /// To every source (each once).
  void capacity_changed(const control::Allocator& allocator) noexcept override;
  /// The free DoFs of the source that gave the last set-point (none for surface or the hold fallback).
  [[nodiscard]] uint8_t free_mask() const noexcept override { return flying_ ? flying_->free_mask() : 0; }
  /// While set (the owner sets it while the vehicle is disarmed), the entry pose follows the estimate, so a
  /// mode entered before arming holds the pose at arming, not a pose from before calibration.
  void follow_pose(bool on) noexcept { follow_ = on; }

 private:
  const FlightModes& modes_;
  Sources src_;
  bool follow_ = false;
  SetpointSource* flying_ = nullptr;  ///< the source of the last set-point
  uint32_t entry_seen_ = 0;
  control::Vec6 entry_eta_ = control::Vec6::Zero();
};

}  // namespace firmware
