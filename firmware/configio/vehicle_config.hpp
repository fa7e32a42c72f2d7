#pragma once
/// Loads and validates a vehicle description (firmware/config/bluerov2_heavy.toml; keys in docs/config.md).
#include <string>

#include "control/vehicle_params.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/loop/envelope.hpp"

namespace firmware::config {

/// Parse [vehicle] and the eight [[thruster]] tables. Throws ConfigError naming file, key, value and rule.
[[nodiscard]] control::VehicleParams load_vehicle(const std::string& path);
[[nodiscard]] control::VehicleParams parse_vehicle(const TomlDoc& doc);
/// The vehicle file's [envelope] (all keys optional; defaults: firmware/loop/envelope.hpp). ConfigError
/// naming the key otherwise.
[[nodiscard]] Envelope parse_envelope(const TomlDoc& doc);
[[nodiscard]] Envelope load_vehicle_envelope(const std::string& path);

/// Plausible ranges (validate_vehicle): mass, and each thruster's rated thrust.
inline constexpr double kVehicleMassMinKg = 0.1, kVehicleMassMaxKg = 10000.0;
inline constexpr double kThrustMinN = 0.01, kThrustMaxN = 20000.0;
/// Physical checks and plausible ranges that apply however the parameters were made (also used after scenario
/// overrides): each refusal names file, key, value and rule.
void validate_vehicle(const control::VehicleParams& p, const std::string& file);

/// FNV-1a 64 of the file's bytes, hex: ties a gains file to the vehicle file it was designed from.
[[nodiscard]] std::string file_hash(const std::string& path);

}  // namespace firmware::config
