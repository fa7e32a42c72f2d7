#pragma once
/// Where set-points come from (scenario timeline, pilot modes, MAVLink, UDP). Called once per step; noexcept.
#include <array>
#include <cstddef>
#include <cstdint>

#include "control/allocation/allocator.hpp"
#include "control/types.hpp"

namespace firmware {

class SetpointSource {
 public:
  virtual ~SetpointSource() = default;
  /// Fill `out` for time t_s given the current estimate. Returns false when there is no set-point (hold current).
  virtual bool setpoint_at(double t_s, const control::VehicleState& state, control::Setpoint& out) noexcept = 0;
  /// The allocation's capacity changed (on a T200 vehicle: the measured supply voltage moved). A source that
  /// plans within the capacity (TrajectorySetpoints) takes its limits from `allocator` for its next move.
  virtual void capacity_changed(const control::Allocator& allocator) noexcept { (void)allocator; }
  /// DoFs the last set-point leaves uncontrolled (bit j: the loop flies τ_j = 0 while it flies that set-point):
  /// the identification manoeuvre's free decay. 0 for every other source.
  [[nodiscard]] virtual uint8_t free_mask() const noexcept { return 0; }
};

/// A timed list of set-points (the scenario's): each entry holds from its time until the next one.
class TimelineSetpoints final : public SetpointSource {
 public:
  static constexpr std::size_t kMax = 64;
  struct Entry {
    double t_s = 0.0;
    control::Setpoint sp{};
  };
  /// Start-up only. Entries must be sorted by time; returns false when full.
  bool add(double t_s, const control::Setpoint& sp) noexcept {
    if (n_ == kMax) return false;
    e_[n_++] = Entry{t_s, sp};
    return true;
  }
  bool setpoint_at(double t_s, const control::VehicleState&, control::Setpoint& out) noexcept override {
    const Entry* cur = nullptr;
    for (std::size_t i = 0; i < n_; ++i)
      if (e_[i].t_s <= t_s) cur = &e_[i];
    if (cur == nullptr) return false;
    out = cur->sp;
    return true;
  }
  [[nodiscard]] std::size_t size() const noexcept { return n_; }
  [[nodiscard]] const Entry& operator[](std::size_t i) const noexcept { return e_[i]; }

 private:
  std::array<Entry, kMax> e_{};
  std::size_t n_ = 0;
};

}  // namespace firmware
