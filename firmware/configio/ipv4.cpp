#include "firmware/configio/ipv4.hpp"

#include <arpa/inet.h>

#include <algorithm>

namespace firmware::config {

bool parse_ipv4_port(const std::string& spec, int default_port, std::string& host, uint16_t& port,
                     std::string& why) {
  const auto colon = spec.rfind(':');
  const std::string h = colon == std::string::npos ? spec : spec.substr(0, colon);
  in_addr probe{};
  if (h.empty() || inet_pton(AF_INET, h.c_str(), &probe) != 1) {
    why = default_port < 0 ? "must be a numeric IPv4 address and port (e.g. \"127.0.0.1:14550\")"
                           : "must be a numeric IPv4 address with an optional :port (e.g. \"192.168.2.95:" +
                                 std::to_string(default_port) + "\")";
    return false;
  }
  long p = default_port;
  if (colon != std::string::npos) {
    const std::string d = spec.substr(colon + 1);
    const bool digits = !d.empty() && d.size() <= 5 &&
                        std::all_of(d.begin(), d.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    p = digits ? std::stol(d) : -1;
  } else if (default_port < 0) {
    why = "must be a numeric IPv4 address and port (e.g. \"127.0.0.1:14550\")";
    return false;
  }
  if (p < 1 || p > 65535) {
    why = "port must be 1…65535";
    return false;
  }
  host = h;
  port = static_cast<uint16_t>(p);
  return true;
}

}  // namespace firmware::config
