#include "host_sim/can_esc_node.hpp"

#include <cmath>

#include "drivers/dronecan/codec.hpp"
#include "host_sim/plant.hpp"

namespace host_sim {
namespace dc = drivers::dronecan;

CanEscNode::CanEscNode(hal::CanBus& bus, const CanEscNodeConfig& config) noexcept : bus_(bus), cfg_(config) {
  (void)rx_.subscribe(dc::kRawCommandId, dc::kRawCommandSignature);
}

void CanEscNode::poll(int64_t now_ns) noexcept {
  for (int i = 0; i < 256; ++i) {
    hal::CanFrame f;
    if (bus_.receive(f, 0) != hal::Status::kOk) break;
    if (rx_.feed(f, now_ns) != dc::RxResult::kComplete) continue;
    const dc::Transfer& t = rx_.transfer();
    dc::RawCommand m;
    if (!dc::decode_raw_command(std::span<const uint8_t>(t.payload.data(), t.length), m)) continue;
    for (size_t k = 0; k < 8; ++k) {
      const uint8_t e = cfg_.esc_index[k];
      u_[static_cast<Eigen::Index>(k)] =
          e < m.count ? static_cast<double>(m.cmd[e]) / dc::kRawCommandMax : 0.0;
    }
    last_command_ns_ = now_ns;
    have_command_ = true;
    ++commands_rx_;
  }
  if (!have_command_ || now_ns - last_command_ns_ > cfg_.command_timeout_ns) u_.setZero();
  if (now_ns >= next_status_ns_) {
    publish_status(now_ns);
    next_status_ns_ = now_ns + cfg_.status_period_ns;
  }
}

void CanEscNode::step(int64_t now_ns, Plant& plant) noexcept {
  poll(now_ns);
  plant.set_commands(u_);
}

void CanEscNode::publish_status(int64_t /*now_ns*/) noexcept {
  for (size_t k = 0; k < 8; ++k) {
    if (fault_[k] == EscFault::kSilent) continue;
    if (fault_[k] == EscFault::kErrorBurst) errors_[k] += 100;
    const double u = u_[static_cast<Eigen::Index>(k)];
    dc::EscStatus st;
    st.error_count = errors_[k];
    st.voltage_v = static_cast<float>(cfg_.bus_voltage_v);
    st.current_a = static_cast<float>(20.0 * u * u);
    st.temperature_k = 300.0f;
    st.rpm = static_cast<int32_t>(std::lround(u * cfg_.max_rpm));
    st.power_rating_pct = static_cast<uint8_t>(std::lround(std::fabs(u) * 100.0));
    st.esc_index = cfg_.esc_index[k];
    std::array<uint8_t, dc::kEscStatusBytes> p;
    (void)dc::encode_esc_status(st, p);
    std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> frames;
    const auto node = static_cast<uint8_t>(cfg_.first_node_id + k);
    const size_t n = dc::split_transfer(dc::message_can_id(16, dc::kEscStatusId, node),
                                        dc::kEscStatusSignature, p, tid_[k], frames);
    tid_[k] = dc::next_transfer_id(tid_[k]);
    bool ok = true;
    for (size_t i = 0; i < n && ok; ++i) ok = bus_.send(frames[i]) == hal::Status::kOk;
    if (ok) ++status_tx_;
  }
}

}  // namespace host_sim
