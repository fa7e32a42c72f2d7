// Scenario loader (host_sim/scenarios/*.toml) on arbitrary text. The document is named as if it lived in
// host_sim/scenarios/, so relative vehicle/controller paths resolve as for a real scenario and the parser
// gets past them. Only ConfigError may escape.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace cfg = firmware::config;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string name = std::string(ROV_SOURCE_DIR) + "/host_sim/scenarios/fuzz.toml";
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const cfg::Scenario s = cfg::parse_scenario(cfg::TomlDoc::parse(text, name));
    // What rov-sim relies on after a successful parse.
    rov_fuzz::require(s.duration_s > 0 && s.rate_hz > 0 && s.plant_rate_hz >= s.rate_hz,
                      "bad rates accepted");
    rov_fuzz::require(s.setpoints.size() <= 64, "too many set-points accepted");
    for (const auto& f : s.faults) {
      if (cfg::fault_kind_info(f.kind).arg == cfg::FaultArg::kThruster)
        rov_fuzz::require(f.thruster >= 1 && f.thruster <= 8, "thruster");
    }
  } catch (const cfg::ConfigError& e) {
    rov_fuzz::require(std::string_view(e.what()).substr(0, name.size()) == name, "ConfigError without file");
  }
  return 0;
}
