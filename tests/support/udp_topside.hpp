#pragma once
/// A topside for tests: a UDP socket on loopback that sends datagrams to a link's port and reads its replies.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace rov_test {

class UdpTopside {
 public:
  explicit UdpTopside(uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(port);
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~UdpTopside() { ::close(fd_); }
  UdpTopside(const UdpTopside&) = delete;
  UdpTopside& operator=(const UdpTopside&) = delete;
  /// True when the whole datagram went out.
  bool send(const uint8_t* data, std::size_t n) const {
    return ::sendto(fd_, data, n, 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_) ==
           static_cast<ssize_t>(n);
  }
  bool send(const std::string& d) const { return send(reinterpret_cast<const uint8_t*>(d.data()), d.size()); }
  /// Next datagram, or "" after timeout_ms.
  [[nodiscard]] std::string recv(int timeout_ms = 2000) const {
    pollfd pfd{fd_, POLLIN, 0};
    if (::poll(&pfd, 1, timeout_ms) <= 0) return "";
    char b[2048];
    const ssize_t n = ::recv(fd_, b, sizeof b, 0);
    return n > 0 ? std::string(b, static_cast<std::size_t>(n)) : "";
  }
  /// Every datagram already waiting, one per line.
  [[nodiscard]] std::string drain() const {
    std::string all;
    for (std::string d = recv(0); !d.empty(); d = recv(0)) all += d + "\n";
    return all;
  }

 private:
  int fd_ = -1;
  sockaddr_in to_{};
};

}  // namespace rov_test
