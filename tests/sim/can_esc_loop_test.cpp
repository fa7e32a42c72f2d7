// DroneCAN ESCs behind the loop (docs/can.md): what the ESCs report reaches the flight log as sent, and an
// arm refusal by the ESC driver reaches the ground station over MAVLink (COMMAND_ACK and STATUSTEXT on UDP
// loopback) with its reason. The ESCs are frames on an in-memory CAN segment, built as a peer node sends them
// (esc.Status from its own node ID, with its own transfer IDs).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "control/allocation/allocator.hpp"
#include "drivers/dronecan/esc.hpp"
#include "drivers/dronecan/memory_bus.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/flightlog/flight_log.hpp"
#include "firmware/flightlog/log_reader.hpp"
#include "firmware/link/mavlink_link.hpp"
#include "firmware/link/pilot.hpp"
#include "firmware/loop/loop.hpp"
#include "firmware/loop/setpoint_source.hpp"
#include "firmware/loop/step_log.hpp"
#include "host_sim/sim_devices.hpp"
#include "platform/linux/linux_clock.hpp"
#include "tests/support/source_tree.hpp"
#include "tests/support/udp_topside.hpp"

namespace firmware {
namespace {

namespace dc = drivers::dronecan;

using rov_test::src;

/// The ESC driver as the loop's thruster output, serviced every step while disarmed too (telemetry and
/// NodeStatus keep flowing), as the vehicle's CAN backends do.
class EscOutput final : public hal::ThrusterOutput {
 public:
  explicit EscOutput(dc::DroneCanEsc& esc) noexcept : esc_(esc) {}
  [[nodiscard]] hal::Status arm() noexcept override { return esc_.arm(); }
  [[nodiscard]] const char* arm_refusal() const noexcept override { return esc_.arm_refusal(); }
  void disarm() noexcept override { esc_.disarm(); }
  [[nodiscard]] bool armed() const noexcept override { return esc_.armed(); }
  [[nodiscard]] hal::Status write(const std::array<double, hal::kThrusterCount>& u) noexcept override {
    return esc_.write(u);
  }
  void neutral() noexcept override {
    esc_.service();
    esc_.neutral();
  }
  [[nodiscard]] uint8_t failed_mask() const noexcept override { return esc_.failed_mask(); }
  [[nodiscard]] hal::EscTelemetry esc_telemetry(int i) const noexcept override {
    return esc_.esc_telemetry(i);
  }

