#pragma once
/// The identification manoeuvre (docs/identification.md): designed excitation of one degree of freedom at a
/// time, the other five held at the hold pose by the controller. Each segment is a velocity doublet (smooth
/// steps to +V, to −V and back to rest: the vehicle returns where it started) or a tapered linear chirp of
/// position (f0 → f1) or, in roll and pitch, a free decay (tilted, held, then left uncontrolled to oscillate
/// on its restoring moment). The set-points carry η_d, ν_d and ν̇_d of the excitation, so the controller
/// tracks it with its feed-forward. What `rov-design identify` fits comes from the log of this flight.
/// Allocation-free and noexcept in the loop.
#include <array>
#include <cstddef>
#include <cstdint>

#include "control/types.hpp"
#include "firmware/loop/setpoint_source.hpp"

namespace firmware {

enum class ExciteKind : uint8_t { kDoublet, kChirp, kFree };

/// One excitation segment of one DoF (0…5: surge sway heave roll pitch yaw).
struct ExciteSegment {
  int dof = 0;
  ExciteKind kind = ExciteKind::kDoublet;
  /// Doublet: the speed V (m/s or rad/s). Chirp: the position amplitude (m or rad). Free: the tilt (rad).
  double amplitude = 0.0;
  double hold_s = 3.0;  ///< doublet: time from the start of one velocity step to the next; free: tilt held
  double ramp_s = 0.8;  ///< doublet: each velocity step's raised-cosine rise time (≤ hold_s); free: tilt's
  double f0_hz = 0.1;   ///< chirp: start frequency
  double f1_hz = 0.5;   ///< chirp: end frequency
  double chirp_s = 20.0;  ///< chirp: length (the first and last 15 % tapered)
  double free_s = 15.0;   ///< free: time left uncontrolled after the tilt
  double t0_s = 0.0;      ///< start time, set by IdentPlan::schedule()

  [[nodiscard]] double duration_s() const noexcept {
    switch (kind) {
      case ExciteKind::kDoublet:
        return 2 * hold_s + ramp_s;
      case ExciteKind::kChirp:
        return chirp_s;
      case ExciteKind::kFree:
        return ramp_s + hold_s + free_s;
    }
    return 0.0;
  }
  /// Offset from the hold pose along the DoF, its rate and its second derivative at time t from the start
  /// (free: the tilt, then 0 once free).
  void at(double t_s, double& pos, double& vel, double& acc) const noexcept;
  /// Whether the DoF is left uncontrolled at time t from the start (a free segment after its tilt and hold).
  [[nodiscard]] bool free_at(double t_s) const noexcept {
    return kind == ExciteKind::kFree && t_s >= ramp_s + hold_s && t_s <= duration_s();
  }
};

struct IdentPlan {
  static constexpr std::size_t kMax = 48;
  std::array<ExciteSegment, kMax> seg{};
  std::size_t n = 0;
  double start_s = 10.0;  ///< first segment starts here (the descent to depth_m, between 30 % and 70 % of it)
  double gap_s = 2.0;     ///< at rest between segments
  double depth_m = 1.5;   ///< hold depth (< 0: the depth where the manoeuvre starts)

  /// Sets each segment's t0_s from start_s and gap_s; returns the end of the last segment.
  double schedule() noexcept;
  [[nodiscard]] double end_s() const noexcept {
    return n ? seg[n - 1].t0_s + seg[n - 1].duration_s() : start_s;
  }
};

class IdentificationSetpoints final : public SetpointSource {
 public:
  /// `plan` must be scheduled (IdentPlan::schedule). t_s counts from the source's first call.
  explicit IdentificationSetpoints(const IdentPlan& plan) noexcept : plan_(plan) {}
  bool setpoint_at(double t_s, const control::VehicleState& state, control::Setpoint& out) noexcept override;
  [[nodiscard]] uint8_t free_mask() const noexcept override { return free_mask_; }

 private:
  IdentPlan plan_;
  uint8_t free_mask_ = 0;
  bool started_ = false;
  double t_start_s_ = 0.0;
  control::Vec6 start_ = control::Vec6::Zero();  ///< pose at the first call
};

}  // namespace firmware
