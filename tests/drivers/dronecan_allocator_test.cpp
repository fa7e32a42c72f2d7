// Dynamic node-ID allocation server (docs/can.md): the ESC driver answers the anonymous Allocation requests a
// node without an ID sends (uavcan.protocol.dynamic_node_id.Allocation, type 1), frames written field by
// field as a peer stack sends them: CAN ID priority 30, a 14-bit discriminator, type bits 1, source 0;
// payload node_id (uint7) | first_part (bool), then at most 6 unique-ID bytes; tail byte start|end|tid.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <initializer_list>
#include <vector>

#include "drivers/dronecan/esc.hpp"
#include "drivers/dronecan/memory_bus.hpp"
#include "host_sim/chips/manual_clock.hpp"

namespace dc = drivers::dronecan;

namespace {

constexpr std::array<uint8_t, 16> kUid{0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88,
                                       0x99, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xF0, 0x0F};

struct AllocatorRig {
  dc::MemoryCanSegment seg;
  host_sim::chips::ManualClock clock;
  dc::MemoryCanEndpoint& peer = seg.endpoint(1);
  dc::Reassembler rx;  // the client's view: Allocation messages from the server
  dc::DroneCanEsc esc;
  uint8_t tid = 0;
  explicit AllocatorRig(bool enabled = true) : esc(seg.endpoint(0), clock, config(enabled)) {
    (void)rx.subscribe(dc::kAllocationId, dc::kAllocationSignature);
  }
  static dc::EscConfig config(bool enabled) {
    dc::EscConfig c;
    c.node_id = 10;
    c.allocator.enabled = enabled;
    c.allocator.first_node_id = 100;
    c.allocator.last_node_id = 110;
    c.node_info_client = false;
    return c;
  }
  /// One anonymous request frame: preferred node ID, first stage or not, the unique-ID bytes [from, to).
  void request(uint8_t preferred, bool first, int from, int to, uint16_t discriminator = 0x2A5) {
    hal::CanFrame f;
    f.id = dc::anonymous_can_id(30, discriminator, 1);
    f.extended = true;
    f.data[0] = static_cast<uint8_t>(preferred << 1 | (first ? 1 : 0));
    int n = 1;
    for (int i = from; i < to; ++i) f.data[static_cast<size_t>(n++)] = kUid[static_cast<size_t>(i)];
    f.data[static_cast<size_t>(n++)] = static_cast<uint8_t>(0xC0 | (tid++ & 31));  // start, end, toggle 0
    f.len = static_cast<uint8_t>(n);
    ASSERT_EQ(peer.send(f), hal::Status::kOk);
    esc.service();
  }
  /// The server's answers since the last call.
  std::vector<dc::Allocation> answers(std::vector<uint8_t>* sources = nullptr) {
    std::vector<dc::Allocation> out;
    hal::CanFrame f;
    while (peer.receive(f, 0) == hal::Status::kOk) {
      if (rx.feed(f, clock.now_ns()) != dc::RxResult::kComplete) continue;
      const dc::Transfer& t = rx.transfer();
      dc::Allocation a;
      EXPECT_TRUE(dc::decode_allocation(std::span<const uint8_t>(t.payload.data(), t.length), a));
      out.push_back(a);
      if (sources != nullptr) sources->push_back(t.source_node);
    }
    return out;
  }
  void node_status_from(uint8_t node) {
    dc::NodeStatus ns;
    std::array<uint8_t, dc::kNodeStatusBytes> p;
    const size_t len = dc::encode_node_status(ns, p);
    std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> f;
    const size_t n =
        dc::split_transfer(dc::message_can_id(24, dc::kNodeStatusId, node), dc::kNodeStatusSignature,
                           std::span<const uint8_t>(p.data(), len), 0, f);
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(peer.send(f[i]), hal::Status::kOk);
    esc.service();
  }
  /// The three stages with follow-up delays within FOLLOWUP_TIMEOUT_MS; the last answer.
  dc::Allocation allocate(uint8_t preferred, uint16_t discriminator = 0x2A5) {
    (void)answers();
    request(preferred, true, 0, 6, discriminator);
    clock.advance_ns(300'000'000);  // the client's random follow-up delay, at most 400 ms
    request(preferred, false, 6, 12, discriminator);
    clock.advance_ns(400'000'000);
    request(preferred, false, 12, 16, discriminator);
    const auto a = answers();
    return a.empty() ? dc::Allocation{} : a.back();
  }
};

bool echoes(const dc::Allocation& a, int n) {
  if (a.unique_id_length != n) return false;
  return std::equal(kUid.begin(), kUid.begin() + n, a.unique_id.begin());
}

}  // namespace

