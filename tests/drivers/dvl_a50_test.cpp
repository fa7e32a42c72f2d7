#include "drivers/dvl_a50/dvl_a50.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <thread>

#include "drivers/dvl_a50/a50_protocol.hpp"
#include "host_sim/chips/fake_a50_server.hpp"
#include "platform/linux/linux_clock.hpp"
#include "platform/linux/tcp_client.hpp"

namespace {

using drivers::a50::parse_line;
using drivers::a50::Report;
using drivers::a50::ReportType;
using hal::Status;

// Recorded-style lines in the json_v3.1 layout (Water Linked protocol documentation examples).
const char* kVelocity =
    R"({"time": 106.3935775756836, "vx": -3.6892051696777344e-05, "vy": 5.5297277867794037e-05, "vz": 2.0760681735118851e-05, "fom": 0.0015, "covariance": [[2.60e-06, -3.3e-07, -2.0e-08], [-3.3e-07, 2.50e-06, 1.0e-08], [-2.0e-08, 1.0e-08, 1.9e-07]], "altitude": 0.4325, "transducers": [{"id": 0, "velocity": 0.0012, "distance": 0.4375, "rssi": -35.5, "nsd": -89.6, "beam_valid": true}, {"id": 1, "velocity": -0.0002, "distance": 0.4313, "rssi": -36.1, "nsd": -90.0, "beam_valid": true}, {"id": 2, "velocity": 0.0004, "distance": 0.4375, "rssi": -35.2, "nsd": -89.5, "beam_valid": true}, {"id": 3, "velocity": -0.0007, "distance": 0.425, "rssi": -34.8, "nsd": -89.8, "beam_valid": true}], "velocity_valid": true, "status": 0, "format": "json_v3.1", "type": "velocity", "time_of_validity": 1638191471563017, "time_of_transmission": 1638191471752336})";
const char* kPosition =
    R"({"ts": 49056.809, "x": 12.43563613697886, "y": 64.41013242560432, "z": 1.4809319525082637, "std": 0.5197, "roll": 0.3824, "pitch": -0.1145, "yaw": 2.7812, "type": "position_local", "status": 0, "format": "json_v3.1"})";

TEST(A50Parser, VelocityReport) {
  Report r;
  ASSERT_EQ(parse_line(kVelocity, r), Status::kOk);
  ASSERT_EQ(r.type, ReportType::kVelocity);
  EXPECT_DOUBLE_EQ(r.velocity.velocity_mps[0], -3.6892051696777344e-05);
  EXPECT_DOUBLE_EQ(r.velocity.velocity_mps[2], 2.0760681735118851e-05);
  EXPECT_DOUBLE_EQ(r.velocity.fom_mps, 0.0015);
  EXPECT_DOUBLE_EQ(r.velocity.altitude_m, 0.4325);
  EXPECT_DOUBLE_EQ(r.velocity.covariance[1], -3.3e-07);
  EXPECT_DOUBLE_EQ(r.velocity.covariance[8], 1.9e-07);
  EXPECT_TRUE(r.velocity.velocity_valid);
  EXPECT_EQ(r.velocity.status, 0);
  EXPECT_EQ(r.velocity.time_of_validity_us, 1638191471563017);
  EXPECT_EQ(r.velocity.time_of_transmission_us, 1638191471752336);
  EXPECT_STREQ(r.format.data(), "json_v3.1");
}

TEST(A50Parser, PositionLocalAndResponse) {
  Report r;
  ASSERT_EQ(parse_line(kPosition, r), Status::kOk);
  ASSERT_EQ(r.type, ReportType::kPositionLocal);
  EXPECT_DOUBLE_EQ(r.position.position_m[1], 64.41013242560432);
  EXPECT_DOUBLE_EQ(r.position.attitude_deg[2], 2.7812);
  EXPECT_DOUBLE_EQ(r.position.std_m, 0.5197);
  ASSERT_EQ(
      parse_line(
          R"({"response_to":"calibrate_gyro","success":false,"error_message":"busy \"now\"","result":null,"format":"json_v3.1","type":"response"})",
          r),
      Status::kOk);
  ASSERT_EQ(r.type, ReportType::kResponse);
  EXPECT_STREQ(r.response.response_to.data(), "calibrate_gyro");
  EXPECT_FALSE(r.response.success);
  // A well-formed object of a type the driver does not use, with unknown nested fields.
  ASSERT_EQ(parse_line(R"({"type":"velocity_extra","future":{"a":[1,2,{"b":null}]},"x":1})", r), Status::kOk);
  EXPECT_EQ(r.type, ReportType::kUnknown);
}