 private:
  dc::DroneCanEsc& esc_;
};

/// ESC nodes on the far side of the segment: each call sends one esc.Status per listed node.
struct EscPeers {
  dc::MemoryCanEndpoint& bus;
  std::array<uint8_t, 128> tid{};
  void send(uint8_t node, const dc::EscStatus& s) {
    std::array<uint8_t, dc::kEscStatusBytes> p;
    (void)dc::encode_esc_status(s, p);
    std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> f;
    const size_t n = dc::split_transfer(dc::message_can_id(16, dc::kEscStatusId, node),
                                        dc::kEscStatusSignature, p, tid[node], f);
    tid[node] = static_cast<uint8_t>((tid[node] + 1) & 31);
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(bus.send(f[i]), hal::Status::kOk);
  }
};

/// What ESC i (node 20 + i) reports at its k-th Status: float16-exact voltage, current and temperature.
dc::EscStatus report(int i, int k) {
  dc::EscStatus s;
  s.esc_index = static_cast<uint8_t>(i);
  s.voltage_v = 15.5f + 0.25f * static_cast<float>(i);
  s.current_a = 0.5f * static_cast<float>(k % 20) - 2.0f;
  s.temperature_k = 290.0f + 0.25f * static_cast<float>(k % 40) + static_cast<float>(i);
  s.rpm = (i % 2 == 0 ? 1 : -1) * (100 * k + 7 * i);
  s.power_rating_pct = static_cast<uint8_t>((k + 10 * i) % 101);
  s.error_count = static_cast<uint32_t>(k * i);
  return s;
}

struct CanEscRig {
  explicit CanEscRig(dc::EscConfig ec = {})
      : vehicle(config::load_vehicle(src("firmware/config/bluerov2_heavy.toml"))),
        world(vehicle, host_sim::EnvironmentParams{}, 0.001),
        nav(world),
        clock(world, false),
        esc(seg.endpoint(0), clock, ec),
        out(esc),
        alloc(vehicle) {
    control::Setpoint s;
    s.eta_d << 0, 0, 1, 0, 0, 0;
    (void)sp.add(0.0, s);
    auto ctl = make_controller(src("firmware/config/lqi_default.toml"), vehicle,
                               src("firmware/config/bluerov2_heavy.toml"), kDesignAtStartAllowed);
    loop = std::make_unique<Loop>(LoopConfig{}, LoopDevices{&out, &nav, nullptr, nullptr, nullptr, nullptr},
                                  std::move(ctl.slot), alloc, sp, real);
  }
  /// One 100 Hz step at step k (time k × 10 ms).
  void step(int k) {
    const int64_t t_ns = static_cast<int64_t>(k) * 10'000'000;
    clock.sleep_until_ns(t_ns);
    loop->step(t_ns, 0);
  }
  control::VehicleParams vehicle;
  host_sim::World world;
  host_sim::SimNavigation nav;
  host_sim::SimClock clock;
  platform::linux_os::LinuxClock real;
  dc::MemoryCanSegment seg;
  dc::DroneCanEsc esc;
  EscOutput out;
  EscPeers peers{seg.endpoint(1)};
  control::Allocator alloc;
  TimelineSetpoints sp;
  std::unique_ptr<Loop> loop;
};

// Every esc.Status the ESCs sent is one esc record in the flight log, in order, with the values sent:
// voltage, current, rpm, power rating and error count exactly, the temperature as kelvin − 273.15.
TEST(CanEscLoop, FlightLogHoldsEveryEscReportAsSent) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("rov_can_esc_log_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  flightlog::FlightLogOptions o;
  o.dir = dir.string();
  flightlog::FlightLog log(o, {{"program", "test"}});
  StepLogger logger(log.queue());
  CanEscRig rig;
  std::array<std::vector<dc::EscStatus>, 8> sent;
  for (int k = 0; k < 200; ++k) {  // 2 s; each ESC reports every 50 ms (ESC 7 only from 1 s on)
    if (k % 5 == 0)
      for (int i = 0; i < 8; ++i) {
        if (i == 7 && k < 100) continue;
        sent[static_cast<std::size_t>(i)].push_back(report(i, k / 5));
        rig.peers.send(static_cast<uint8_t>(20 + i), sent[static_cast<std::size_t>(i)].back());
      }
    rig.step(k);
    LogRecord r;
    while (rig.loop->log().pop(r)) logger.log_step(*rig.loop, r, 0, {});
  }
  logger.finish(*rig.loop, 0, 2.0);
  ASSERT_EQ(log.close(), "");
  EXPECT_EQ(log.stats().records_dropped, 0u);

  const flightlog::LogFile f = flightlog::read_logs(log.files());
  const int k = f.kind_index("esc");
  ASSERT_GE(k, 0);
  const flightlog::LogRecordKind& rk = f.kinds[static_cast<std::size_t>(k)];
  std::array<std::size_t, 8> seen{};
  for (std::size_t n = 0; n < f.count(k); ++n) {
    const int th = static_cast<int>(f.get(k, n, rk.field("thruster")));
    ASSERT_GE(th, 1);
    ASSERT_LE(th, 8);
    const auto i = static_cast<std::size_t>(th - 1);
    ASSERT_LT(seen[i], sent[i].size()) << "more records than reports for thruster " << th;
    const dc::EscStatus& s = sent[i][seen[i]++];
    SCOPED_TRACE("thruster " + std::to_string(th) + " report " + std::to_string(seen[i]));
    EXPECT_EQ(f.get(k, n, rk.field("node_id")), 20.0 + static_cast<double>(i));
    EXPECT_EQ(static_cast<float>(f.get(k, n, rk.field("voltage_v"))), s.voltage_v);
    EXPECT_EQ(static_cast<float>(f.get(k, n, rk.field("current_a"))), s.current_a);
    EXPECT_EQ(static_cast<float>(f.get(k, n, rk.field("temperature_c"))), s.temperature_k - 273.15f);
    EXPECT_EQ(f.get(k, n, rk.field("rpm")), s.rpm);
    EXPECT_EQ(f.get(k, n, rk.field("power_rating_pct")), s.power_rating_pct);
    EXPECT_EQ(f.get(k, n, rk.field("error_count")), s.error_count);
    EXPECT_EQ(f.get(k, n, rk.field("reports")), static_cast<double>(seen[i]));
  }
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(seen[i], sent[i].size()) << "thruster " << i + 1;
  EXPECT_EQ(sent[0].size(), 40u);
  EXPECT_EQ(sent[7].size(), 20u);
  std::filesystem::remove_all(dir);
}

/// A ground station on UDP loopback: HEARTBEAT, COMMAND_LONG, and the COMMAND_ACKs and STATUSTEXTs back.
class GroundStation {
 public:
  explicit GroundStation(uint16_t port) : udp_(port) {}
  template <class M>
  void send(const M& m) {
    link::mav::FrameHeader h;
    h.sysid = 255;
    h.compid = 190;
    h.seq = seq_++;
    std::array<uint8_t, link::mav::kMaxFrame> b{};
    const std::size_t n = link::mav::pack(h, m, b.data());
    ASSERT_GT(n, 0u);
    ASSERT_TRUE(udp_.send(b.data(), n));
  }
  void heartbeat() {
    link::mav::Heartbeat hb;
    hb.type = 6;  // MAV_TYPE_GCS
    hb.autopilot = 8;
    send(hb);
  }
  void arm() {
    link::mav::CommandLong c;
    c.command = 400;  // MAV_CMD_COMPONENT_ARM_DISARM
    c.param[0] = 1.0f;
    c.target_system = 1;
    c.target_component = 1;
    send(c);
  }
  /// Reads what has arrived (no waiting).
  void drain() {
    for (std::string d = udp_.recv(0); !d.empty(); d = udp_.recv(0)) {
      const auto* bytes = reinterpret_cast<const uint8_t*>(d.data());
      parser_.feed_datagram(bytes, d.size(), [&](const link::mav::Frame& f) {
        if (f.msgid == link::mav::CommandAck::kId) {
          link::mav::CommandAck a;
          link::mav::decode(f, a);
          acks.push_back(a);
        } else if (f.msgid == link::mav::StatusText::kId) {
          link::mav::StatusText t;
          link::mav::decode(f, t);
          texts.emplace_back(t.text.data(), strnlen(t.text.data(), t.text.size()));
        }
      });
    }
  }
  std::vector<link::mav::CommandAck> acks;
  std::vector<std::string> texts;

