// Vehicle, PID, LQR/LQI, gains and hardware TOML loaders on arbitrary text. The documented failure is a
// ConfigError whose message starts with the file name; anything else escaping (another exception, a crash,
// a sanitizer report) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "firmware/configio/hardware_config.hpp"
#include "firmware/configio/lqr_config.hpp"
#include "firmware/configio/pid_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace cfg = firmware::config;

namespace {

constexpr std::string_view kName = "fuzz.toml";

void check_message(const cfg::ConfigError& e) {
  rov_fuzz::require(std::string_view(e.what()).substr(0, kName.size()) == kName,
                    "ConfigError does not name the file");
}

template <class F>
void expect_config_error_only(F&& f) {
  try {
    f();
  } catch (const cfg::ConfigError& e) {
    check_message(e);
  }
  // Any other exception propagates out of LLVMFuzzerTestOneInput: libFuzzer reports it as a crash.
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::optional<cfg::TomlDoc> doc;
  expect_config_error_only([&] { doc.emplace(cfg::TomlDoc::parse(text, std::string(kName))); });
  if (!doc) return 0;
  // One document through every loader: each refuses the others' tables at its first check_known.
  expect_config_error_only([&] { (void)cfg::parse_vehicle(*doc); });
  expect_config_error_only([&] { (void)cfg::parse_pid_config(*doc); });
  expect_config_error_only([&] { (void)cfg::parse_lqr_config(*doc); });
  expect_config_error_only([&] { (void)cfg::parse_lqr_gains(*doc, "", ""); });
  expect_config_error_only([&] { (void)cfg::parse_hardware_config(*doc); });
  return 0;
}
