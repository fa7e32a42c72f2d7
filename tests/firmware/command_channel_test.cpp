// The command channel over real UDP on loopback: replies, mailbox updates, bad datagrams, prompt stop.
#include "firmware/link/command_channel.hpp"
#include "tests/support/udp_topside.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <string>

#include "firmware/link/command_setpoints.hpp"

namespace {

using firmware::link::CommandChannel;
using firmware::link::CommandChannelConfig;
using firmware::link::CommandMailbox;
using firmware::FlightMode;
using firmware::link::RejectReason;

class FakeClock final : public hal::Clock {
 public:
  int64_t now_ns() noexcept override { return t_ns.load(); }
  void sleep_until_ns(int64_t) noexcept override {}
  std::atomic<int64_t> t_ns{1'000'000'000};
};

/// The channel's tests send with ASSERT semantics: a short send is a test failure.
class Topside : public rov_test::UdpTopside {
 public:
  using rov_test::UdpTopside::UdpTopside;
  void send(const std::string& d) const { ASSERT_TRUE(rov_test::UdpTopside::send(d)) << d; }
};

CommandChannelConfig ephemeral() {
  CommandChannelConfig c;
  c.port = 0;  // let the kernel pick: tests run in parallel
  return c;
}

TEST(CommandChannel, HeartbeatArmSetpointModeUpdateMailboxAndReply) {
  FakeClock clock;
  CommandMailbox mb;
  CommandChannel ch(ephemeral(), clock, mb);
  ch.start();
  ASSERT_NE(ch.port(), 0);
  EXPECT_EQ(mb.heartbeat_ns.load(), 1'000'000'000);  // stamped at start
  Topside top(ch.port());

  clock.t_ns = 5'000'000'000;
  top.send("{\"type\":\"heartbeat\",\"seq\":1}\n");
  EXPECT_EQ(top.recv(), "{\"ok\":true,\"type\":\"heartbeat\",\"seq\":1}\n");
  EXPECT_EQ(mb.heartbeat_ns.load(), 5'000'000'000);

  EXPECT_FALSE(mb.take_arm());
  top.send(R"({"type":"arm"})");
  EXPECT_EQ(top.recv(), "{\"ok\":true,\"type\":\"arm\"}\n");
  EXPECT_TRUE(mb.take_arm());
  EXPECT_FALSE(mb.take_arm());  // taken once
  top.send(R"({"type":"disarm","seq":2})");
  EXPECT_EQ(top.recv(), "{\"ok\":true,\"type\":\"disarm\",\"seq\":2}\n");
  EXPECT_TRUE(mb.take_disarm());

  firmware::link::CommandSetpoints src(mb);
  control::Setpoint sp;
  EXPECT_FALSE(src.setpoint_at(0.0, control::VehicleState{}, sp));  // nothing yet
  top.send(R"({"type":"setpoint","eta_d":[1,2,3,0,0,0.5],"nu_d":[0.1,0,0,0,0,0],"seq":3})");
  EXPECT_EQ(top.recv(), "{\"ok\":true,\"type\":\"setpoint\",\"seq\":3}\n");
  ASSERT_TRUE(src.setpoint_at(0.0, control::VehicleState{}, sp));
  EXPECT_DOUBLE_EQ(sp.eta_d(2), 3.0);
  EXPECT_DOUBLE_EQ(sp.eta_d(5), 0.5);
  EXPECT_DOUBLE_EQ(sp.nu_d(0), 0.1);
  EXPECT_EQ(mb.setpoint_count(), 1u);

  FlightMode m = FlightMode::kGuided;
  EXPECT_FALSE(mb.take_mode(m));
  top.send(R"({"type":"mode","mode":"surface"})");
  EXPECT_EQ(top.recv(), "{\"ok\":true,\"type\":\"mode\"}\n");
  ASSERT_TRUE(mb.take_mode(m));
  EXPECT_EQ(m, FlightMode::kSurface);
  EXPECT_EQ(ch.accepted(), 5u);
  ch.stop();
}

TEST(CommandChannel, BadDatagramsAreRejectedCountedAndLeaveTheVehicleUnaffected) {
  FakeClock clock;
  CommandMailbox mb;
  CommandChannel ch(ephemeral(), clock, mb);
  ch.start();
  Topside top(ch.port());
  clock.t_ns = 7'000'000'000;

  top.send(std::string(1500, '{'));
  EXPECT_EQ(top.recv(), "{\"ok\":false,\"reason\":\"oversized\",\"field\":\"\"}\n");
  top.send(R"({"type":"setpoint","eta_d":[1e999,0,0,0,0,0]})");
  EXPECT_EQ(top.recv(), "{\"ok\":false,\"reason\":\"non_finite\",\"field\":\"eta_d\"}\n");
  top.send(R"({"type":"arm","x\"y":1})");  // the echoed key is sanitised for the JSON reply
  EXPECT_EQ(top.recv(), "{\"ok\":false,\"reason\":\"unknown_field\",\"field\":\"xy\"}\n");
  std::string garbage(600, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 131u + 7u) & 0xff);
  top.send(garbage);
  EXPECT_NE(top.recv().find("\"ok\":false"), std::string::npos);
  top.send("");  // empty datagram
  EXPECT_EQ(top.recv(), "{\"ok\":false,\"reason\":\"syntax\",\"field\":\"\"}\n");

  // Nothing reached the mailbox, the heartbeat did not move.
  EXPECT_EQ(mb.heartbeat_ns.load(), 1'000'000'000);
  EXPECT_EQ(mb.setpoint_count(), 0u);
  EXPECT_FALSE(mb.take_arm());
  EXPECT_EQ(ch.rejected(RejectReason::kOversized), 1u);
  EXPECT_EQ(ch.rejected(RejectReason::kNonFinite), 1u);
  EXPECT_EQ(ch.rejected(RejectReason::kUnknownField), 1u);
  EXPECT_EQ(ch.accepted(), 0u);

  // The channel keeps serving after garbage.
  top.send(R"({"type":"heartbeat"})");
  EXPECT_EQ(top.recv(), "{\"ok\":true,\"type\":\"heartbeat\"}\n");
  EXPECT_EQ(mb.heartbeat_ns.load(), 7'000'000'000);
  ch.stop();
}

TEST(CommandChannel, StateHookRepliesWithAStateLine) {
  FakeClock clock;
  CommandMailbox mb;
  CommandChannel ch(ephemeral(), clock, mb);
  ch.set_state_hook([](char* buf, std::size_t cap) -> std::size_t {
    const char line[] = "{\"state\":\"disarmed\"}";
    const std::size_t n = sizeof line - 1;
    if (n > cap) return 0;
    std::memcpy(buf, line, n);
    return n;
  });
  ch.start();
  Topside top(ch.port());
  top.send(R"({"type":"heartbeat"})");
  EXPECT_EQ(top.recv(), "{\"ok\":true,\"type\":\"heartbeat\"}\n");
  EXPECT_EQ(top.recv(), "{\"state\":\"disarmed\"}\n");
  top.send("nope");  // no state line after a reject
  EXPECT_EQ(top.recv(), "{\"ok\":false,\"reason\":\"syntax\",\"field\":\"\"}\n");
  EXPECT_EQ(top.recv(200), "");
  ch.stop();
}

TEST(CommandChannel, StopJoinsPromptlyAndIsIdempotent) {
  FakeClock clock;
  CommandMailbox mb;
  CommandChannel ch(ephemeral(), clock, mb);
  ch.start();
  const auto t0 = std::chrono::steady_clock::now();
  ch.stop();
  const auto dt = std::chrono::steady_clock::now() - t0;
  // poll_timeout_ms is 20: generous bound for a loaded machine, far below "hangs".
  EXPECT_LT(dt, std::chrono::milliseconds(1000));
  ch.stop();
}

TEST(CommandChannel, BadAddressAndBusyPortThrowWithTheAddress) {
  FakeClock clock;
  CommandMailbox mb;
  CommandChannelConfig bad;
  bad.bind_address = "localhost:x";
  CommandChannel ch(bad, clock, mb);
  try {
    ch.start();
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("localhost:x"), std::string::npos) << e.what();
  }
  CommandChannel first(ephemeral(), clock, mb);
  first.start();
  CommandChannelConfig same;
  same.port = first.port();
  CommandChannel second(same, clock, mb);
  try {
    second.start();
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(first.port())), std::string::npos)
        << e.what();
  }
}

TEST(CommandMailbox, SeqlockNeverTearsUnderAConcurrentWriter) {
  CommandMailbox mb;
  std::atomic<bool> done{false};
  std::atomic<uint64_t> reads{0};
  int last = 0;
  std::thread writer([&] {
    CommandMailbox::SetpointMsg m;
    // At least 200 000 writes, and on until the reader has completed some reads (a loaded machine may not
    // schedule the reader during the first 200 000; bounded so a broken reader still ends the test).
    int k = 1;
    for (; k <= 200000 || (reads.load() < 100 && k <= 50000000); ++k) {
      m.eta_d.fill(k);
      m.nu_d.fill(k);
      mb.publish_setpoint(m);
    }
    last = k - 1;
    done = true;
  });
  while (!done) {
    CommandMailbox::SetpointMsg m;
    if (!mb.latest_setpoint(m)) continue;
    reads.fetch_add(1);
    for (double v : m.eta_d) ASSERT_EQ(v, m.eta_d[0]);
    for (double v : m.nu_d) ASSERT_EQ(v, m.eta_d[0]);
  }
  writer.join();
  EXPECT_GT(reads.load(), 0u);
  CommandMailbox::SetpointMsg m;
  ASSERT_TRUE(mb.latest_setpoint(m));
  EXPECT_EQ(m.eta_d[5], static_cast<double>(last));
}

}  // namespace
