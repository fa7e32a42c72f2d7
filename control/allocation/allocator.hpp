#pragma once
/// Control allocation u = K⁻¹T⁺τ (6 → 8), precomputed before the loop; allocate() is allocation-free.
#include <cstdint>

#include "control/types.hpp"
#include "control/vehicle_params.hpp"

namespace control {

struct AllocationResult {
  ThrusterCommands u = ThrusterCommands::Zero();  ///< normalised commands, |uᵢ| ≤ 1, signs as sent to the ESCs
  Wrench achieved = Wrench::Zero();               ///< T K u_physical: what the thrusters produce
  bool saturated = false;                         ///< the raw allocation exceeded |u| ≤ 1 and was scaled
};

class Allocator {
 public:
  explicit Allocator(const VehicleParams& p) noexcept;

  /// τ (body wrench) → commands. Non-finite τ gives neutral commands.
  [[nodiscard]] AllocationResult allocate(const Wrench& tau) const noexcept;

  /// A_u = K⁻¹T⁺ of the current failure mask (physical sign convention, before `reversed`).
  [[nodiscard]] const Mat86& matrix() const noexcept { return a_u_; }
  [[nodiscard]] const Mat68& T() const noexcept { return t_; }

 private:
  Mat68 t_;       ///< thruster configuration matrix
  Mat68 tk_;      ///< T K: wrench per unit command
  Mat86 a_u_;     ///< K⁻¹T⁺
  Vec8 sign_;     ///< −1 for reversed thrusters
};

}  // namespace control
