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
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "drivers/dronecan/esc.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/app/sim_board.hpp"
#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/vehicle/fw_app.hpp"
#include "firmware/vehicle/run_vehicle.hpp"
#include "host_sim/can_esc_node.hpp"
#include "tests/support/source_tree.hpp"
#include "tests/support/text_regex.hpp"
#include "tests/support/udp_topside.hpp"

namespace firmware {
namespace {

using rov_test::kRoot;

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

/// rov-fw's start-up and run_vehicle (run_fw) on a SimBoard built from tests/sim/data/hardware_simboard.toml,
/// in real time on its own thread, with a command channel on a free loopback port.
struct FwOnSimBoard {
  explicit FwOnSimBoard(double duration_s)
      : world(config::load_scenario(kRoot + "/host_sim/scenarios/vehicle/simboard_world.toml")),
        truth(config::load_vehicle(world.vehicle_file)) {
    o.hardware_file = kRoot + "/tests/sim/data/hardware_simboard.toml";
    o.vehicle_file = kRoot + "/firmware/config/bluerov2_heavy.toml";
    o.controller_file = kRoot + "/firmware/config/lqi_default.toml";
    o.rate_hz = 50.0;  // a loaded test machine's stalls stay under the overrun watchdog's 5 periods
    o.duration_s = duration_s;
    o.command_port = free_udp_port();
    thread = std::thread([this] {
      const vehicle::BoardFactory sim = [this](const config::HardwareConfig& hw) -> std::unique_ptr<Board> {
        return SimBoard::from_hardware(hw, world, truth, /*realtime=*/true);
      };
      rc = vehicle::run_fw(o, sim, out, err);
    });
  }
  ~FwOnSimBoard() { join(); }
  FwOnSimBoard(const FwOnSimBoard&) = delete;
  FwOnSimBoard& operator=(const FwOnSimBoard&) = delete;
  void join() {
    if (thread.joinable()) thread.join();
  }

