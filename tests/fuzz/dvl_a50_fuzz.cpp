// Water Linked A50 JSON lines (drivers/dvl_a50/a50_protocol) on arbitrary bytes: never crashes, and a line it
// accepts carries only finite numbers and NUL-terminated strings (what the estimator and logs rely on).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "drivers/dvl_a50/a50_protocol.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace a50 = drivers::a50;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  a50::Report r;
  const hal::Status s = a50::parse_line(std::string_view(reinterpret_cast<const char*>(data), size), r);
  if (s != hal::Status::kOk) {
    rov_fuzz::require(s == hal::Status::kBadData, "parse_line returned neither kOk nor kBadData");
    return 0;
  }
  rov_fuzz::require(std::memchr(r.format.data(), 0, r.format.size()) != nullptr, "format not terminated");
  switch (r.type) {
    case a50::ReportType::kVelocity: {
      const auto& v = r.velocity;
      rov_fuzz::require(std::isfinite(v.time_ms) && std::isfinite(v.fom_mps) && std::isfinite(v.altitude_m),
                        "non-finite velocity scalar accepted");
      for (double x : v.velocity_mps) rov_fuzz::require(std::isfinite(x), "non-finite velocity accepted");
      for (double x : v.covariance) rov_fuzz::require(std::isfinite(x), "non-finite covariance accepted");
      break;
    }
    case a50::ReportType::kPositionLocal: {
      const auto& p = r.position;
      rov_fuzz::require(std::isfinite(p.ts_s) && std::isfinite(p.std_m),
                        "non-finite position scalar accepted");
      for (double x : p.position_m) rov_fuzz::require(std::isfinite(x), "non-finite position accepted");
      for (double x : p.attitude_deg) rov_fuzz::require(std::isfinite(x), "non-finite attitude accepted");
      break;
    }
    case a50::ReportType::kResponse:
      rov_fuzz::require(
          std::memchr(r.response.response_to.data(), 0, r.response.response_to.size()) != nullptr,
          "response_to not terminated");
      break;
    case a50::ReportType::kUnknown:
      break;
  }
  return 0;
}
