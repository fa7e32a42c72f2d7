#include "host_sim/chips/fake_a50_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <stdexcept>

namespace host_sim::chips {

FakeA50Server::FakeA50Server() {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error("fake A50: socket() failed");
  const int one = 1;
  (void)::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  sa.sin_port = 0;
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0 || ::listen(listen_fd_, 4) != 0) {
    ::close(listen_fd_);
    throw std::runtime_error("fake A50: bind/listen on 127.0.0.1 failed");
  }
  socklen_t len = sizeof sa;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&sa), &len);
  port_ = ntohs(sa.sin_port);
  thread_ = std::thread([this] { run(); });
}

FakeA50Server::~FakeA50Server() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (client_fd_ >= 0) ::close(client_fd_);
  ::close(listen_fd_);
}

void FakeA50Server::set_rate_hz(double hz) {
  std::lock_guard<std::mutex> l(mu_);
  rate_hz_ = hz;
}
void FakeA50Server::set_velocity(const A50Velocity& v) {
  std::lock_guard<std::mutex> l(mu_);
  velocity_ = v;
}
void FakeA50Server::set_position(const A50Position& p) {
  std::lock_guard<std::mutex> l(mu_);
  position_ = p;
}
void FakeA50Server::send_raw(const std::string& bytes) {
  std::lock_guard<std::mutex> l(mu_);
  outbox_ += bytes;
}
void FakeA50Server::set_chunk_bytes(std::size_t n) {
  std::lock_guard<std::mutex> l(mu_);
  chunk_ = n;
}
void FakeA50Server::drop_client() {
  std::lock_guard<std::mutex> l(mu_);
  drop_ = true;
}
void FakeA50Server::set_command_success(bool ok) {
  std::lock_guard<std::mutex> l(mu_);
  success_ = ok;
}
std::vector<std::string> FakeA50Server::commands_received() const {
  std::lock_guard<std::mutex> l(mu_);
  return commands_;
}

std::string FakeA50Server::velocity_line(const A50Velocity& v, int64_t tov_us) {
  char buf[1400];
  std::snprintf(buf, sizeof buf,
                "{\"time\": 106.3, \"vx\": %.6f, \"vy\": %.6f, \"vz\": %.6f, \"fom\": %.6f, "
                "\"covariance\": [[2.1e-05, -1.2e-06, 3.0e-07], [-1.2e-06, 2.4e-05, -1.1e-06], "
                "[3.0e-07, -1.1e-06, 5.5e-06]], \"altitude\": %.4f, \"transducers\": ["
                "{\"id\": 0, \"velocity\": 0.01, \"distance\": 2.1, \"rssi\": -30.5, \"nsd\": -90.1, "
                "\"beam_valid\": true}, {\"id\": 1, \"velocity\": 0.02, \"distance\": 2.0, \"rssi\": -31.0, "
                "\"nsd\": -89.9, \"beam_valid\": true}, {\"id\": 2, \"velocity\": -0.01, \"distance\": 2.05, "
                "\"rssi\": -30.1, \"nsd\": -90.4, \"beam_valid\": true}, {\"id\": 3, \"velocity\": 0.0, "
                "\"distance\": 2.2, \"rssi\": -32.2, \"nsd\": -88.7, \"beam_valid\": true}], "
                "\"velocity_valid\": %s, \"status\": %d, \"format\": \"json_v3.1\", \"type\": \"velocity\", "
                "\"time_of_validity\": %lld, \"time_of_transmission\": %lld}\n",
                v.vx, v.vy, v.vz, v.fom, v.altitude_m, v.valid ? "true" : "false", v.status,
                static_cast<long long>(tov_us), static_cast<long long>(tov_us + 180000));
  return buf;
}

std::string FakeA50Server::position_line(const A50Position& p, double ts_s) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "{\"ts\": %.3f, \"x\": %.4f, \"y\": %.4f, \"z\": %.4f, \"std\": %.4f, \"roll\": %.3f, "
                "\"pitch\": %.3f, \"yaw\": %.3f, \"type\": \"position_local\", \"status\": %d, "
                "\"format\": \"json_v3.1\"}\n",
                ts_s, p.x, p.y, p.z, p.std_m, p.roll_deg, p.pitch_deg, p.yaw_deg, p.status);
  return buf;
}

void FakeA50Server::send_all(int fd, const std::string& bytes) {
  std::size_t chunk = 0;
  {
    std::lock_guard<std::mutex> l(mu_);
    chunk = chunk_;
  }
  std::size_t off = 0;
  while (off < bytes.size()) {
    const std::size_t n = chunk == 0 ? bytes.size() - off : std::min(chunk, bytes.size() - off);
    const ssize_t w = ::send(fd, bytes.data() + off, n, MSG_NOSIGNAL);
    if (w <= 0) return;
    off += static_cast<std::size_t>(w);
    if (chunk != 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

void FakeA50Server::run() {
  using Clock = std::chrono::steady_clock;
  auto next_report = Clock::now();
  std::string inbox;
  double ts = 0.0;
  while (!stop_) {
    int fd = client_fd_.load();
    if (fd < 0) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 5) > 0) {
        const int c = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
        if (c >= 0) {
          client_fd_ = c;
          ++accepted_;
          inbox.clear();
        }
      }
      continue;
    }
    bool drop = false;
    std::string out;
    double rate = 0.0;
    A50Velocity v;
    A50Position pos;
    bool ok = true;
    {
      std::lock_guard<std::mutex> l(mu_);
      drop = drop_;
      drop_ = false;
      out.swap(outbox_);
      rate = rate_hz_;
      v = velocity_;
      pos = position_;
      ok = success_;
    }
    if (drop) {
      ::close(fd);
      client_fd_ = -1;
      continue;
    }
    if (!out.empty()) send_all(fd, out);
    const auto now = Clock::now();
    if (rate > 0.0 && now >= next_report) {
      next_report = now + std::chrono::microseconds(static_cast<int64_t>(1e6 / rate));
      const int64_t tov = std::chrono::duration_cast<std::chrono::microseconds>(
                              std::chrono::system_clock::now().time_since_epoch())
                              .count();
      ts += 1.0 / rate;
      send_all(fd, velocity_line(v, tov) + position_line(pos, ts));
    }
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 2) > 0) {
      char buf[512];
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) {
        ::close(fd);
        client_fd_ = -1;
        continue;
      }
      inbox.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = inbox.find('\n')) != std::string::npos) {
        const std::string line = inbox.substr(0, nl);
        inbox.erase(0, nl + 1);
        std::string name;
        const std::size_t k = line.find("\"command\"");
        if (k != std::string::npos) {
          const std::size_t q1 = line.find('"', line.find(':', k) + 1);
          const std::size_t q2 = q1 == std::string::npos ? q1 : line.find('"', q1 + 1);
          if (q2 != std::string::npos) name = line.substr(q1 + 1, q2 - q1 - 1);
        }
        {
          std::lock_guard<std::mutex> l(mu_);
          commands_.push_back(name.empty() ? line : name);
        }
        const std::string resp = "{\"response_to\": \"" + name +
                                 "\", \"success\": " + (ok ? "true" : "false") + ", \"error_message\": \"" +
                                 (ok ? "" : "refused") +
                                 "\", \"result\": null, \"format\": \"json_v3.1\", \"type\": \"response\"}\n";
        send_all(fd, resp);
      }
    }
  }
}

}  // namespace host_sim::chips
