#include "platform/linux/socketcan.hpp"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace platform::linux_os {
namespace {

int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

SocketCan::~SocketCan() {
  close();
}

void SocketCan::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SocketCan::set_error(const char* what, const char* iface, int err) noexcept {
  std::snprintf(error_.data(), error_.size(), "SocketCAN %s '%s': %s", what, iface, std::strerror(err));
}

hal::Status SocketCan::open(const char* iface, std::span<const CanFilter> filters) noexcept {
  close();
  if (iface == nullptr || std::strlen(iface) == 0 || std::strlen(iface) >= IFNAMSIZ) {
    std::snprintf(error_.data(), error_.size(), "SocketCAN: bad interface name '%s'", iface ? iface : "");
    return hal::Status::kInvalidArgument;
  }
  if (filters.size() > kMaxFilters) {
    set_error("too many filters for", iface, E2BIG);
    return hal::Status::kInvalidArgument;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    set_error("socket(AF_CAN) failed (kernel without CAN?) for", iface, errno);
    return hal::Status::kNotSupported;
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface, IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    set_error("no such interface", iface, errno);
    ::close(fd);
    return hal::Status::kNoDevice;
  }
  // Extended frames only (DroneCAN uses 29-bit IDs); CAN_EFF_FLAG in the mask rejects 11-bit frames.
  std::array<can_filter, kMaxFilters> f{};
  size_t nf = 0;
  if (filters.empty()) {
    f[nf++] = {CAN_EFF_FLAG, CAN_EFF_FLAG | CAN_RTR_FLAG};
  } else {
    for (const CanFilter& c : filters) {
      f[nf++] = {(c.id & CAN_EFF_MASK) | CAN_EFF_FLAG, (c.mask & CAN_EFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG};
    }
  }
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, f.data(),
                   static_cast<socklen_t>(nf * sizeof(can_filter))) < 0) {
    set_error("CAN_RAW_FILTER on", iface, errno);
    ::close(fd);
    return hal::Status::kBusError;
  }
  const can_err_mask_t err_mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED | CAN_ERR_TX_TIMEOUT;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    set_error("CAN_RAW_ERR_FILTER on", iface, errno);
    ::close(fd);
    return hal::Status::kBusError;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    set_error("bind to", iface, errno);
    ::close(fd);
    return hal::Status::kNoDevice;
  }
  fd_ = fd;
  state_ = hal::CanBusState::kActive;
  error_[0] = '\0';
  return hal::Status::kOk;
}

hal::Status SocketCan::send(const hal::CanFrame& frame) noexcept {
  if (fd_ < 0) return hal::Status::kClosed;
  if (frame.len > 8) return hal::Status::kInvalidArgument;
  can_frame cf{};
  cf.can_id = frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  if (frame.rtr) cf.can_id |= CAN_RTR_FLAG;
  cf.len = frame.len;
  std::memcpy(cf.data, frame.data, frame.len);
  const ssize_t n = ::send(fd_, &cf, sizeof cf, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof cf)) {
    ++counters_.tx_frames;
    return hal::Status::kOk;
  }
  if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK)) {
    ++counters_.tx_would_block;  // full TX queue: back-pressure, never block the loop
    return hal::Status::kWouldBlock;
  }
  ++counters_.tx_errors;
  if (n < 0 && (errno == ENETDOWN || errno == ENXIO || errno == ENODEV)) return hal::Status::kNoDevice;
  return hal::Status::kBusError;
}

void SocketCan::on_error_frame(uint32_t can_id, const uint8_t* data) noexcept {
  ++counters_.rx_error_frames;
  if (can_id & CAN_ERR_BUSOFF) {
    ++counters_.bus_off_events;
    state_ = hal::CanBusState::kBusOff;
  }
  if (can_id & CAN_ERR_RESTARTED) {
    ++counters_.restarts;
    state_ = hal::CanBusState::kActive;
  }
  if (can_id & CAN_ERR_CRTL) {
    const uint8_t c = data[1];
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      state_ = hal::CanBusState::kPassive;
    } else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      state_ = hal::CanBusState::kWarning;
    } else if (c & CAN_ERR_CRTL_ACTIVE) {
      state_ = hal::CanBusState::kActive;
    }
  }
}

bool SocketCan::wait_readable(int64_t timeout_ns) noexcept {
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_ns > 0 ? static_cast<int>((timeout_ns + 999'999) / 1'000'000) : 0;
  return ::poll(&p, 1, ms) > 0 && (p.revents & POLLIN) != 0;
}

hal::Status SocketCan::receive(hal::CanFrame& frame, int64_t timeout_ns) noexcept {
  if (fd_ < 0) return hal::Status::kClosed;
  if (timeout_ns > 0) {
    pollfd p{fd_, POLLIN, 0};
    const int ms = static_cast<int>((timeout_ns + 999'999) / 1'000'000);
    const int r = ::poll(&p, 1, ms);
    if (r == 0) return hal::Status::kNotReady;
    if (r < 0) return errno == EINTR ? hal::Status::kNotReady : hal::Status::kBusError;
  }
  can_frame cf{};
  const ssize_t n = ::recv(fd_, &cf, sizeof cf, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return hal::Status::kNotReady;
    ++counters_.rx_errors;
    return hal::Status::kBusError;
  }
  if (n != static_cast<ssize_t>(sizeof cf) || cf.len > 8) {
    ++counters_.rx_errors;
    return hal::Status::kBadData;
  }
  frame = hal::CanFrame{};
  frame.timestamp_ns = monotonic_ns();
  frame.len = cf.len;
  std::memcpy(frame.data, cf.data, cf.len);
  if (cf.can_id & CAN_ERR_FLAG) {
    frame.error = true;
    frame.extended = false;
    frame.id = cf.can_id & CAN_ERR_MASK;
    on_error_frame(frame.id, cf.data);
  } else {
    frame.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
    frame.rtr = (cf.can_id & CAN_RTR_FLAG) != 0;
    frame.id = frame.extended ? (cf.can_id & CAN_EFF_MASK) : (cf.can_id & CAN_SFF_MASK);
  }
  ++counters_.rx_frames;
  return hal::Status::kOk;
}

}  // namespace platform::linux_os