TEST(A50Parser, MalformedLinesRejected) {
  const std::string v = kVelocity;
  const char* bad[] = {
      "",
      "garbage",
      "{",
      "[1,2,3]",
      R"({"type":"velocity","vx":0.1,"vy":0.2,"vz":0.3})",                          // no velocity_valid
      R"({"type":"velocity","vx":"0.1","vy":0.2,"vz":0.3,"velocity_valid":true})",  // string for number
      R"({"type":"velocity","vx":1e999,"vy":0.2,"vz":0.3,"velocity_valid":true})",  // overflow → inf
      R"({"type":"velocity","vx":NaN,"vy":0.2,"vz":0.3,"velocity_valid":true})",
      R"({"type":"velocity","vx":0.1,"vy":0.2,"vz":0.3,"velocity_valid":true} trailing)",
      R"({"type":"velocity","vx":0.1,"vy":0.2,"vz":0.3,"velocity_valid":1})",
      R"({"type":"velocity","covariance":[[1,2],[3,4]],"vx":0.1,"vy":0.2,"vz":0.3,"velocity_valid":true})",
      R"({"type":"position_local","x":1,"y":2})",
      R"({"a":[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]})",  // deeper than the nesting limit
      R"({"type":"velocity",,"vx":0.1})",
      R"({"type":"velocity","vx":01,"vy":0.2,"vz":0.3,"velocity_valid":true})",  // leading zero
  };
  for (const char* line : bad) {
    Report r;
    EXPECT_EQ(parse_line(line, r), Status::kBadData) << line;
  }
  // Every strict prefix of a real report (a cut line) is rejected.
  for (std::size_t n = 0; n < v.size(); ++n) {
    Report r;
    ASSERT_EQ(parse_line(std::string_view(v).substr(0, n), r), Status::kBadData) << n;
  }
}

TEST(A50Fuzz, RandomBytesAndMutationsNeverCrashOrEmitNonFinite) {
  std::mt19937_64 rng(20240607);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> len(0, 600);
  const std::string base[2] = {kVelocity, kPosition};
  int accepted = 0;
  for (int i = 0; i < 60000; ++i) {
    std::string line;
    if (i % 2 == 0) {
      const int n = len(rng);
      for (int k = 0; k < n; ++k) line.push_back(static_cast<char>(byte(rng)));
    } else {
      line = base[(i / 2) % 2];
      const int edits = 1 + (i % 5);
      for (int k = 0; k < edits; ++k) {
        std::uniform_int_distribution<std::size_t> pos(0, line.size() - 1);
        line[pos(rng)] = static_cast<char>(byte(rng));
      }
    }
    Report r;
    if (parse_line(line, r) == Status::kOk) {
      ++accepted;
      for (double x : r.velocity.velocity_mps) ASSERT_TRUE(std::isfinite(x));
      for (double x : r.velocity.covariance) ASSERT_TRUE(std::isfinite(x));
      for (double x : r.position.position_m) ASSERT_TRUE(std::isfinite(x));
      for (double x : r.position.attitude_deg) ASSERT_TRUE(std::isfinite(x));
      ASSERT_TRUE(std::isfinite(r.velocity.altitude_m) && std::isfinite(r.velocity.fom_mps));
    }
  }
  EXPECT_GT(accepted, 0);  // mutated digits still parse: the fuzz reaches the accepting path
}

/// A hal::LineStream fed from a string, for driver tests without sockets.
class ScriptStream final : public hal::LineStream {
 public:
  explicit ScriptStream(std::string data) : data_(std::move(data)) {}
  Status read_line(std::span<char> buf, std::size_t& len) noexcept override {
    const std::size_t take = data_.size() - pos_ < 7 ? data_.size() - pos_ : 7;  // trickle 7 bytes per call
    framer_.feed(data_.data() + pos_, take);
    pos_ += take;
    return framer_.next_line(buf, len);
  }
  Status write_line(std::span<const char> line) noexcept override {
    written_.append(line.data(), line.size());
    written_ += '\n';
    return Status::kOk;
  }
  bool connected() const noexcept override { return true; }
  std::string written_;

 private:
  std::string data_;
  std::size_t pos_ = 0;
  platform::LineFramer framer_;
};

