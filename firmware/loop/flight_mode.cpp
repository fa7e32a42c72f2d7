#include "firmware/loop/flight_mode.hpp"

namespace firmware {

const FlightModeInfo& info(FlightMode m) noexcept {
  for (const FlightModeInfo& i : kFlightModes)
    if (i.mode == m) return i;
  return kFlightModes[0];  // unreachable for a valid enumerator
}

const char* flight_mode_name(FlightMode m) noexcept {
  return info(m).name;
}
uint32_t custom_mode(FlightMode m) noexcept {
  return info(m).custom_mode;
}

bool flight_mode_from_custom(uint32_t custom, FlightMode& out) noexcept {
  for (const FlightModeInfo& i : kFlightModes) {
    if (i.custom_mode == custom) {
      out = i.mode;
      return true;
    }
  }
  return false;
}

bool flight_mode_from_name(std::string_view name, FlightMode& out) noexcept {
  for (const FlightModeInfo& i : kFlightModes) {
    if (name == i.name) {
      out = i.mode;
      return true;
    }
  }
  return false;
}

const char* mode_refusal(FlightMode to, const ModeRules& rules, bool xy_valid) noexcept {
  const uint8_t needs = info(to).needs;
  if ((needs & kNeedsSticks) != 0 && !rules.sticks) return "needs a pilot's sticks (MAVLink)";
  if ((needs & kNeedsPosition) != 0 && !rules.dvl_present) return "no DVL";
  if ((needs & kNeedsPosition) != 0 && !xy_valid) return "no position (DVL not tracking)";
  if ((needs & kNeedsMission) != 0 && !rules.mission) return "no mission";
  return nullptr;
}

const char* FlightModes::request(FlightMode m, bool xy_valid) noexcept {
  if (m == mode_) return nullptr;
  if (const char* why = mode_refusal(m, rules_, xy_valid)) {
    ++refusals_;
    return why;
  }
  mode_ = m;
  ++entries_;
  return nullptr;
}

void ModeSetpoints::capacity_changed(const control::Allocator& allocator) noexcept {
  SetpointSource* const all[] = {src_.pilot, src_.guided, src_.mission};
  for (std::size_t i = 0; i < 3; ++i) {
    bool seen = all[i] == nullptr;
    for (std::size_t j = 0; j < i && !seen; ++j) seen = all[j] == all[i];
    if (!seen) all[i]->capacity_changed(allocator);
  }
}

bool ModeSetpoints::setpoint_at(double t_s, const control::VehicleState& state,
                                control::Setpoint& out) noexcept {
  if (entry_seen_ != modes_.entries() || follow_) {
    entry_seen_ = modes_.entries();
    entry_eta_ = state.eta;
  }
  SetpointSource* src = nullptr;
  flying_ = nullptr;
  switch (modes_.mode()) {
    case FlightMode::kManual:
    case FlightMode::kStabilize:
    case FlightMode::kDepthHold:
    case FlightMode::kPositionHold:
      src = src_.pilot;
      break;
    case FlightMode::kGuided:
      src = src_.guided;
      break;
    case FlightMode::kAuto:
      src = src_.mission;
      break;
    case FlightMode::kSurface:
      out = control::surface_setpoint(entry_eta_);
      return true;
  }
  if (src != nullptr && src->setpoint_at(t_s, state, out)) {
    flying_ = src;
    return true;
  }
  out = control::hold_setpoint(entry_eta_);
  return true;
}

}  // namespace firmware
