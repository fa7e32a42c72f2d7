#include "platform/linux/tcp_client.hpp"

#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

#include "host_sim/chips/manual_clock.hpp"

namespace {

using hal::Status;
using platform::LineFramer;

TEST(LineFramer, SplitsJoinsAndDropsOverlong) {
  LineFramer f;
  std::array<char, 16> out{};
  std::size_t len = 0;
  EXPECT_EQ(f.next_line(out, len), Status::kNotReady);
  const std::string a = "ab";
  f.feed(a.data(), a.size());
  EXPECT_EQ(f.next_line(out, len), Status::kNotReady);  // partial line waits
  const std::string b = "c\r\nde\n0123456789abcdefXYZ\nok\n";
  f.feed(b.data(), b.size());
  ASSERT_EQ(f.next_line(out, len), Status::kOk);
  EXPECT_EQ(std::string(out.data(), len), "abc");
  ASSERT_EQ(f.next_line(out, len), Status::kOk);
  EXPECT_EQ(std::string(out.data(), len), "de");
  EXPECT_EQ(f.next_line(out, len), Status::kBadData);  // 19 chars > 16
  ASSERT_EQ(f.next_line(out, len), Status::kOk);
  EXPECT_EQ(std::string(out.data(), len), "ok");
  EXPECT_EQ(f.dropped_lines(), 1u);
  // Longer than the whole framer: one kBadData, the tail is skipped, the next line is intact.
  std::string big(LineFramer::kCapacity + 100, 'x');
  std::size_t off = f.feed(big.data(), big.size());
  EXPECT_EQ(f.next_line(out, len), Status::kBadData);
  off += f.feed(big.data() + off, big.size() - off);
  EXPECT_EQ(off, big.size());
  const std::string tail = "\nhello\n";
  f.feed(tail.data(), tail.size());
  ASSERT_EQ(f.next_line(out, len), Status::kOk);
  EXPECT_EQ(std::string(out.data(), len), "hello");
}

TEST(TcpClient, RejectsBadAddress) {
  host_sim::chips::ManualClock clock;
  platform::TcpClientConfig cfg;
  cfg.host = "dvl.local";
  platform::TcpClient c(clock, cfg);
  EXPECT_EQ(c.config_status(), Status::kInvalidArgument);
  std::array<char, 8> buf{};
  std::size_t len = 0;
  EXPECT_EQ(c.read_line(buf, len), Status::kInvalidArgument);
}

TEST(TcpClient, RefusedConnectBacksOffExponentially) {
  // A port with nobody listening: bind a socket, read its port, close it.
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
  socklen_t l = sizeof sa;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&sa), &l);
  ::close(s);
  host_sim::chips::ManualClock clock;
  platform::TcpClientConfig cfg;
  cfg.host = "127.0.0.1";
  cfg.port = ntohs(sa.sin_port);
  cfg.backoff_min_ns = 100'000'000;
  cfg.backoff_max_ns = 400'000'000;
  platform::TcpClient c(clock, cfg);
  std::array<char, 64> buf{};
  std::size_t len = 0;
  // Each attempt fails (refused, immediately or at the next poll); attempts happen only after the back-off.
  for (int i = 0; i < 50 && c.failures() < 1; ++i) (void)c.read_line(buf, len);
  ASSERT_EQ(c.failures(), 1u);
  EXPECT_EQ(c.current_backoff_ns(), 200'000'000);
  for (int i = 0; i < 50; ++i) (void)c.read_line(buf, len);
  EXPECT_EQ(c.failures(), 1u);  // still backing off: no new attempt without time passing
  clock.advance_ns(100'000'000);
  for (int i = 0; i < 50 && c.failures() < 2; ++i) (void)c.read_line(buf, len);
  EXPECT_EQ(c.failures(), 2u);
  EXPECT_EQ(c.current_backoff_ns(), 400'000'000);
  clock.advance_ns(200'000'000);
  for (int i = 0; i < 50 && c.failures() < 3; ++i) (void)c.read_line(buf, len);
  EXPECT_EQ(c.current_backoff_ns(), 400'000'000);  // capped
  EXPECT_FALSE(c.connected());
  EXPECT_EQ(c.write_line(std::string_view("x")), Status::kClosed);
}

}  // namespace
