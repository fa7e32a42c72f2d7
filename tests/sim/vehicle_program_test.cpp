// The vehicle program itself: rov-fw's start-up (run_fw: hardware file with its [failsafe] table, vehicle,
// controller) and run_vehicle, flown on a SimBoard built from that hardware file (the real drivers on fake
// chips around the nonlinear plant) with a topside on the UDP command channel, in real time. The test is the
// topside: heartbeats, arms, sends a depth set-point, reads the state replies, then goes silent; the hardware
// file's short link timeouts must trip hold and then surface.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "firmware/app/sim_board.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/vehicle/fw_app.hpp"
#include "tests/support/udp_topside.hpp"

namespace firmware {
namespace {

const std::string kRoot = ROV_SOURCE_DIR;

/// A port free at the time of asking (the program binds it right after).
uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  (void)::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(VehicleProgram, RovFwOnASimBoardFliesWithItsFailsafeTableAndACommandChannel) {
  const config::Scenario world =
      config::load_scenario(kRoot + "/host_sim/scenarios/vehicle/simboard_world.toml");
  const control::VehicleParams truth = config::load_vehicle(world.vehicle_file);
  vehicle::FwOptions o;
  o.hardware_file = kRoot + "/tests/sim/data/hardware_simboard.toml";
  o.vehicle_file = kRoot + "/firmware/config/bluerov2_heavy.toml";
  o.controller_file = kRoot + "/firmware/config/lqi_default.toml";
  o.rate_hz = 50.0;  // a loaded test machine's stalls stay under the overrun watchdog's 5 periods
  o.duration_s = 9.0;
  o.command_port = free_udp_port();
  const vehicle::BoardFactory sim = [&](const config::HardwareConfig& hw) -> std::unique_ptr<Board> {
    return SimBoard::from_hardware(hw, world, truth, /*realtime=*/true);
  };
  std::ostringstream out, err;
  int rc = -1;
  std::thread fw([&] { rc = vehicle::run_fw(o, sim, out, err); });

  rov_test::UdpTopside top(o.command_port);
  std::string replies;
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  bool armed_sent = false, setpoint_sent = false;
  while (since() < 5.0) {  // heartbeats at 10 Hz; arm once calibrated; dive to 1 m
    (void)top.send(R"({"type":"heartbeat"})");
    if (!armed_sent && since() > 2.8) {
      (void)top.send(R"({"type":"arm"})");
      armed_sent = true;
    }
    if (!setpoint_sent && since() > 3.0) {
      (void)top.send(R"({"type":"setpoint","eta_d":[0,0,1.0,0,0,0]})");
      setpoint_sent = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    replies += top.drain();
  }
  const double silent_at_s =
      since();  // silence: the [failsafe] table says hold after 0.5 s, surface 1 s later
  fw.join();
  replies += top.drain();
  const std::string log = out.str();
  ASSERT_EQ(rc, 0) << log << err.str();

  EXPECT_NE(log.find("board sim"), std::string::npos) << log;
  EXPECT_NE(log.find("device thrusters: ok: PCA9685 + ESC PWM drivers on a fake PCA9685"), std::string::npos)
      << log;
  EXPECT_NE(log.find("device imu: ok: ICM-20602 driver on a register-level fake chip"), std::string::npos)
      << log;
  EXPECT_NE(log.find("device dvl: ok: simulated A50"), std::string::npos) << log;
  EXPECT_NE(replies.find(R"("state":"armed")"), std::string::npos) << replies;
  // The estimate's depth in the last armed reply: diving towards 1 m.
  const std::regex eta(R"re("state":"armed","failsafe":"none"[^\n]*"eta":\[[^,]+,[^,]+,([-0-9.e]+))re");
  double z_last = -1;
  for (std::sregex_iterator it(replies.begin(), replies.end(), eta), end; it != end; ++it)
    z_last = std::stod((*it)[1]);
  EXPECT_GT(z_last, 0.5) << replies;

  // Mode changes and events as rov-fw prints them: armed, then the link-loss hold and the surfacing.
  const std::regex ev(R"(event t=([0-9.e+-]+) ([a-z_]+) )");
  double armed_t = -1, lost_t = -1, surface_t = -1;
  for (std::sregex_iterator it(log.begin(), log.end(), ev), end; it != end; ++it) {
    const double t = std::stod((*it)[1]);
    const std::string what = (*it)[2];
    if (what == "armed" && armed_t < 0) armed_t = t;
    if (what == "link_lost" && lost_t < 0) lost_t = t;
    if (what == "link_lost_surfacing" && surface_t < 0) surface_t = t;
  }
  ASSERT_GT(armed_t, 0) << log;
  ASSERT_GT(lost_t, armed_t) << log;
  ASSERT_GT(surface_t, lost_t) << log;
  // The loop's clock starts after the program's start-up (configuration, drivers on their chips), so its
  // times are a little behind the test's: the hold comes link_timeout_s = 0.5 s after the silence at most
  // (the default 3 s would come later).
  EXPECT_LT(lost_t, silent_at_s + 0.5 + 0.1) << log;
  EXPECT_GT(lost_t, silent_at_s - 1.5) << log;
  EXPECT_NEAR(surface_t - lost_t, 1.0, 0.15) << "link_surface_s of the hardware file\n" << log;
  EXPECT_NE(log.find("stopped after"), std::string::npos) << log;
}

TEST(VehicleProgram, ASimBoardFromAHardwareFilePutsTheChipsWhereTheFileSays) {
  const config::Scenario world =
      config::load_scenario(kRoot + "/host_sim/scenarios/vehicle/simboard_world.toml");
  const control::VehicleParams truth = config::load_vehicle(world.vehicle_file);
  const config::HardwareConfig hw =
      config::load_hardware_config(kRoot + "/tests/sim/data/hardware_simboard.toml");
  ASSERT_EQ(hw.pca9685.address, 0x41);
  const std::unique_ptr<SimBoard> b = SimBoard::from_hardware(hw, world, truth, /*realtime=*/false);
  host_sim::chips::ChipBackedDevices* chips = b->backend().chips();
  ASSERT_NE(chips, nullptr) << "PWM thrusters: the drivers on fake chips";
  const uint8_t reg[1] = {0x00};  // PCA9685 MODE1
  uint8_t value[1] = {0};
  EXPECT_EQ(chips->i2c_bus().write_read(0x41, reg, value), hal::Status::kOk)
      << "the PCA9685 at the file's address";
  EXPECT_NE(chips->i2c_bus().write_read(0x40, reg, value), hal::Status::kOk)
      << "nothing at the default address";
  const LoopDevices d = b->devices();
  EXPECT_NE(d.thrusters, nullptr);
  EXPECT_NE(d.imu, nullptr);
  EXPECT_NE(d.dvl, nullptr) << "the file names a DVL";
  EXPECT_EQ(d.mag, nullptr) << "the file names no magnetometer";
}

}  // namespace
}  // namespace firmware