  const config::Scenario world;
  const control::VehicleParams truth;
  vehicle::FwOptions o;
  std::ostringstream out, err;
  int rc = -1;
  std::thread thread;
};

/// Seconds since construction (wall clock).
struct Stopwatch {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double operator()() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

TEST(VehicleProgram, RovFwOnASimBoardFliesWithItsFailsafeTableAndACommandChannel) {
  FwOnSimBoard fw(9.0);
  rov_test::UdpTopside top(fw.o.command_port);
  std::string replies;
  const Stopwatch since;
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
  const std::string log = fw.out.str();
  ASSERT_EQ(fw.rc, 0) << log << fw.err.str();

  EXPECT_NE(log.find("board sim"), std::string::npos) << log;
  EXPECT_NE(log.find("device thrusters: ok: PCA9685 + ESC PWM drivers on a fake PCA9685"), std::string::npos)
      << log;
  EXPECT_NE(log.find("device imu: ok: ICM-20602 driver on a register-level fake chip"), std::string::npos)
      << log;
  EXPECT_NE(log.find("device dvl: ok: simulated A50"), std::string::npos) << log;
  EXPECT_NE(replies.find(R"("state":"armed")"), std::string::npos) << replies;
  // The estimate's depth in the last armed reply: diving towards 1 m.
  const std::string eta = R"re("state":"armed","failsafe":"none"[^\n]*"eta":\[[^,]+,[^,]+,([-0-9.e]+))re";
  double z_last = -1;
  for (const auto& m : rov_test::regex_find_all(replies, eta)) z_last = std::stod(m.groups[1]);
  EXPECT_GT(z_last, 0.5) << replies;

  // Mode changes and events as rov-fw prints them: armed, then the link-loss hold and the surfacing.
  double armed_t = -1, lost_t = -1, surface_t = -1;
  for (const auto& m : rov_test::regex_find_all(log, R"(event t=([0-9.e+-]+) ([a-z_]+) )")) {
    const double t = std::stod(m.groups[1]);
    const std::string& what = m.groups[2];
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

// The command channel drives the vehicle's one flight-mode machine: guided (its set-points) at start, auto
// refused on rov-fw (no mission) with the reason in the state line, then surface climbs.
TEST(VehicleProgram, TheCommandChannelDrivesTheFlightModes) {
  FwOnSimBoard fw(11.0);
  rov_test::UdpTopside top(fw.o.command_port);
  const Stopwatch since;
  const std::string line = R"re("mode":"([a-z_]+)"[^\n]*"eta":\[[^,]+,[^,]+,([-0-9.e]+)[^\n]*)re";
  std::string guided_replies, surface_replies, refused;
  int step = 0;
  while (since() < 9.5) {
    (void)top.send(R"({"type":"heartbeat"})");
    if (step == 0 && since() > 2.8) (void)top.send(R"({"type":"arm"})"), ++step;
    if (step == 1 && since() > 3.0) (void)top.send(R"({"type":"setpoint","eta_d":[0,0,1.0,0,0,0]})"), ++step;
    if (step == 2 && since() > 5.5) (void)top.send(R"({"type":"mode","mode":"auto"})"), ++step;
    if (step == 3 && since() > 6.0) (void)top.send(R"({"type":"mode","mode":"surface"})"), ++step;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string r = top.drain();
    if (r.find("\"refused\"") != std::string::npos) refused += r;
    (step < 4 ? guided_replies : surface_replies) += r;
  }
  fw.join();
  ASSERT_EQ(fw.rc, 0) << fw.out.str() << fw.err.str();
  // At the end of the run the channel sends the last state, after the shutdown, unasked.
  const std::string last = top.drain();
  EXPECT_NE(last.find(R"("state":"disarmed")"), std::string::npos) << last;

  EXPECT_NE(refused.find(R"("mode":"guided")"), std::string::npos) << refused;
  EXPECT_NE(refused.find(R"("refused":"auto: no mission")"), std::string::npos) << refused;
  double z_guided = -1, z_surface = -1;
  std::string last_mode;
  for (const auto& m : rov_test::regex_find_all(guided_replies, line)) {
    EXPECT_EQ(m.groups[1], "guided") << m.groups[0];
    z_guided = std::stod(m.groups[2]);
  }
  for (const auto& m : rov_test::regex_find_all(surface_replies, line)) {
    last_mode = m.groups[1];
    z_surface = std::stod(m.groups[2]);
  }
  std::printf("[ figure ] command channel modes: z %.3f m in guided, %.3f m after 3.5 s of surface\n",
              z_guided, z_surface);
  EXPECT_GT(z_guided, 0.6) << guided_replies;
  EXPECT_EQ(last_mode, "surface") << surface_replies;
  EXPECT_LT(z_surface, z_guided - 0.4) << surface_replies;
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

// A DroneCAN hardware file: the SimBoard's ESC driver takes [hardware.dronecan] (node ID, ESC indices, Status
// timeout) and the simulated ESCs are wired by the same indices, so each thruster's command reaches its own
// thruster. With the driver's default map and the file's on the ESCs, thruster 0 would drive thruster 7.
TEST(VehicleProgram, ASimBoardFromADroneCanFileWiresTheEscsAsTheFileSays) {
  const config::Scenario world =
      config::load_scenario(kRoot + "/host_sim/scenarios/vehicle/simboard_world.toml");
  const control::VehicleParams truth = config::load_vehicle(world.vehicle_file);
  const config::HardwareConfig hw =
      config::load_hardware_config(kRoot + "/tests/sim/data/hardware_simboard_dronecan.toml");
  const std::unique_ptr<SimBoard> b = SimBoard::from_hardware(hw, world, truth, /*realtime=*/false);
  drivers::dronecan::DroneCanEsc* esc = b->backend().can_esc();
  host_sim::CanEscNode* node = b->backend().can_node();
  ASSERT_NE(esc, nullptr);
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(esc->config().node_id, 21);
  EXPECT_EQ(esc->config().esc_index[4], 12);
  EXPECT_EQ(esc->config().status_timeout_ns, 300'000'000);
  const LoopDevices d = b->devices();
  ASSERT_EQ(d.thrusters->arm(), hal::Status::kOk);
  for (int k = 0; k < 8; ++k) {
    std::array<double, hal::kThrusterCount> u{};
    u[static_cast<std::size_t>(k)] = 0.5;
    ASSERT_EQ(d.thrusters->write(u), hal::Status::kOk);
    for (int j = 0; j < 8; ++j)
      EXPECT_NEAR(node->commands()(j), j == k ? 0.5 : 0.0, 1e-3)
          << "command to thruster " << k << ", thruster " << j;
  }
  d.thrusters->disarm();
}

// Lights and camera tilt on the PCA9685's free channels (SERVO9/10_FUNCTION from a parameters file): the
// pilot's buttons (ArduSub's defaults: 14 lights1_brighter, 10 mount_tilt_up) move the pulses the fake chip
// decodes; they start off and centred, and the thrusters' neutral stop at the end leaves them where they
// were.
TEST(VehicleProgram, LightsAndCameraTiltDriveThePca9685sAuxiliaryOutputs) {
  const config::Scenario world =
      config::load_scenario(kRoot + "/host_sim/scenarios/vehicle/simboard_world.toml");
  const control::VehicleParams truth = config::load_vehicle(world.vehicle_file);
  const config::HardwareConfig hw =
      config::load_hardware_config(kRoot + "/tests/sim/data/hardware_simboard.toml");
  const auto params = std::filesystem::temp_directory_path() / "rovctl_aux_params.parm";
  std::ofstream(params) << "SERVO9_FUNCTION 181\nSERVO10_FUNCTION 7\n";
  const auto setup_for = [&](const config::HardwareConfig& h, std::unique_ptr<SimBoard>& b) {
    b = SimBoard::from_hardware(h, world, truth, /*realtime=*/false);
    (void)b->open();
    VehicleSetup s;
    s.vehicle = config::load_vehicle(kRoot + "/firmware/config/bluerov2_heavy.toml");
    s.controller = make_controller(kRoot + "/firmware/config/lqi_default.toml", s.vehicle,
                                   kRoot + "/firmware/config/bluerov2_heavy.toml", kGainsFileRequired, 50.0);
    s.loop.rate_hz = 50.0;
    s.loop.estimator = EstimatorMode::kSensors;
    s.links.scripted_pilot = true;
    s.params_file = params.string();
    s.steps = 100;
    return s;
  };
  struct Buttons final : VehicleHooks {
    explicit Buttons(host_sim::chips::FakePca9685& c) : chip(c) {}
    void before_step(double, int64_t t_ns, Loop&, link::PilotInbox* in) override {
      in->heartbeat_ns.store(t_ns);
      link::ManualInput mi;
      mi.t_ns = t_ns;
      if ((k >= 10 && k < 15) || (k >= 30 && k < 35)) mi.buttons = 1u << 14;
      if (k >= 50 && k < 55) mi.buttons = 1u << 10;
      in->manual.write(mi);
      if (k == 5) start = {chip.pulse_us(8), chip.pulse_us(9)};
      ++k;
    }
    host_sim::chips::FakePca9685& chip;
    int k = 0;
    std::array<double, 2> start{};
  };
  std::unique_ptr<SimBoard> b;
  VehicleSetup setup = setup_for(hw, b);
  host_sim::chips::ChipBackedDevices* chips = b->backend().chips();
  ASSERT_NE(chips, nullptr);
  Buttons hooks(chips->pca9685_chip());
  std::ostringstream out;
  const VehicleRun run = run_vehicle(*b, std::move(setup), hooks, out);
  EXPECT_EQ(run.params_loaded, 2);
  const double lights_us = chips->pca9685_chip().pulse_us(8), tilt_us = chips->pca9685_chip().pulse_us(9);
  std::printf(
      "[ figure ] SERVO9 lights %.1f -> %.1f us, SERVO10 tilt %.1f -> %.1f us (after the neutral stop)\n",
      hooks.start[0], lights_us, hooks.start[1], tilt_us);
  EXPECT_NEAR(hooks.start[0], 1100.0, 1.0) << "lights off at start";
  EXPECT_NEAR(hooks.start[1], 1500.0, 1.0) << "camera centred at start";
  EXPECT_NEAR(lights_us, 1100.0 + 800.0 * 2.0 / 8.0, 1.0) << "two steps of JS_LIGHTS_STEPS = 8";
  EXPECT_NEAR(tilt_us, 1500.0 + 400.0 * 5.0 / 45.0, 1.0) << "one CAM_TILT_STEP of 5 deg over CAM_TILT_MAX 45";
  for (int ch = 0; ch < 8; ++ch)
    EXPECT_NEAR(chips->pca9685_chip().pulse_us(ch), 1500.0, 1.0) << "thruster " << ch;

  // An output that is a thruster's channel: refused before anything runs, naming the parameter.
  config::HardwareConfig clash = hw;
  clash.esc.channels[3].pwm_channel = 8;
  std::unique_ptr<SimBoard> b2;
  VehicleSetup s2 = setup_for(clash, b2);
  Buttons h2(b2->backend().chips()->pca9685_chip());
  try {
    (void)run_vehicle(*b2, std::move(s2), h2, out);
    ADD_FAILURE() << "a thruster's channel was taken for the lights";
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(), "SERVO9_FUNCTION = 181: output 9 is a thruster's (hardware esc.channels)");
  }
  EXPECT_EQ(h2.k, 0) << "no step ran";
  std::filesystem::remove(params);
}

}  // namespace
}  // namespace firmware
