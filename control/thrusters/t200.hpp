#pragma once
/// Blue Robotics T200 thruster (Basic ESC R3, bollard): thrust and current against the ESC pulse width and
/// the supply voltage, and the inverse the output stage uses. One table (t200.cpp) serves the plant and the
/// inverse; both interpolate it linearly over the pulse width and the voltage.
///
/// Data source: Blue Robotics, "T200 Public Performance Data 10-20 V (September 2019)" (Basic ESC R3,
/// BLHeli_S 16.6, bollard): 201 pulse widths 1100…1900 µs, 4 µs apart, at 10, 12, 14, 16, 18 and 20 V, each
/// with rpm, current, power and force. The published rows are in t200_data.inc (where they were transcribed
/// from is written there); the table takes their force, made monotone outward from neutral, and their
/// current. Forward/reverse asymmetry, the dead band (1460…1540 µs at 10 V, 1476…1528 µs at 20 V) and the
/// shape are the data's own. docs/thrusters-and-power.md, "Where each number comes from".
///
/// Conventions: pulse > 1500 µs is the thruster's forward (strong) direction, thrust positive; < 1500 µs
/// reverse, thrust negative. Loop-safe: noexcept, no allocation.
#include <array>
#include <cstdint>

namespace thrusters {

enum class ThrusterType : uint8_t {
  kLinear,  ///< thrust = u · max_thrust_n, symmetric, no dead band (the report's K = diag(40))
  kT200,    ///< Blue Robotics T200 table at the supply voltage
};
/// "linear" | "t200"; nullptr for anything else.
[[nodiscard]] const char* to_string(ThrusterType t) noexcept;
[[nodiscard]] bool parse_thruster_type(const char* s, ThrusterType& out) noexcept;

inline constexpr double kKgfN = 9.80665;
inline constexpr double kT200NeutralUs = 1500.0;
inline constexpr double kT200MinUs = 1100.0;
inline constexpr double kT200MaxUs = 1900.0;
inline constexpr double kT200MinV = 10.0;  ///< the table's voltage range; outside it the end columns hold
inline constexpr double kT200MaxV = 20.0;

struct T200Table {
  static constexpr int kVoltages = 6;
  static constexpr int kPoints = 201;
  static constexpr double kFirstUs = 1100.0;
  static constexpr double kStepUs = 4.0;
  std::array<double, kVoltages> voltage_v{};
  std::array<std::array<double, kPoints>, kVoltages> thrust_kgf{};  ///< signed: reverse negative
  std::array<std::array<double, kPoints>, kVoltages> current_a{};
};
[[nodiscard]] const T200Table& t200_table() noexcept;

/// Largest thrust of the table (20 V, forward): the reference thrust of a normalised command on a T200
/// vehicle (|u| = 1 is this many newtons, so |u| ≤ 1 at every voltage).
[[nodiscard]] double t200_reference_thrust_n() noexcept;

/// Thrust (N, signed) at `pulse_us` (clamped to 1100…1900) and `supply_v` (clamped to 10…20).
[[nodiscard]] double t200_thrust_n(double pulse_us, double supply_v) noexcept;
/// Current drawn from the supply (A, ≥ 0).
[[nodiscard]] double t200_current_a(double pulse_us, double supply_v) noexcept;
/// Full forward (≥ 0) and full reverse (≥ 0, a magnitude) thrust at `supply_v`.
[[nodiscard]] double t200_max_forward_n(double supply_v) noexcept;
[[nodiscard]] double t200_max_reverse_n(double supply_v) noexcept;
/// The inverse at `supply_v`: the pulse whose table thrust is `thrust_n` (0 → exactly neutral; beyond the
/// capacity → the end of the range; non-finite → neutral). Exact inverse of t200_thrust_n at that voltage
/// (both are the same piecewise-linear curve).
[[nodiscard]] double t200_pulse_us(double thrust_n, double supply_v) noexcept;

/// The thruster model of a normalised command u (clamped to ±1; non-finite → 0), in the thruster's own frame
/// (the wire's sign not applied), at `supply_v`, as the plant applies it and identification reads it back:
///   linear: u · max_thrust_n;
///   T200:   the ideal output stage's pulse for the thrust u · max_thrust_n (command_pulse_us: the table's
///           inverse at supply_v) through the table at supply_v: u · max_thrust_n within the capacity at that
///           voltage, the table's end beyond it.
[[nodiscard]] double command_pulse_us(double u, double max_thrust_n, double supply_v) noexcept;
[[nodiscard]] double command_thrust_n(ThrusterType type, double u, double max_thrust_n,
                                      double supply_v) noexcept;

/// DroneCAN: a RawCommand value (−8191…8191) stands for the pulse the same fraction of the way from neutral
/// to the end of the range (1500 ± 400 µs), as ArduPilot scales its servo outputs into RawCommand.
inline constexpr double kRawCommandFullScale = 8191.0;
[[nodiscard]] inline constexpr double raw_command_from_pulse_us(double pulse_us) noexcept {
  return (pulse_us - kT200NeutralUs) / (kT200MaxUs - kT200NeutralUs) * kRawCommandFullScale;
}
[[nodiscard]] inline constexpr double pulse_us_from_raw_command(double raw) noexcept {
  return kT200NeutralUs + raw / kRawCommandFullScale * (kT200MaxUs - kT200NeutralUs);
}

}  // namespace thrusters