 private:
  rov_test::UdpTopside udp_;
  uint8_t seq_ = 0;
  link::mav::Parser parser_;
};

link::MavlinkConfig link_config() {
  link::MavlinkConfig c;
  c.port = 0;  // ephemeral, on 127.0.0.1
  return c;
}

struct PilotRig : CanEscRig {
  PilotRig()
      : modes(ModeRules{true, false, false}, FlightMode::kManual),
        pilot(link::PilotConfig{}, in, outbox, alloc, 100.0, modes, params),
        link_(link_config(), real, in, outbox, params) {
    link_.start();
  }
  ~PilotRig() { link_.stop(); }
  /// Steps (the ESCs reporting as `report_of` says) until the ground station has `acks` COMMAND_ACKs or 10 s
  /// of wall time have passed; the simulated time goes on by 10 ms a step.
  template <class ReportOf>
  void fly_until_acks(GroundStation& gs, std::size_t acks, ReportOf report_of) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (gs.acks.size() < acks && std::chrono::steady_clock::now() < deadline) {
      if (k % 5 == 0) report_of(k);
      pilot.before_step(*loop, static_cast<int64_t>(k) * 10'000'000);
      step(k);
      pilot.after_step(*loop, static_cast<double>(k) * 0.01);
      ++k;
      gs.drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the link thread sends the outbox
    }
    // The STATUSTEXT goes out with the ack (same outbox, in order); give it its datagram's time.
    for (int i = 0; i < 50 && gs.texts.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      gs.drain();
    }
  }
  FlightModes modes;
  link::ParamStore params;
  link::PilotInbox in;
  link::PilotOutbox outbox;
  link::Pilot pilot;
  link::MavlinkLink link_;
  int k = 0;
};

bool has_text(const GroundStation& gs, const std::string& t) {
  for (const std::string& s : gs.texts)
    if (s == t) return true;
  return false;
}

std::string all_texts(const GroundStation& gs) {
  std::string o;
  for (const std::string& s : gs.texts) o += "\"" + s + "\" ";
  return o;
}

// Over MAVLink: an esc_index claimed by two nodes refuses the arm with MAV_RESULT_FAILED and a STATUSTEXT
// naming the index and both nodes; once the second node is gone but an ESC has gone silent, the arm is
// MAV_RESULT_TEMPORARILY_REJECTED naming the thruster and its node; with every ESC reporting it is accepted.
TEST(CanEscLoop, ArmRefusalReasonReachesTheGroundStationOverMavlink) {
  PilotRig rig;
  GroundStation gs(rig.link_.port());
  const auto all_escs = [&](int k) {
    for (int i = 0; i < 8; ++i) rig.peers.send(static_cast<uint8_t>(20 + i), report(i, k / 5));
  };
  // Half a second of reports (the ESC table fills), then a second node (42) reporting esc_index 3.
  for (int k = 0; k < 50; ++k) {
    if (k % 5 == 0) all_escs(k);
    rig.step(rig.k++);
  }
  // The conflict is on the bus before the arm is sent (the arm may be taken in the first step after it).
  for (int k = 0; k < 10; ++k) {
    if (rig.k % 5 == 0) {
      all_escs(rig.k);
      rig.peers.send(42, report(3, rig.k / 5));
    }
    rig.step(rig.k++);
  }
  gs.heartbeat();
  gs.arm();
  rig.fly_until_acks(gs, 1, [&](int k) {
    all_escs(k);
    rig.peers.send(42, report(3, k / 5));
  });
  ASSERT_EQ(gs.acks.size(), 1u) << "no COMMAND_ACK within 10 s";
  EXPECT_EQ(gs.acks[0].command, 400);
  EXPECT_EQ(gs.acks[0].result, link::mav::kResultFailed);
  EXPECT_TRUE(has_text(gs, "Arm refused: ESC index 3 used by nodes 23, 42")) << all_texts(gs);
  EXPECT_EQ(rig.loop->mode(), Mode::kDisarmed);
  EXPECT_EQ(rig.loop->last_arm_refusal(), ArmRefusal::kEscIndexConflict);

  // Node 42 stops; ESC 6 (node 25) stops too, for longer than status_timeout (0.5 s).
  const auto without_25 = [&](int k) {
    for (int i = 0; i < 8; ++i)
      if (i != 5) rig.peers.send(static_cast<uint8_t>(20 + i), report(i, k / 5));
  };
  for (int n = 0; n < 60; ++n) {
    if (rig.k % 5 == 0) without_25(rig.k);
    rig.step(rig.k++);
  }
  gs.texts.clear();
  gs.arm();
  rig.fly_until_acks(gs, 2, without_25);
  ASSERT_EQ(gs.acks.size(), 2u);
  EXPECT_EQ(gs.acks[1].result, link::mav::kResultTemporarilyRejected);
  EXPECT_TRUE(has_text(gs, "Arm refused: thruster 6 ESC offline (node 25)")) << all_texts(gs);
  EXPECT_EQ(rig.loop->mode(), Mode::kDisarmed);

  // Every ESC reporting: accepted.
  for (int n = 0; n < 10; ++n) {
    if (rig.k % 5 == 0) all_escs(rig.k);
    rig.step(rig.k++);
  }
  gs.arm();
  rig.fly_until_acks(gs, 3, all_escs);
  ASSERT_EQ(gs.acks.size(), 3u);
  EXPECT_EQ(gs.acks[2].result, link::mav::kResultAccepted) << all_texts(gs);
  EXPECT_EQ(rig.loop->mode(), Mode::kArmed);
}

// The table of reasons: every code has a name and a text, and the longest detail the ESC driver writes fits a
// STATUSTEXT (50 characters) after "Arm refused: ".
TEST(CanEscLoop, EveryRefusalHasANameAndTheLongestEscDetailFitsAStatusText) {
  for (int i = 0; i < static_cast<int>(ArmRefusal::kCount); ++i) {
    const ArmRefusalInfo& r = arm_refusal_info(static_cast<ArmRefusal>(i));
    EXPECT_EQ(static_cast<int>(r.code), i);
    EXPECT_GT(std::string(r.name).size(), 0u);
    if (i != 0) {
      EXPECT_GT(std::string(r.text).size(), 0u);
    }
  }
  char buf[51];
  format_arm_refusal(ArmRefusal::kEscIndexConflict, "ESC index 19 used by nodes 126, 127", buf, sizeof buf);
  EXPECT_EQ(std::string(buf), "Arm refused: ESC index 19 used by nodes 126, 127");
  EXPECT_LE(std::string(buf).size(), 50u);
  format_arm_refusal(ArmRefusal::kEscOffline, "thruster 8 ESC critical (node 127)", buf, sizeof buf);
  EXPECT_LE(std::string(buf).size(), 50u);
  format_arm_refusal(ArmRefusal::kCalibrating, "", buf, sizeof buf);
  EXPECT_EQ(std::string(buf), "Arm refused: sensors calibrating");
}

}  // namespace
}  // namespace firmware
