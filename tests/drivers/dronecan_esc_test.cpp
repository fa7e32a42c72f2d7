// DroneCanEsc over an in-memory CAN segment: command mapping, frames on the wire, telemetry → health → failed
// mask, back-pressure, NodeStatus, ArmingStatus/SafetyState.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "drivers/dronecan/esc.hpp"
#include "drivers/dronecan/memory_bus.hpp"
#include "host_sim/can_esc_node.hpp"

namespace dc = drivers::dronecan;

namespace {

class FakeClock final : public hal::Clock {
 public:
  int64_t now_ns() noexcept override { return t; }
  void sleep_until_ns(int64_t d) noexcept override { t = std::max(t, d); }
  int64_t t = 1'000'000'000;
};

struct DroneCanEscRig {
  dc::MemoryCanSegment seg;
  FakeClock clock;
  dc::MemoryCanEndpoint& fw = seg.endpoint(0);
  dc::MemoryCanEndpoint& esc = seg.endpoint(1);
  dc::Reassembler rx;  // decodes what the firmware sent, as an ESC would
  DroneCanEscRig() {
    (void)rx.subscribe(dc::kRawCommandId, dc::kRawCommandSignature);
    (void)rx.subscribe(dc::kNodeStatusId, dc::kNodeStatusSignature);
  }
  // Drains the ESC endpoint; returns the last RawCommand seen (count 0 when none) and counts NodeStatus.
  dc::RawCommand last_command(int* node_status = nullptr) {
    dc::RawCommand out;
    hal::CanFrame f;
    while (esc.receive(f, 0) == hal::Status::kOk) {
      if (rx.feed(f, clock.t) != dc::RxResult::kComplete) continue;
      const auto& t = rx.transfer();
      if (t.type_id == dc::kRawCommandId) {
        EXPECT_TRUE(dc::decode_raw_command(std::span<const uint8_t>(t.payload.data(), t.length), out));
      } else if (node_status != nullptr) {
        ++*node_status;
      }
    }
    return out;
  }
  void send_status(uint8_t esc_index, uint32_t errors, uint8_t node, uint8_t tid) {
    dc::EscStatus s;
    s.esc_index = esc_index;
    s.error_count = errors;
    s.voltage_v = 16.0f;
    std::array<uint8_t, dc::kEscStatusBytes> p;
    (void)dc::encode_esc_status(s, p);
    std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> f;
    const size_t n = dc::split_transfer(dc::message_can_id(16, dc::kEscStatusId, node),
                                        dc::kEscStatusSignature, p, tid, f);
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(esc.send(f[i]), hal::Status::kOk);
  }
};

constexpr std::array<double, 8> kU{0.5, -0.5, 1.0, -1.0, 0.0, 2.0, 0.25, -0.25};

}  // namespace

TEST(DroneCanEsc, ValidateNamesTheField) {
  dc::EscConfig c;
  EXPECT_EQ(dc::validate(c), nullptr);
  c.node_id = 0;
  EXPECT_STREQ(dc::validate(c), "node_id must be 1..127");
  c = {};
  c.esc_index[3] = c.esc_index[2];
  EXPECT_STREQ(dc::validate(c), "esc_index values must be distinct");
}

TEST(DroneCanEsc, MapsCommandsWithReversedAndOneWay) {
  dc::EscConfig c;
  c.reversed[1] = true;
  c.one_way[3] = true;
  c.one_way[6] = true;
  const dc::RawCommand m = dc::DroneCanEsc::build_command(c, kU);
  ASSERT_EQ(m.count, 8);
  EXPECT_EQ(m.cmd[0], 4096);  // round(0.5 × 8191) = 4095.5 → 4096
  EXPECT_EQ(m.cmd[1], 4096);  // reversed
  EXPECT_EQ(m.cmd[2], 8191);
  EXPECT_EQ(m.cmd[3], 0);  // one-way clamps negative to 0
  EXPECT_EQ(m.cmd[4], 0);
  EXPECT_EQ(m.cmd[5], 8191);  // clamped
  EXPECT_EQ(m.cmd[6], 2048);
  EXPECT_EQ(m.cmd[7], -2048);
  std::array<double, 8> nan_u{};
  nan_u[0] = std::nan("");
  EXPECT_EQ(dc::DroneCanEsc::build_command(c, nan_u).cmd[0], 0);
  c.esc_index = {7, 6, 5, 4, 3, 2, 1, 0};  // wiring permutation
  EXPECT_EQ(dc::DroneCanEsc::build_command(c, kU).cmd[7], 4096);
}

