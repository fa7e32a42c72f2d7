// Topside command datagrams (firmware/link/command_parser) on arbitrary bytes: never crashes, every datagram
// is counted once, and an accepted one carries only finite numbers and in-range enums.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "firmware/link/command_parser.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace cmd = firmware::link;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static cmd::CommandParser parser;  // kept across inputs, as the channel thread keeps it
  const uint64_t before = parser.accepted() + parser.rejected_total();
  cmd::Command c;
  const std::string_view dg(reinterpret_cast<const char*>(data), size);
  const cmd::ParseResult r = parser.parse(dg, c);
  rov_fuzz::require(parser.accepted() + parser.rejected_total() == before + 1, "datagram not counted once");
  rov_fuzz::require(r.field != nullptr, "null field");
  rov_fuzz::require(static_cast<size_t>(r.reason) < static_cast<size_t>(cmd::RejectReason::kCount),
                    "reason");
  (void)cmd::reason_name(r.reason);
  if (size > cmd::kMaxDatagramBytes) rov_fuzz::require(!r.ok(), "oversized datagram accepted");
  if (!r.ok()) return 0;
  rov_fuzz::require(static_cast<uint8_t>(c.type) <= static_cast<uint8_t>(cmd::CommandType::kMode), "type");
  if (c.type == cmd::CommandType::kMode)
    rov_fuzz::require(static_cast<std::size_t>(c.mode) < firmware::kFlightModes.size(), "mode");
  if (c.has_seq) rov_fuzz::require(c.seq >= 0, "negative seq accepted");
  for (double v : c.eta_d) rov_fuzz::require(std::isfinite(v), "non-finite eta_d accepted");
  for (double v : c.nu_d) rov_fuzz::require(std::isfinite(v), "non-finite nu_d accepted");
  if (!c.has_nu_d)
    for (double v : c.nu_d) rov_fuzz::require(v == 0.0, "absent nu_d not zero");
  return 0;
}
