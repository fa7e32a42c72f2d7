#pragma once
/// Loads a PID controller file (firmware/config/pid_linear.toml, pid_model_based.toml; keys in
/// docs/controllers.md):
///   [controller] type = "pid_linear" | "pid_model_based"
///   [pid] kp, ki, kd (6 each), derivative_cutoff_hz, derivative_on, integrator_limit (6), lambda_per_s
///   (model-based)
/// Strict: unknown keys, wrong lengths, negative gains and λ on a linear PID are errors naming file, key and
/// value.
#include <string>

#include "control/pid/pid_linear.hpp"
#include "control/pid/pid_model_based.hpp"
#include "firmware/configio/toml_doc.hpp"

namespace firmware::config {

enum class PidType { kLinear, kModelBased };

struct PidConfig {
  PidType type = PidType::kLinear;
  control::PidGains gains{};
  control::Vec6 lambda_per_s = control::Vec6::Constant(0.5);  ///< model-based only

  [[nodiscard]] control::PidLinearParams linear() const { return {gains}; }
  [[nodiscard]] control::PidModelBasedParams model_based() const { return {gains, lambda_per_s}; }
};

/// True when the file's [controller] type is one of the PID types (the loop dispatches on this).
[[nodiscard]] bool is_pid_controller_type(const std::string& type);
[[nodiscard]] const char* to_string(PidType t) noexcept;

[[nodiscard]] PidConfig parse_pid_config(const TomlDoc& doc);
[[nodiscard]] PidConfig load_pid_config(const std::string& path);

/// The TOML text of a controller file that parse_pid_config() reads back to `c` (used by `rov-design zn
/// --write`). `header` becomes leading comment lines.
[[nodiscard]] std::string format_pid_config(const PidConfig& c, const std::string& header);

}  // namespace firmware::config
