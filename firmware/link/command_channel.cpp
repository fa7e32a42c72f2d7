#include "firmware/link/command_channel.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "firmware/link/udp_socket.hpp"
#include "platform/linux/rt_setup.hpp"

namespace firmware::link {

void CommandMailbox::publish_setpoint(const SetpointMsg& sp) noexcept {
  const uint32_t s = seq_.load(std::memory_order_relaxed);
  seq_.store(s + 1, std::memory_order_relaxed);
  // Release stores (no fences, so ThreadSanitizer can check it): a reader that sees any new element also sees
  // the odd sequence number stored before it, and retries.
  for (std::size_t i = 0; i < 6; ++i) {
    sp_[i].store(sp.eta_d[i], std::memory_order_release);
    sp_[6 + i].store(sp.nu_d[i], std::memory_order_release);
  }
  seq_.store(s + 2, std::memory_order_release);
  sp_count_.fetch_add(1, std::memory_order_release);
}

bool CommandMailbox::latest_setpoint(SetpointMsg& out) const noexcept {
  if (sp_count_.load(std::memory_order_acquire) == 0) return false;
  for (int attempt = 0; attempt < kReadRetries; ++attempt) {
    const uint32_t s1 = seq_.load(std::memory_order_acquire);
    if (s1 & 1u) continue;
    SetpointMsg tmp;
    for (std::size_t i = 0; i < 6; ++i) {
      tmp.eta_d[i] = sp_[i].load(std::memory_order_acquire);
      tmp.nu_d[i] = sp_[6 + i].load(std::memory_order_acquire);
    }
    // The acquire loads above keep this re-check after them.
    if (seq_.load(std::memory_order_relaxed) == s1) {
      out = tmp;
      return true;
    }
  }
  return false;
}

CommandChannel::CommandChannel(CommandChannelConfig cfg, hal::Clock& clock, CommandMailbox& mailbox)
    : cfg_(std::move(cfg)), clock_(clock), mailbox_(mailbox) {}

CommandChannel::~CommandChannel() {
  stop();
}

void CommandChannel::start() {
  if (thread_.joinable()) return;
  const BoundUdp udp = open_bound_udp("command channel", cfg_.bind_address, cfg_.port);
  fd_ = udp.fd;
  bound_port_ = udp.port;
  mailbox_.heartbeat_ns.store(clock_.now_ns(), std::memory_order_relaxed);
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void CommandChannel::stop() noexcept {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  // The vehicle's last state to the last topside that spoke (the owner updates it after its shutdown), so the
  // topside learns the vehicle stopped without waiting for a reply that will not come.
  if (fd_ >= 0 && peer_len_ > 0 && hook_) {
    std::array<char, kMaxDatagramBytes> state{};
    const std::size_t sn = hook_(state.data(), state.size() - 1);
    if (sn > 0 && sn < state.size()) {
      std::size_t m = sn;
      if (state[m - 1] != '\n') state[m++] = '\n';
      ::sendto(fd_, state.data(), m, 0, reinterpret_cast<const sockaddr*>(peer_.data()), peer_len_);
    }
  }
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

void CommandChannel::run() noexcept {
  (void)platform::linux_os::run_as_background_thread("rov-command");
  // One byte more than the limit, plus MSG_TRUNC, tells an oversized datagram from one that fits exactly.
  std::array<char, kMaxDatagramBytes + 1> buf{};
  while (!stop_.load(std::memory_order_relaxed)) {
    pollfd pfd{fd_, POLLIN, 0};
    const int r = ::poll(&pfd, 1, cfg_.poll_timeout_ms);
    if (r <= 0) continue;  // timeout, or EINTR: check stop_ again
    for (;;) {
      sockaddr_storage from{};
      socklen_t from_len = sizeof from;
      const ssize_t n =
          ::recvfrom(fd_, buf.data(), buf.size(), MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) break;  // EAGAIN: drained (other errors: back to poll, the loop must not spin)
      const auto wire_n = static_cast<std::size_t>(n);
      handle(buf.data(), wire_n < buf.size() ? wire_n : buf.size(), wire_n, &from, from_len);
    }
  }
}

void CommandChannel::handle(const char* data, std::size_t n, std::size_t wire_n, const void* from,
                            unsigned from_len) noexcept {
  Command cmd;
  // n is at most kMaxDatagramBytes + 1, which the parser rejects as oversized; wire_n only documents the real
  // size.
  (void)wire_n;
  const ParseResult res = parser_.parse(std::string_view(data, n), cmd);
  char reply[256];
  char why[96] = "";
  bool refused = false;
  int len = 0;
  if (res.ok()) {
    accepted_.fetch_add(1, std::memory_order_relaxed);
    mailbox_.heartbeat_ns.store(clock_.now_ns(), std::memory_order_relaxed);
    switch (cmd.type) {
      case CommandType::kHeartbeat:
        break;
      case CommandType::kArm:
        mailbox_.post_arm();
        break;
      case CommandType::kDisarm:
        mailbox_.post_disarm();
        break;
      case CommandType::kSetpoint: {
        if (check_ && !check_(cmd, why, sizeof why)) {
          refused = true;
          break;
        }
        CommandMailbox::SetpointMsg sp;
        sp.eta_d = cmd.eta_d;
        if (cmd.has_nu_d) sp.nu_d = cmd.nu_d;
        mailbox_.publish_setpoint(sp);
        break;
      }
      case CommandType::kMode:
        mailbox_.post_mode(cmd.mode);
        break;
    }
    if (refused) {
      // A well-formed datagram (the topside is alive: heartbeat kept), a set-point the vehicle will not fly.
      rejected_[static_cast<std::size_t>(RejectReason::kEnvelope)].fetch_add(1, std::memory_order_relaxed);
      len = std::snprintf(reply, sizeof reply,
                          "{\"ok\":false,\"reason\":\"%s\",\"field\":\"eta_d\",\"detail\":\"%s\"}\n",
                          reason_name(RejectReason::kEnvelope), why);
    } else if (cmd.has_seq)
      len = std::snprintf(reply, sizeof reply, "{\"ok\":true,\"type\":\"%s\",\"seq\":%lld}\n",
                          type_name(cmd.type), static_cast<long long>(cmd.seq));
    else
      len = std::snprintf(reply, sizeof reply, "{\"ok\":true,\"type\":\"%s\"}\n", type_name(cmd.type));
  } else {
    rejected_[static_cast<std::size_t>(res.reason)].fetch_add(1, std::memory_order_relaxed);
    // The field may echo an unknown key from the wire: keep only printable characters that need no escaping.
    char field[40];
    std::size_t k = 0;
    for (const char* f = res.field; *f != '\0' && k + 1 < sizeof field; ++f)
      if (*f >= 0x20 && *f < 0x7f && *f != '"' && *f != '\\') field[k++] = *f;
    field[k] = '\0';
    len = std::snprintf(reply, sizeof reply, "{\"ok\":false,\"reason\":\"%s\",\"field\":\"%s\"}\n",
                        reason_name(res.reason), field);
  }
  const auto* to = static_cast<const sockaddr*>(from);
  if (res.ok() && from_len <= peer_.size()) {
    std::memcpy(peer_.data(), from, from_len);
    peer_len_ = from_len;
  }
  if (len > 0) ::sendto(fd_, reply, static_cast<std::size_t>(len), 0, to, from_len);
  if (res.ok() && hook_) {
    std::array<char, kMaxDatagramBytes> state{};
    const std::size_t sn = hook_(state.data(), state.size() - 1);
    if (sn > 0 && sn < state.size()) {
      std::size_t m = sn;
      if (state[m - 1] != '\n') state[m++] = '\n';
      ::sendto(fd_, state.data(), m, 0, to, from_len);
    }
  }
}

}  // namespace firmware::link
