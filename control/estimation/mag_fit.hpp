#pragma once
/// Magnetometer hard/soft-iron calibration by ellipsoid fitting (offline: `rov-design magcal`).
/// Raw samples r of a constant field |B| seen under many attitudes lie on an ellipsoid (r − b)ᵀQ(r − b) = 1:
/// the hard-iron offset b is its centre, the soft iron its shape. A general quadric
///   A x² + B y² + C z² + 2D xy + 2E xz + 2F yz + 2G x + 2H y + 2I z = 1
/// is fitted by linear least squares (9×9 normal equations on centred, scaled data), then b = −M⁻¹g and
/// Q = M / (1 + bᵀMb). The correction S = R·Q^½ (symmetric) maps the ellipsoid onto a sphere of radius R (the
/// Earth field strength when known, else the geometric mean of the semi-axes): m = S(r − b).
/// Fit quality: RMS of (|S(r − b)| − R)/R. Coverage: the share of 14 direction cells (6 faces, 8 corners of a
/// cube) that hold samples; a recording that only turned in yaw fills about a third and is refused. Semi-axes
/// outside 5…500 µT are refused before that: a still vehicle's noise cloud fits a tiny "ellipsoid" that every
/// direction cell sees.
#include <cstddef>
#include <span>

#include "control/estimation/estimator.hpp"

namespace control {

struct MagFitOptions {
  double field_ut = 0.0;  ///< R; ≤ 0: the fitted ellipsoid's geometric-mean radius
  std::size_t min_samples = 200;
  double min_coverage = 0.85;  ///< share of the 14 direction cells
  double max_residual_pct = 5.0;
};

enum class MagFitStatus : uint8_t {
  kOk,
  kTooFewSamples,
  kDegenerate,
  kNotAnEllipsoid,
  kImplausibleField,
  kPoorCoverage,
  kPoorFit
};
[[nodiscard]] const char* to_string(MagFitStatus s) noexcept;

struct MagFitResult {
  MagFitStatus status = MagFitStatus::kTooFewSamples;
  MagCalibration calibration{};
  double radius_ut = 0.0;     ///< R used for S
  double residual_pct = 0.0;  ///< RMS relative radius error after correction
  double coverage = 0.0;      ///< share of direction cells with samples
  double axis_ratio = 0.0;    ///< largest / smallest semi-axis of the raw ellipsoid
  std::size_t samples = 0;
};

/// The fit. Status kOk only when every check passes; the numbers are filled as far as the fit got.
[[nodiscard]] MagFitResult fit_magnetometer(std::span<const Vec3> raw_ut,
                                            const MagFitOptions& opt = {});

}  // namespace control
