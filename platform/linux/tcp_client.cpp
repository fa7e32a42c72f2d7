#include "platform/linux/tcp_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace platform {

using hal::Status;

std::size_t LineFramer::feed(const char* data, std::size_t n) noexcept {
  const std::size_t take = n < space() ? n : space();
  std::memcpy(buf_.data() + len_, data, take);
  len_ += take;
  return take;
}

Status LineFramer::next_line(std::span<char> out, std::size_t& len) noexcept {
  for (;;) {
    const void* nl = std::memchr(buf_.data(), '\n', len_);
    if (nl == nullptr) {
      if (len_ == kCapacity) {  // a line longer than the whole buffer: drop what we have, skip to its newline
        len_ = 0;
        if (!discarding_) {
          discarding_ = true;
          ++dropped_;
          return Status::kBadData;
        }
      }
      return Status::kNotReady;
    }
    const std::size_t end = static_cast<std::size_t>(static_cast<const char*>(nl) - buf_.data());
    std::size_t n = end;
    if (n > 0 && buf_[n - 1] == '\r') --n;
    const bool was_discarding = discarding_;
    const bool too_long = n > out.size();
    if (!was_discarding && !too_long) {
      std::memcpy(out.data(), buf_.data(), n);
      len = n;
    }
    std::memmove(buf_.data(), buf_.data() + end + 1, len_ - end - 1);
    len_ -= end + 1;
    discarding_ = false;
    if (was_discarding) continue;  // tail of an already reported overlong line
    if (too_long) {
      ++dropped_;
      return Status::kBadData;
    }
    return Status::kOk;
  }
}

TcpClient::TcpClient(hal::Clock& clock, const TcpClientConfig& config) : clock_(clock), config_(config) {
  in_addr a{};
  if (inet_pton(AF_INET, config_.host.c_str(), &a) != 1 || config_.port == 0 || config_.backoff_min_ns <= 0 ||
      config_.backoff_max_ns < config_.backoff_min_ns || config_.connect_timeout_ns <= 0) {
    config_status_ = Status::kInvalidArgument;
  }
  addr_be_ = a.s_addr;
  backoff_ns_ = config_.backoff_min_ns;
}

TcpClient::~TcpClient() {
  if (fd_ >= 0) ::close(fd_);
}

void TcpClient::start_connect(int64_t now) noexcept {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    fail(now);
    return;
  }
  const int one = 1;
  (void)::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(config_.port);
  sa.sin_addr.s_addr = addr_be_;
  const int r = ::connect(fd_, reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
  if (r == 0) {
    state_ = State::kConnected;
    last_rx_ns_ = now;
    ++connects_;
    backoff_ns_ = config_.backoff_min_ns;
    return;
  }
  if (errno != EINPROGRESS) {
    fail(now);
    return;
  }
  state_ = State::kConnecting;
  deadline_ns_ = now + config_.connect_timeout_ns;
}

void TcpClient::fail(int64_t now) noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ++failures_;
  framer_.clear();
  tx_len_ = 0;
  state_ = State::kBackoff;
  deadline_ns_ = now + backoff_ns_;
  backoff_ns_ = backoff_ns_ * 2 > config_.backoff_max_ns ? config_.backoff_max_ns : backoff_ns_ * 2;
}

void TcpClient::poll() noexcept {
  if (config_status_ != Status::kOk) return;
  const int64_t now = clock_.now_ns();
  switch (state_) {
    case State::kIdle:
      start_connect(now);
      break;
    case State::kBackoff:
      if (now >= deadline_ns_) start_connect(now);
      break;
    case State::kConnecting: {
      pollfd p{fd_, POLLOUT, 0};
      const int r = ::poll(&p, 1, 0);
      if (r > 0) {
        int err = 0;
        socklen_t len = sizeof err;
        if (::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len) != 0 || err != 0) {
          fail(now);
        } else {
          state_ = State::kConnected;
          last_rx_ns_ = now;
          ++connects_;
          backoff_ns_ = config_.backoff_min_ns;
        }
      } else if (r < 0 || now >= deadline_ns_) {
        fail(now);
      }
      break;
    }
    case State::kConnected:
      if (config_.idle_timeout_ns > 0 && now - last_rx_ns_ > config_.idle_timeout_ns) fail(now);
      break;
  }
}

void TcpClient::receive() noexcept {
  std::array<char, 2048> chunk{};
  for (int i = 0; i < 4 && framer_.space() > 0; ++i) {
    const std::size_t want = framer_.space() < chunk.size() ? framer_.space() : chunk.size();
    const ssize_t n = ::recv(fd_, chunk.data(), want, MSG_DONTWAIT);
    if (n > 0) {
      framer_.feed(chunk.data(), static_cast<std::size_t>(n));
      last_rx_ns_ = clock_.now_ns();
      continue;
    }
    if (n == 0) {  // orderly shutdown by the peer
      fail(clock_.now_ns());
      return;
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK) return;
    if (errno == EINTR) continue;
    fail(clock_.now_ns());
    return;
  }
}

void TcpClient::flush() noexcept {
  while (tx_len_ > 0 && state_ == State::kConnected) {
    const ssize_t n = ::send(fd_, tx_.data(), tx_len_, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      std::memmove(tx_.data(), tx_.data() + n, tx_len_ - static_cast<std::size_t>(n));
      tx_len_ -= static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    if (n < 0 && errno == EINTR) continue;
    fail(clock_.now_ns());
  }
}

Status TcpClient::read_line(std::span<char> buf, std::size_t& len) noexcept {
  if (config_status_ != Status::kOk) return config_status_;
  poll();
  // Lines already framed are delivered even if the link dropped afterwards.
  Status s = framer_.next_line(buf, len);
  if (s != Status::kNotReady) return s;
  if (state_ != State::kConnected) return state_ == State::kConnecting ? Status::kNotReady : Status::kClosed;
  flush();
  receive();
  s = framer_.next_line(buf, len);
  if (s == Status::kNotReady && state_ != State::kConnected) return Status::kClosed;
  return s;
}

Status TcpClient::write_line(std::span<const char> line) noexcept {
  if (config_status_ != Status::kOk) return config_status_;
  poll();
  if (state_ != State::kConnected) return Status::kClosed;
  if (!line.empty() && std::memchr(line.data(), '\n', line.size()) != nullptr)
    return Status::kInvalidArgument;
  if (line.size() + 1 > tx_.size() - tx_len_) return Status::kWouldBlock;
  if (!line.empty()) std::memcpy(tx_.data() + tx_len_, line.data(), line.size());
  tx_[tx_len_ + line.size()] = '\n';
  tx_len_ += line.size() + 1;
  flush();
  return state_ == State::kConnected ? Status::kOk : Status::kClosed;
}

}  // namespace platform
