#include "firmware/link/udp_socket.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace firmware::link {

BoundUdp open_bound_udp(const std::string& who, const std::string& address, uint16_t port) {
  const std::string where = address + ":" + std::to_string(port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, address.c_str(), &addr.sin_addr) != 1)
    throw std::runtime_error(who + ": bind address '" + address + "' is not an IPv4 dotted quad");
  BoundUdp out;
  out.fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (out.fd < 0) throw std::runtime_error(who + ": socket(): " + std::string(std::strerror(errno)));
  if (::bind(out.fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(out.fd);
    throw std::runtime_error(who + ": bind " + where + ": " + std::strerror(e));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(out.fd, reinterpret_cast<sockaddr*>(&bound), &len);
  out.port = ntohs(bound.sin_port);
  return out;
}

}  // namespace firmware::link
