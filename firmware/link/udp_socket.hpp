#pragma once
/// A non-blocking UDP socket bound to an IPv4 address, shared by the topside links (command channel, MAVLink).
/// Start-up only: throws std::runtime_error naming the link, the address and the OS error.
#include <cstdint>
#include <string>

namespace firmware::link {

struct BoundUdp {
  int fd = -1;
  uint16_t port = 0;  ///< the port actually bound (differs from the requested one when that was 0)
};

/// `who` prefixes every error ("mavlink", "command channel"); `address` is an IPv4 dotted quad.
[[nodiscard]] BoundUdp open_bound_udp(const std::string& who, const std::string& address, uint16_t port);

}  // namespace firmware::link