TEST(DroneCanEsc, DisarmedSendsZeroArmedSendsCommands) {
  DroneCanEscRig r;
  dc::EscConfig c;
  c.expect_status = false;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  ASSERT_EQ(esc.write(kU), hal::Status::kOk);
  dc::RawCommand m = r.last_command();
  ASSERT_EQ(m.count, 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(m.cmd[static_cast<size_t>(i)], 0);
  ASSERT_EQ(esc.arm(), hal::Status::kOk);
  ASSERT_EQ(esc.write(kU), hal::Status::kOk);
  m = r.last_command();
  EXPECT_EQ(m.cmd[2], 8191);
  EXPECT_EQ(m.cmd[3], -8191);
  esc.disarm();  // disarm sends neutral at once
  m = r.last_command();
  EXPECT_EQ(m.cmd[2], 0);
  // Three frames per 8-ESC command; transfer IDs advance by one per transfer.
  // NodeStatus + 3 commands + ArmingStatus and SafetyState at the first service(), at arm() and at disarm().
  EXPECT_EQ(esc.counters().tx_transfers, 10u);
  EXPECT_EQ(esc.counters().arming_status_sent, 3u);
  EXPECT_EQ(esc.counters().safety_state_sent, 3u);
}

TEST(DroneCanEsc, FullTxQueueDropsTheCommandAndCounts) {
  DroneCanEscRig r;
  dc::EscConfig c;
  c.expect_status = false;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  ASSERT_EQ(esc.arm(), hal::Status::kOk);
  r.fw.set_tx_full(true);
  EXPECT_EQ(esc.write(kU), hal::Status::kWouldBlock);
  EXPECT_GE(esc.counters().tx_dropped, 1u);
  r.fw.set_tx_full(false);
  std::array<double, 8> newer{};
  newer[0] = 1.0;
  ASSERT_EQ(esc.write(newer), hal::Status::kOk);
  EXPECT_EQ(r.last_command().cmd[0], 8191);  // the newest command went out
}

TEST(DroneCanEsc, StatusFeedsHealthAndTimeoutSetsFailedMask) {
  DroneCanEscRig r;
  dc::EscConfig c;
  c.status_timeout_ns = 300'000'000;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  ASSERT_EQ(esc.arm(), hal::Status::kOk);
  uint8_t tid = 0;
  for (int step = 0; step < 10; ++step) {  // 1 s at 10 Hz: every ESC but #5 reports
    r.clock.t += 100'000'000;
    for (uint8_t e = 0; e < 8; ++e) {
      if (e != 5) r.send_status(e, 0, static_cast<uint8_t>(20 + e), tid);
    }
    tid = dc::next_transfer_id(tid);
    ASSERT_EQ(esc.write(kU), hal::Status::kOk);
  }
  EXPECT_EQ(esc.failed_mask(), 1u << 5);
  EXPECT_TRUE(esc.health(0).seen);
  EXPECT_EQ(esc.health(0).last.voltage_v, 16.0f);
  EXPECT_EQ(esc.counters().rx_status, 70u);
  EXPECT_EQ(esc.counters().rx_rejected, 0u);
  esc.disarm();
  esc.service();
  EXPECT_EQ(esc.failed_mask(), 0u);  // nothing is failed while disarmed
}

TEST(DroneCanEsc, ErrorCountGrowthLatchesFailure) {
  DroneCanEscRig r;
  dc::EscConfig c;
  c.max_error_growth_per_s = 10;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  ASSERT_EQ(esc.arm(), hal::Status::kOk);
  uint8_t tid = 0;
  for (int step = 0; step < 25; ++step) {
    r.clock.t += 100'000'000;
    for (uint8_t e = 0; e < 8; ++e)
      r.send_status(e, e == 2 ? static_cast<uint32_t>(step * 5) : 3u, 20 + e, tid);
    tid = dc::next_transfer_id(tid);
    ASSERT_EQ(esc.write(kU), hal::Status::kOk);
  }
  EXPECT_EQ(esc.failed_mask(), 1u << 2);   // 50 errors/s on ESC 2
  ASSERT_EQ(esc.arm(), hal::Status::kOk);  // re-arming clears the latch
  esc.service();
  EXPECT_EQ(esc.failed_mask(), 0u);
}

TEST(DroneCanEsc, RejectsCorruptedStatusAndSurvivesErrorFrames) {
  DroneCanEscRig r;
  dc::EscConfig c;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  dc::EscStatus s;
  s.esc_index = 0;
  std::array<uint8_t, dc::kEscStatusBytes> p;
  (void)dc::encode_esc_status(s, p);
  std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> f;
  ASSERT_EQ(
      dc::split_transfer(dc::message_can_id(16, dc::kEscStatusId, 20), dc::kEscStatusSignature, p, 0, f), 3u);
  f[1].data[0] ^= 0x80;
  for (int i = 0; i < 3; ++i) ASSERT_EQ(r.esc.send(f[static_cast<size_t>(i)]), hal::Status::kOk);
  hal::CanFrame err;
  err.error = true;
  err.id = 0x40;  // bus-off class
  (void)r.fw.inject(err);
  esc.service();
  EXPECT_EQ(esc.counters().rx_bad_crc, 1u);
  EXPECT_EQ(esc.counters().rx_error_frames, 1u);
  EXPECT_FALSE(esc.health(0).seen);
  r.fw.set_state(hal::CanBusState::kBusOff);
  EXPECT_EQ(esc.arm(), hal::Status::kBusError);  // refuses to arm on a dead bus
}

TEST(DroneCanEsc, PublishesNodeStatusAtOneHertz) {
  DroneCanEscRig r;
  dc::EscConfig c;
  c.expect_status = false;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  int node_status = 0;
  for (int i = 0; i < 50; ++i) {  // 5 s at 10 Hz
    esc.service();
    r.clock.t += 100'000'000;
    (void)r.last_command(&node_status);
  }
  EXPECT_EQ(node_status, 5);
  EXPECT_EQ(esc.counters().node_status_sent, 5u);
}

TEST(DroneCanEsc, StatusFromAnonymousSourceChangesNothing) {
  // A full esc.Status for esc_index 3 sent from source node 0: on the wire an anonymous frame of type 2 (the
  // low bits of 1034) that also breaks the single-frame rule. The armed thruster stays without telemetry and
  // times out as if nothing had been received.
  DroneCanEscRig r;
  dc::EscConfig c;
  c.status_timeout_ns = 300'000'000;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  ASSERT_EQ(esc.arm(), hal::Status::kOk);
  uint8_t tid = 0;
  for (int step = 0; step < 5; ++step) {  // 0.5 s at 10 Hz
    r.clock.t += 100'000'000;
    for (uint8_t e = 0; e < 8; ++e) r.send_status(e, 0, e == 3 ? 0 : static_cast<uint8_t>(20 + e), tid);
    tid = dc::next_transfer_id(tid);
    ASSERT_EQ(esc.write(kU), hal::Status::kOk);
  }
  EXPECT_FALSE(esc.health(3).seen);
  EXPECT_EQ(esc.failed_mask(), 1u << 3);
  EXPECT_EQ(esc.counters().rx_status, 35u);
  EXPECT_EQ(esc.counters().rx_rejected, 0u);  // ignored, not a transport error
}

TEST(DroneCanEsc, ErrorCountResetByAnEscRestartIsNotGrowth) {
  // ESC 4 reports error_count 100 for 1 s, restarts (its counter reset to 0, as the Status DSDL says it is on
  // restart), then counts 0, 1, 2, ... at 5 errors/s: below the 10/s limit. The drop 100 -> 0 used to be a
  // modular growth of 4 294 967 196 and latched the thruster failed until the next arm.
  DroneCanEscRig r;
  dc::EscConfig c;
  c.max_error_growth_per_s = 10;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  ASSERT_EQ(esc.arm(), hal::Status::kOk);
  uint8_t tid = 0;
  for (int step = 0; step < 40; ++step) {  // 4 s at 10 Hz
    r.clock.t += 100'000'000;
    const uint32_t e4 = step < 10 ? 100u : static_cast<uint32_t>((step - 10) / 2);
    for (uint8_t e = 0; e < 8; ++e) r.send_status(e, e == 4 ? e4 : 3u, 20 + e, tid);
    tid = dc::next_transfer_id(tid);
    ASSERT_EQ(esc.write(kU), hal::Status::kOk);
    ASSERT_EQ(esc.failed_mask(), 0u) << "step " << step;
  }
  EXPECT_EQ(esc.health(4).counter_resets, 1u);
  EXPECT_EQ(esc.counters().esc_counter_resets, 1u);
  EXPECT_EQ(esc.health(4).last.error_count, 14u);
  // A restart does not hide a real burst: from 14 the counter drops to 0 and then climbs to 60 in 1 s.
  for (int step = 0; step < 12; ++step) {
    r.clock.t += 100'000'000;
    for (uint8_t e = 0; e < 8; ++e)
      r.send_status(e, e == 4 ? static_cast<uint32_t>(step * 5) : 3u, 20 + e, tid);
    tid = dc::next_transfer_id(tid);
    ASSERT_EQ(esc.write(kU), hal::Status::kOk);
  }
  EXPECT_EQ(esc.health(4).counter_resets, 2u);
  EXPECT_EQ(esc.failed_mask(), 1u << 4);  // 50 errors/s after the restart
}

TEST(DroneCanEsc, DuplicatedFramesOnTheBusLoseNoStatus) {
  // Each ESC's 3-frame Status arrives with its middle frame twice: every transfer still completes.
  DroneCanEscRig r;
  dc::EscConfig c;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  ASSERT_EQ(esc.arm(), hal::Status::kOk);
  for (uint8_t tid = 0; tid < 10; ++tid) {  // 1 s at 10 Hz
    r.clock.t += 100'000'000;
    for (uint8_t e = 0; e < 8; ++e) {
      dc::EscStatus s;
      s.esc_index = e;
      s.error_count = 3;
      std::array<uint8_t, dc::kEscStatusBytes> p;
      (void)dc::encode_esc_status(s, p);
      std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> f;
      ASSERT_EQ(dc::split_transfer(dc::message_can_id(16, dc::kEscStatusId, 20 + e), dc::kEscStatusSignature,
                                   p, tid, f),
                3u);
      for (size_t i : {0u, 1u, 1u, 2u}) ASSERT_EQ(r.esc.send(f[i]), hal::Status::kOk);
    }
    ASSERT_EQ(esc.write(kU), hal::Status::kOk);
  }
  EXPECT_EQ(esc.counters().rx_status, 80u);
  EXPECT_EQ(esc.counters().rx_rejected, 80u);  // the 80 copies, refused one by one
  EXPECT_EQ(esc.counters().last_reject, dc::RxResult::kWrongToggle);
  EXPECT_EQ(esc.failed_mask(), 0u);
}

TEST(DroneCanEsc, BroadcastsArmingStatusAndSafetyStateAtTwoHertzFollowingArmed) {
  // 5 s of service() at 100 Hz, armed from 1.005 s to 3.005 s. What an ESC hears, decoded by a receiver that
  // knows only the DSDL: uavcan.equipment.safety.ArmingStatus (1100, uint8: 0 disarmed, 255 fully armed) and
  // ardupilot.indication.SafetyState (20000, uint8: 0 safety on, 255 safety off).
  DroneCanEscRig r;
  dc::EscConfig c;
  c.expect_status = false;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  dc::Reassembler rx;
  ASSERT_TRUE(rx.subscribe(dc::kArmingStatusId, dc::kArmingStatusSignature));
  ASSERT_TRUE(rx.subscribe(dc::kSafetyStateId, dc::kSafetyStateSignature));
  ASSERT_TRUE(rx.subscribe(dc::kRawCommandId, dc::kRawCommandSignature));
  struct Heard {
    int64_t t;
    uint16_t type;
    uint8_t value;
  };
  std::vector<Heard> heard;
  int64_t first_nonzero_command_ns = -1;
  const int64_t t0 = r.clock.t;
  for (int i = 0; i < 500; ++i) {
    if (i == 100) {
      ASSERT_EQ(esc.arm(), hal::Status::kOk);
    }
    if (i == 300) esc.disarm();
    ASSERT_EQ(esc.write(kU), hal::Status::kOk);
    hal::CanFrame f;
    while (r.esc.receive(f, 0) == hal::Status::kOk) {
      if (rx.feed(f, r.clock.t) != dc::RxResult::kComplete) continue;
      const dc::Transfer& t = rx.transfer();
      if (t.type_id == dc::kRawCommandId) {
        dc::RawCommand m;
        ASSERT_TRUE(dc::decode_raw_command(std::span<const uint8_t>(t.payload.data(), t.length), m));
        if (m.cmd[0] != 0 && first_nonzero_command_ns < 0) first_nonzero_command_ns = r.clock.t;
        if (m.cmd[0] != 0) {  // an armed command: the last ArmingStatus heard said armed
          ASSERT_FALSE(heard.empty());
          EXPECT_EQ(heard.back().value, 255);
        }
        continue;
      }
      ASSERT_EQ(t.length, 1u);
      EXPECT_EQ(t.priority, 16);
      heard.push_back({r.clock.t - t0, t.type_id, t.payload[0]});
    }
    r.clock.t += 10'000'000;
  }
  std::vector<int64_t> arming_t;
  for (const Heard& h : heard) {
    const bool armed = h.t >= 1'000'000'000 && h.t < 3'000'000'000;
    EXPECT_EQ(h.value, armed ? 255 : 0) << "type " << h.type << " at " << h.t;
    if (h.type == dc::kArmingStatusId) arming_t.push_back(h.t);
  }
  EXPECT_EQ(esc.counters().arming_status_sent, arming_t.size());
  EXPECT_EQ(esc.counters().safety_state_sent, arming_t.size());  // one SafetyState beside each ArmingStatus
  // 2 Hz: never more than 500 ms between two, 10 in 5 s (0, 0.5 s disarmed; at arm() 1.0 s, then 1.5, 2.0,
  // 2.5 armed; at disarm() 3.0 s, then 3.5, 4.0, 4.5), each state change heard at once.
  for (size_t i = 1; i < arming_t.size(); ++i) EXPECT_LE(arming_t[i] - arming_t[i - 1], 500'000'000) << i;
  EXPECT_EQ(arming_t.size(), 10u);
  EXPECT_NE(std::find(arming_t.begin(), arming_t.end(), 1'000'000'000), arming_t.end());  // at arm()
  EXPECT_NE(std::find(arming_t.begin(), arming_t.end(), 3'000'000'000), arming_t.end());  // at disarm()
  EXPECT_EQ(first_nonzero_command_ns - t0, 1'000'000'000);
}

TEST(DroneCanEsc, TwoNodesClaimingOneEscIndexRefuseArmingAndFailTheThruster) {
  // ESC 3 is node 23; a second node, 42, also sends esc.Status with esc_index 3 (two ESCs configured alike).
  DroneCanEscRig r;
  dc::EscConfig c;
  c.status_timeout_ns = 500'000'000;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  uint8_t tid = 0;
  const auto step = [&](bool node23, bool node42) {
    r.clock.t += 100'000'000;
    for (uint8_t e = 0; e < 8; ++e) {
      if (e != 3 || node23) r.send_status(e, 3, static_cast<uint8_t>(20 + e), tid);
    }
    if (node42) r.send_status(3, 0, 42, tid);
    tid = dc::next_transfer_id(tid);
    ASSERT_EQ(esc.write(kU), hal::Status::kOk);
  };
  for (int i = 0; i < 10; ++i) step(true, true);
  EXPECT_EQ(esc.arm(), hal::Status::kBadData);
  EXPECT_STREQ(esc.arm_refusal(), "ESC index 3 used by nodes 23, 42");
  EXPECT_FALSE(esc.armed());
  EXPECT_EQ(esc.counters().rx_foreign_status, 10u);
  EXPECT_EQ(esc.health(3).node_id, 23);
  // Node 42 goes quiet: 0.6 s later (> status_timeout) the vehicle arms.
  for (int i = 0; i < 6; ++i) step(true, false);
  ASSERT_EQ(esc.arm(), hal::Status::kOk) << esc.arm_refusal();
  EXPECT_STREQ(esc.arm_refusal(), "");
  for (int i = 0; i < 3; ++i) step(true, false);
  EXPECT_EQ(esc.failed_mask(), 0u);
  // Armed, node 42 speaks again: thruster 3 is failed while it does (its telemetry cannot be trusted)...
  step(true, true);
  EXPECT_EQ(esc.failed_mask(), 1u << 3);
  for (int i = 0; i < 6; ++i) step(true, false);
  EXPECT_EQ(esc.failed_mask(), 0u);  // ...and not latched once it is gone
  // The real ESC 3 dies; node 42's Status does not clear the failure (it used to).
  for (int i = 0; i < 8; ++i) step(false, true);
  EXPECT_EQ(esc.failed_mask(), 1u << 3);
  EXPECT_EQ(esc.health(3).node_id, 23);
  // Disarmed, with node 23 silent beyond the timeout, node 42 becomes ESC 3 (a re-addressed ESC) and arms.
  esc.disarm();
  for (int i = 0; i < 7; ++i) step(false, true);
  EXPECT_EQ(esc.health(3).node_id, 42);
  EXPECT_EQ(esc.arm(), hal::Status::kOk) << esc.arm_refusal();
  EXPECT_EQ(esc.failed_mask(), 0u);
}

namespace {

hal::CanFrame cansend_frame(uint32_t id, std::initializer_list<uint8_t> data) {
  hal::CanFrame f;
  f.id = id;
  f.len = static_cast<uint8_t>(data.size());
  size_t i = 0;
  for (uint8_t b : data) f.data[i++] = b;
  return f;
}

/// The firmware's driver on endpoint 0 and eight simulated ESC nodes (host_sim::CanEscNode, nodes 20..27) on
/// endpoint 1, stepped at 100 Hz.
struct NodeRig {
  dc::MemoryCanSegment seg;
  FakeClock clock;
  dc::DroneCanEsc esc;
  host_sim::CanEscNode node;
  explicit NodeRig(const dc::EscConfig& c = {})
      : esc(seg.endpoint(0), clock, c), node(seg.endpoint(1), host_sim::CanEscNodeConfig{}) {}
  /// Steps for `s` seconds; returns the OR of failed_mask() over every step.
  uint8_t run(double s) {
    uint8_t failed = 0;
    for (int i = 0; i < static_cast<int>(s * 100.0 + 0.5); ++i) {
      EXPECT_EQ(esc.write(kU), hal::Status::kOk);
      failed = static_cast<uint8_t>(failed | esc.failed_mask());
      clock.t += 10'000'000;
      node.poll(clock.t);
    }
    return failed;
  }
};

}  // namespace

TEST(DroneCanEsc, AnswersGetNodeInfoFromAPeer) {
  // A GetNodeInfo request as a peer tool sends it: node 127 → 10 (us), priority 30, transfer ID 5, empty
  // (one frame, tail byte only: cansend 1E018AFF#C5). The response goes back to 127 with the same priority
  // and transfer ID, in 8 frames (41 fixed bytes + "org.rovctl.fw" + CRC).
  DroneCanEscRig r;
  dc::EscConfig c;
  c.expect_status = false;
  c.node_info_client = false;
  c.unique_id[0] = 0xAB;
  dc::DroneCanEsc esc(r.fw, r.clock, c);
  r.clock.t += 2'500'000'000;  // uptime 2 s
  ASSERT_EQ(r.esc.send(cansend_frame(0x1E018AFFu, {0xC5})), hal::Status::kOk);
  ASSERT_EQ(r.esc.send(cansend_frame(0x1E018BFFu, {0xC6})), hal::Status::kOk);  // to node 11: not ours
  esc.service();
  dc::Reassembler tool;
  ASSERT_TRUE(tool.subscribe_service(dc::kGetNodeInfoId, dc::kGetNodeInfoSignature, false));
  tool.set_local_node(127);
  int responses = 0, frames = 0;
  hal::CanFrame f;
  dc::NodeInfo m;
  while (r.esc.receive(f, 0) == hal::Status::kOk) {
    const auto id = dc::parse_can_id(f.id);
    if (!id.service) continue;
    ++frames;
    EXPECT_EQ(f.id, dc::service_can_id(30, dc::kGetNodeInfoId, false, 127, 10));
    if (tool.feed(f, r.clock.t) != dc::RxResult::kComplete) continue;
    ++responses;
    EXPECT_EQ(tool.transfer().transfer_id, 5);
    ASSERT_TRUE(dc::decode_get_node_info_response(
        std::span<const uint8_t>(tool.transfer().payload.data(), tool.transfer().length), m));
  }
  EXPECT_EQ(responses, 1);
  EXPECT_EQ(frames, 8);
  EXPECT_STREQ(m.name.data(), "org.rovctl.fw");
  EXPECT_EQ(m.status.uptime_sec, 2u);
  EXPECT_EQ(m.status.health, dc::NodeHealth::kOk);
  EXPECT_EQ(m.status.mode, dc::NodeMode::kOperational);
  EXPECT_EQ(m.hardware.unique_id[0], 0xAB);
  EXPECT_EQ(esc.counters().node_info_served, 1u);
}

TEST(DroneCanEsc, NodeTableListsEveryEscNodeWithItsNodeInfo) {
  NodeRig r;
  (void)r.run(3.0);
  const dc::NodeTable& t = r.esc.nodes();
  EXPECT_EQ(t.known_count(), 8u);
  EXPECT_EQ(t.online_count(r.clock.t), 8u);
  for (uint8_t n = 20; n < 28; ++n) {
    const dc::NodeEntry& e = t.entry(n);
    ASSERT_TRUE(e.info_valid) << int(n);
    EXPECT_STREQ(e.info.name.data(), host_sim::kSimEscNodeName);
    EXPECT_EQ(e.info.software.major, 1);
    EXPECT_EQ(e.info.software.minor, 2);
    EXPECT_EQ(e.info.hardware.major, 3);
    EXPECT_EQ(e.info.hardware.minor, 4);
    EXPECT_EQ(e.info.hardware.unique_id[15], n);
    EXPECT_EQ(e.requests_sent, 1u);  // asked once, answered
    EXPECT_EQ(e.status.health, dc::NodeHealth::kOk);
    EXPECT_GE(e.status.uptime_sec, 2u);
    EXPECT_GE(e.node_status_count, 3u);  // 1 Hz
  }
  EXPECT_EQ(r.esc.counters().node_info_requests_sent, 8u);
  EXPECT_EQ(r.esc.counters().node_info_responses, 8u);
  EXPECT_EQ(r.node.node_info_served(), 8u);
  EXPECT_EQ(r.esc.counters().rx_rejected, 0u);
}

TEST(DroneCanEsc, EscRestartIsNotAFailure) {
  // ESC 3 restarts while armed: its uptime starts again from 0, error_count and transfer IDs too, and Status
  // goes on. No thruster is failed at any step; the table counts the restart and asks the node again.
  NodeRig r;
  (void)r.run(1.5);
  ASSERT_EQ(r.esc.arm(), hal::Status::kOk);
  EXPECT_EQ(r.run(2.0), 0u);
  r.node.restart(3, r.clock.t);
  EXPECT_EQ(r.run(3.0), 0u);
  const dc::NodeEntry& e = r.esc.nodes().entry(23);
  EXPECT_EQ(e.restarts, 1u);
  EXPECT_EQ(r.esc.counters().node_restarts, 1u);
  EXPECT_EQ(e.requests_sent, 2u);  // once at start, once after the restart
  EXPECT_TRUE(e.info_valid);
  EXPECT_LE(e.status.uptime_sec, 3u);
  EXPECT_EQ(r.esc.failed_mask(), 0u);
  EXPECT_FALSE(r.esc.health(3).node_offline);
}

TEST(DroneCanEsc, EscNodeOfflineOrCriticalFailsTheArmedThruster) {
  // Status timeout off: only NodeStatus monitoring can fail a thruster here.
  dc::EscConfig c;
  c.expect_status = false;
  NodeRig r(c);
  (void)r.run(1.5);
  r.node.set_fault(2, host_sim::EscFault::kCritical);  // node 22: NodeStatus health CRITICAL
  EXPECT_EQ(r.run(1.1), 0u);                           // disarmed: nothing is failed
  EXPECT_TRUE(r.esc.health(2).node_critical);
  // Arming with a CRITICAL ESC is refused: it would fail its thruster at once.
  EXPECT_EQ(r.esc.arm(), hal::Status::kTimeout);
  EXPECT_STREQ(r.esc.arm_refusal(), "thruster 3 ESC critical (node 22)");
  r.node.set_fault(2, host_sim::EscFault::kNone);
  r.node.set_fault(5, host_sim::EscFault::kOffline);  // nothing more from node 25
  EXPECT_EQ(r.run(1.1), 0u);
  ASSERT_EQ(r.esc.arm(), hal::Status::kOk) << r.esc.arm_refusal();  // node 25 silent 1.1 s: still online
  r.node.set_fault(2, host_sim::EscFault::kCritical);
  (void)r.run(1.05);
  EXPECT_EQ(r.esc.failed_mask(), 1u << 2);  // CRITICAL at its next NodeStatus; node 25 silent 2.15 s, online
  (void)r.run(1.0);                         // beyond 3 s without NodeStatus from node 25
  EXPECT_EQ(r.esc.failed_mask(), (1u << 2) | (1u << 5));
  EXPECT_TRUE(r.esc.health(5).node_offline);
  EXPECT_FALSE(r.esc.nodes().online(25, r.clock.t));
  // Both recover: the driver does not latch these (the loop's thruster-failure path decides what stays
  // failed).
  r.node.set_fault(5, host_sim::EscFault::kNone);
  r.node.set_fault(2, host_sim::EscFault::kNone);
  (void)r.run(1.1);
  EXPECT_EQ(r.esc.failed_mask(), 0u);
  EXPECT_EQ(r.esc.nodes().entry(25).offline_events, 1u);
  // Disarmed with node 25 offline: arming is refused naming it, and allowed once it is back.
  r.esc.disarm();
  r.node.set_fault(5, host_sim::EscFault::kOffline);
  (void)r.run(3.2);
  EXPECT_EQ(r.esc.arm(), hal::Status::kTimeout);
  EXPECT_STREQ(r.esc.arm_refusal(), "thruster 6 ESC offline (node 25)");
  r.node.set_fault(5, host_sim::EscFault::kNone);
  (void)r.run(1.1);
  EXPECT_EQ(r.esc.arm(), hal::Status::kOk) << r.esc.arm_refusal();
  r.esc.disarm();
  // monitor_node_status = false: a CRITICAL ESC is not failed.
  c.monitor_node_status = false;
  NodeRig off(c);
  (void)off.run(1.5);
  off.node.set_fault(2, host_sim::EscFault::kCritical);
  ASSERT_EQ(off.esc.arm(), hal::Status::kOk);
  EXPECT_EQ(off.run(1.5), 0u);
}

TEST(DroneCanEsc, TelemetryFromEscStatus) {
  NodeRig r;
  EXPECT_FALSE(r.esc.telemetry(0, r.clock.t).valid);
  (void)r.run(0.5);
  ASSERT_EQ(r.esc.arm(), hal::Status::kOk);
  (void)r.run(1.0);
  const hal::EscTelemetry t = r.esc.telemetry(0, r.clock.t);  // kU[0] = 0.5
  ASSERT_TRUE(t.valid);
  EXPECT_EQ(t.node_id, 20);
  EXPECT_LE(t.age_ns, 60'000'000);  // Status at 20 Hz
  EXPECT_FLOAT_EQ(t.voltage_v, 16.0f);
  EXPECT_NEAR(t.current_a, 5.0f, 0.01f);       // the simulated ESC: 20 A · u²
  EXPECT_NEAR(t.temperature_c, 26.85f, 0.2f);  // 300 K in float16
  EXPECT_EQ(t.rpm, 1750);                      // 3500 rpm · u
  EXPECT_EQ(t.power_rating_pct, 50);
  EXPECT_EQ(r.esc.telemetry(3, r.clock.t).rpm, -3500);  // kU[3] = -1
  EXPECT_GE(t.reports, 20u);
  EXPECT_EQ(r.esc.esc_telemetry(0).rpm, 1750);  // the hal::ThrusterOutput view
  EXPECT_FALSE(r.esc.telemetry(8, r.clock.t).valid);
}
