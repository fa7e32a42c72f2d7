#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "firmware/link/mavlink_link.hpp"
#include "firmware/link/mavlink_messages.hpp"
#include "platform/linux/linux_clock.hpp"
#include "tests/support/udp_topside.hpp"

namespace firmware::link {
namespace {

/// A ground station on loopback: heartbeats to the link, reads what it sends.
class Gcs {
 public:
  explicit Gcs(uint16_t port) : udp_(port) {}
  void heartbeat() {
    mav::Heartbeat hb;
    hb.type = mav::kMavTypeGcs;
    hb.autopilot = 8;  // MAV_AUTOPILOT_INVALID
    mav::FrameHeader h;
    h.sysid = 255;
    h.compid = 190;
    std::array<uint8_t, mav::kMaxFrame> b{};
    const std::size_t n = mav::pack(h, hb, b.data());
    ASSERT_TRUE(udp_.send(b.data(), n));
  }
  /// The first frame of message M within 3 s.
  template <class M>
  std::optional<M> next() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string d = udp_.recv(50);
      if (d.empty()) continue;
      std::optional<M> got;
      const auto* bytes = reinterpret_cast<const uint8_t*>(d.data());
      parser_.feed_datagram(bytes, d.size(), [&](const mav::Frame& f) {
        if (f.msgid != M::kId || got) return;
        M m;
        mav::decode(f, m);
        got = m;
      });
      if (got) return got;
    }
    return std::nullopt;
  }

 private:
  rov_test::UdpTopside udp_;
  mav::Parser parser_;
};

struct LinkRig {
  explicit LinkRig(double t_s) {
    Telemetry t;
    t.t_s = t_s;
    out.telemetry.write(t);
    MavlinkConfig c;
    c.port = 0;  // ephemeral, on 127.0.0.1
    c.rates.servo_output_hz = 50;
    c.rates.system_time_hz = 50;
    link.emplace(c, clock, in, out, params);
    link->start();
  }
  ~LinkRig() { link->stop(); }
  platform::linux_os::LinuxClock clock;
  PilotInbox in;
  PilotOutbox out;
  ParamStore params;
  std::optional<MavlinkLink> link;
};

// The loop's time of a step can be a few µs before its origin (the first release is read before the time zero
// was, under load), or anything a fault makes it: the time fields are 0 then, never an out-of-range
// conversion (undefined; the UBSan build stops on it). Positive times wrap in the 32-bit fields as
// ArduPilot's do.
TEST(MavlinkLink, TimeFieldsOfATimeBeforeTheOriginOrNotANumberAreZero) {
  for (const double t_s : {-1.3165e-5, -5.0, std::numeric_limits<double>::quiet_NaN()}) {
    LinkRig rig(t_s);
    Gcs gcs(rig.link->port());
    gcs.heartbeat();
    const auto servo = gcs.next<mav::ServoOutputRaw>();
    ASSERT_TRUE(servo) << t_s;
    EXPECT_EQ(servo->time_usec, 0u) << t_s;
    const auto time = gcs.next<mav::SystemTime>();
    ASSERT_TRUE(time) << t_s;
    EXPECT_EQ(time->time_boot_ms, 0u) << t_s;
  }
  LinkRig rig(5000.25);  // 5 000 250 000 µs: past 2^32 µs (71.6 min)
  Gcs gcs(rig.link->port());
  gcs.heartbeat();
  const auto servo = gcs.next<mav::ServoOutputRaw>();
  ASSERT_TRUE(servo);
  EXPECT_EQ(servo->time_usec, static_cast<uint32_t>(5'000'250'000ull % (1ull << 32)));
  const auto time = gcs.next<mav::SystemTime>();
  ASSERT_TRUE(time);
  EXPECT_EQ(time->time_boot_ms, 5'000'250u);
}

}  // namespace
}  // namespace firmware::link