TEST(DvlA50, StreamWithGarbagePartialAndOverlongLines) {
  std::string s = "\x01\x02 garbage\n";
  s += std::string(kVelocity).substr(0, 100) + "\n";  // a cut line
  s += std::string(5000, 'x') + "\n";                 // longer than the driver's line buffer
  s += std::string(kVelocity) + "\r\n";
  s += std::string(kPosition) + "\n";
  s +=
      R"({"response_to":"reset_dead_reckoning","success":true,"error_message":"","result":null,"format":"json_v3.1","type":"response"})"
      "\n";
  ScriptStream stream(s);
  platform::linux_os::LinuxClock clock;
  drivers::DvlA50 dvl(stream, clock, {1000, 1'000'000'000});
  ASSERT_EQ(dvl.reset_dead_reckoning(), Status::kOk);
  EXPECT_EQ(stream.written_, std::string(drivers::a50::kResetDeadReckoning) + "\n");
  EXPECT_EQ(dvl.last_response("reset_dead_reckoning"), Status::kNotReady);
  hal::DvlSample out;
  bool got = false;
  for (int i = 0; i < 3000 && dvl.counters().responses == 0; ++i) got = dvl.read(out) == Status::kOk || got;
  EXPECT_TRUE(got);
  EXPECT_EQ(dvl.counters().velocity_reports, 1u);
  EXPECT_EQ(dvl.counters().position_reports, 1u);
  EXPECT_EQ(dvl.counters().bad_lines, 3u);  // garbage, cut line, overlong line
  EXPECT_EQ(dvl.last_response("reset_dead_reckoning"), Status::kOk);
  EXPECT_TRUE(out.velocity_valid);
  EXPECT_DOUBLE_EQ(out.altitude_m, 0.4325);
  EXPECT_TRUE(out.pose_valid);
  EXPECT_NEAR(out.attitude_rad[2], 2.7812 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(out.position_m[0], 12.43563613697886);
}

// ------------------------------------------------------------------------------ end to end over loopback TCP

template <class F>
bool wait_for(F&& pred, int timeout_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return pred();
}

TEST(DvlA50Tcp, ReportsCommandsAndReconnect) {
  host_sim::chips::FakeA50Server server;
  platform::linux_os::LinuxClock clock;
  platform::TcpClientConfig cfg;
  cfg.host = "127.0.0.1";
  cfg.port = server.port();
  cfg.backoff_min_ns = 20'000'000;
  cfg.idle_timeout_ns = 500'000'000;
  platform::TcpClient tcp(clock, cfg);
  ASSERT_EQ(tcp.config_status(), Status::kOk);
  drivers::DvlA50 dvl(tcp, clock, {});
  host_sim::chips::A50Velocity v;
  v.vx = 0.25;
  v.vy = -0.1;
  v.vz = 0.02;
  v.altitude_m = 3.5;
  server.set_velocity(v);
  server.set_rate_hz(50.0);
  hal::DvlSample out;
  ASSERT_TRUE(
      wait_for([&] { return dvl.read(out) == Status::kOk && dvl.counters().velocity_reports > 2; }, 3000));
  EXPECT_NEAR(out.velocity_mps[0], 0.25, 1e-6);
  EXPECT_NEAR(out.velocity_mps[1], -0.1, 1e-6);
  EXPECT_NEAR(out.altitude_m, 3.5, 1e-4);
  EXPECT_TRUE(out.velocity_valid);

  ASSERT_EQ(dvl.reset_dead_reckoning(), Status::kOk);
  ASSERT_EQ(dvl.calibrate_gyro(), Status::kOk);
  ASSERT_TRUE(wait_for(
      [&] {
        (void)dvl.read(out);
        return dvl.last_response("calibrate_gyro") != Status::kNotReady;
      },
      3000));
  EXPECT_EQ(dvl.last_response("reset_dead_reckoning"), Status::kOk);
  EXPECT_EQ(dvl.last_response("calibrate_gyro"), Status::kOk);
  const auto cmds = server.commands_received();
  ASSERT_EQ(cmds.size(), 2u);
  EXPECT_EQ(cmds[0], "reset_dead_reckoning");
  EXPECT_EQ(cmds[1], "calibrate_gyro");

  // Garbage and tiny segments: the stream survives.
  server.set_chunk_bytes(3);
  server.send_raw("\xff\xfe{{{not json\n");
  const uint32_t before = dvl.counters().velocity_reports;
  ASSERT_TRUE(wait_for(
      [&] {
        (void)dvl.read(out);
        return dvl.counters().velocity_reports > before + 2;
      },
      5000));
  EXPECT_GE(dvl.counters().bad_lines, 1u);
  server.set_chunk_bytes(0);

  // Dropped connection: the client sees it, backs off, reconnects, and reports flow again.
  const uint32_t connects = tcp.connects();
  server.drop_client();
  ASSERT_TRUE(wait_for(
      [&] {
        (void)dvl.read(out);
        return tcp.connects() > connects && server.accepted() >= 2;
      },
      5000));
  const uint32_t after = dvl.counters().velocity_reports;
  ASSERT_TRUE(wait_for(
      [&] {
        (void)dvl.read(out);
        return dvl.counters().velocity_reports > after + 2;
      },
      3000));
  EXPECT_GE(tcp.failures(), 1u);

  // A silent DVL (no reports) is declared dead after idle_timeout and the velocity goes stale.
  server.set_rate_hz(0.0);
  const uint32_t fails = tcp.failures();
  ASSERT_TRUE(wait_for(
      [&] {
        (void)dvl.read(out);
        return tcp.failures() > fails;
      },
      3000));
}

}  // namespace