TEST(DroneCanAllocator, ThreeStageExchangeAllocatesFromTheTopOfTheRange) {
  AllocatorRig r;
  std::vector<uint8_t> src;
  r.request(0, true, 0, 6);
  auto a = r.answers(&src);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(src.at(0), 10) << "answered from our node ID (non-anonymous)";
  EXPECT_EQ(a[0].node_id, 0) << "no node ID until the full unique ID is in";
  EXPECT_TRUE(echoes(a[0], 6));
  r.clock.advance_ns(250'000'000);
  r.request(0, false, 6, 12);
  a = r.answers();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].node_id, 0);
  EXPECT_TRUE(echoes(a[0], 12)) << "a 13-byte answer: a multi-frame transfer with its CRC";
  r.clock.advance_ns(400'000'000);
  r.request(0, false, 12, 16);
  a = r.answers();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(echoes(a[0], 16));
  EXPECT_EQ(a[0].node_id, 110) << "no preference: the top of the range";
  EXPECT_EQ(r.esc.allocator().allocated(kUid), 110);
  EXPECT_EQ(r.esc.allocator().counters().allocations, 1u);
  EXPECT_EQ(r.esc.counters().allocation_sent, 3u);
  // The same node asking again (it restarted) gets the same ID.
  EXPECT_EQ(r.allocate(0).node_id, 110);
  EXPECT_EQ(r.allocate(104).node_id, 110) << "its earlier allocation wins over a new preference";
}

TEST(DroneCanAllocator, PreferredIdUnlessTakenByANodeInTheTable) {
  AllocatorRig r;
  r.node_status_from(105);  // a node with a static ID 105 is on the bus
  const dc::Allocation a = r.allocate(105);
  EXPECT_TRUE(echoes(a, 16));
  EXPECT_EQ(a.node_id, 106) << "105 is taken: the nearest free one above";
  AllocatorRig q;
  for (uint8_t id = 100; id <= 110; ++id)
    if (id != 102) q.node_status_from(id);
  EXPECT_EQ(q.allocate(107).node_id, 102) << "nothing free above 107: below";
  AllocatorRig full;
  for (uint8_t id = 100; id <= 110; ++id) full.node_status_from(id);
  EXPECT_EQ(full.allocate(0).node_id, 0) << "no free ID in the range: no answer";
  EXPECT_EQ(full.esc.allocator().counters().no_free_node_id, 1u);
  AllocatorRig out;
  EXPECT_EQ(out.allocate(42).node_id, 110) << "a preference outside the range is not honoured";
}

TEST(DroneCanAllocator, LateOrOrphanFollowUpsAreIgnored) {
  AllocatorRig r;
  r.request(0, false, 6, 12);  // a follow-up with no first stage
  EXPECT_TRUE(r.answers().empty());
  r.request(0, true, 0, 6);
  ASSERT_EQ(r.answers().size(), 1u);
  r.clock.advance_ns(600'000'000);  // beyond FOLLOWUP_TIMEOUT_MS (500 ms): the server has reset
  r.request(0, false, 6, 12);
  EXPECT_TRUE(r.answers().empty());
  r.clock.advance_ns(100'000'000);
  r.request(0, false, 12, 16);
  EXPECT_TRUE(r.answers().empty());
  EXPECT_EQ(r.esc.allocator().counters().ignored, 3u);
  EXPECT_EQ(r.esc.allocator().counters().allocations, 0u);
  // A new first stage starts again (a client's next request period).
  EXPECT_EQ(r.allocate(0).node_id, 110);
}

TEST(DroneCanAllocator, OffByDefaultAnAllocationRequestChangesNothing) {
  AllocatorRig r(/*enabled=*/false);
  EXPECT_EQ(r.allocate(0).node_id, 0);
  EXPECT_EQ(r.esc.counters().allocation_sent, 0u);
  EXPECT_EQ(r.esc.nodes().known_count(), 0u);
  dc::EscConfig bad = AllocatorRig::config(true);
  bad.allocator.first_node_id = 120;
  bad.allocator.last_node_id = 110;
  EXPECT_STREQ(dc::validate(bad), "node ID range: first must not be above last");
  bad.allocator.first_node_id = 0;
  EXPECT_STREQ(dc::validate(bad), "node ID range must be within 1..127");
}
