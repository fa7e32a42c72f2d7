#pragma once
/// IPv4 endpoints as written in files and on command lines: "A.B.C.D" or "A.B.C.D:PORT". Numeric only:
/// nothing here resolves names (resolution can block and can reach the network).
#include <cstdint>
#include <string>

namespace firmware::config {

/// Parses `spec`. `default_port` < 0: the port is required; else it is used when `spec` has none. False with
/// the rule broken in `why` ("must be a numeric IPv4 address…", "port must be 1…65535").
[[nodiscard]] bool parse_ipv4_port(const std::string& spec, int default_port, std::string& host,
                                   uint16_t& port, std::string& why);

}  // namespace firmware::config
