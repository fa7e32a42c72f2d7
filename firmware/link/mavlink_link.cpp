#include "firmware/link/mavlink_link.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "control/model/kinematics.hpp"
#include "firmware/link/mavlink_messages.hpp"
#include "firmware/link/udp_socket.hpp"

namespace firmware::link {

namespace {
enum Stream : std::size_t { kHeartbeat, kSysStatus, kAttitude, kLocalPosition, kPressure, kServo };

uint16_t to_us(double u) noexcept {
  // Normalised command → the PWM convention of the ESCs (1500 µs neutral, ±400 µs full scale).
  return static_cast<uint16_t>(std::lround(1500.0 + 400.0 * std::clamp(u, -1.0, 1.0)));
}
}  // namespace

bool parse_rate(const std::string& spec, MavlinkRates& r, std::string& why) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos) {
    why = "'" + spec + "': expected NAME=HZ";
    return false;
  }
  const std::string name = spec.substr(0, eq);
  double hz = 0;
  try {
    std::size_t used = 0;
    hz = std::stod(spec.substr(eq + 1), &used);
    if (used != spec.size() - eq - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    why = "'" + spec + "': HZ must be a number";
    return false;
  }
  if (!(hz >= 0.0 && hz <= 100.0)) {
    why = "'" + spec + "': HZ must be in [0, 100]";
    return false;
  }
  double* slot = name == "heartbeat"         ? &r.heartbeat_hz
                 : name == "sys_status"      ? &r.sys_status_hz
                 : name == "attitude"        ? &r.attitude_hz
                 : name == "local_position"  ? &r.local_position_hz
                 : name == "scaled_pressure" ? &r.scaled_pressure_hz
                 : name == "servo_output"    ? &r.servo_output_hz
                                             : nullptr;
  if (slot == nullptr) {
    why =
        "'" + name +
        "': unknown stream (heartbeat, sys_status, attitude, local_position, scaled_pressure, servo_output)";
    return false;
  }
  *slot = hz;
  return true;
}

MavlinkLink::MavlinkLink(MavlinkConfig cfg, hal::Clock& clock, PilotInbox& in, PilotOutbox& out)
    : cfg_(std::move(cfg)), clock_(clock), in_(in), out_(out) {}

MavlinkLink::~MavlinkLink() {
  stop();
}

void MavlinkLink::start() {
  if (thread_.joinable()) return;
  if (!cfg_.gcs_address.empty()) {
    sockaddr_in gcs{};
    gcs.sin_family = AF_INET;
    gcs.sin_port = htons(cfg_.gcs_port);
    if (inet_pton(AF_INET, cfg_.gcs_address.c_str(), &gcs.sin_addr) != 1)
      throw std::runtime_error("mavlink: ground station address '" + cfg_.gcs_address +
                               "' is not an IPv4 dotted quad");
    std::memcpy(dest_.data(), &gcs, sizeof gcs);
    dest_len_ = sizeof gcs;
  }
  const BoundUdp udp = open_bound_udp("mavlink", cfg_.bind_address, cfg_.port);
  fd_ = udp.fd;
  bound_port_ = udp.port;
  in_.heartbeat_ns.store(clock_.now_ns(), std::memory_order_relaxed);  // link loss counts from start-up
  next_due_ns_.fill(clock_.now_ns());
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

namespace {
mav::Heartbeat heartbeat_of(const Telemetry& t) noexcept {
  mav::Heartbeat h;
  h.type = mav::kMavTypeSubmarine;
  h.autopilot = mav::kMavAutopilotGeneric;
  const auto fm = static_cast<FlightMode>(t.flight_mode);
  h.custom_mode = custom_mode(fm);
  h.base_mode = mav::kModeFlagCustomModeEnabled | mav::kModeFlagManualInputEnabled |
                (fm != FlightMode::kManual ? mav::kModeFlagStabilizeEnabled : 0) |
                (fm == FlightMode::kGuided || fm == FlightMode::kAuto ? mav::kModeFlagGuidedEnabled : 0) |
                (fm == FlightMode::kAuto ? mav::kModeFlagAutoEnabled : 0) | (t.armed ? mav::kModeFlagSafetyArmed : 0);
  h.system_status = t.loop_mode == static_cast<uint8_t>(Mode::kFailsafe) ? mav::kMavStateCritical
                    : t.armed                                            ? mav::kMavStateActive
                                                                         : mav::kMavStateStandby;
  return h;
}
}  // namespace

void MavlinkLink::stop() noexcept {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  // The vehicle's last state (after its shutdown: disarmed) to the ground station, so it does not wait for a
  // heartbeat timeout to learn it. The link thread is gone: nothing else sends on the socket now.
  Telemetry t;
  if (fd_ >= 0 && out_.telemetry.read(t)) send(heartbeat_of(t));
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

template <class M>
void MavlinkLink::send(const M& m) noexcept {
  if (dest_len_ == 0) return;
  std::array<uint8_t, mav::kMaxFrame> buf{};
  mav::FrameHeader h;
  h.seq = seq_++;
  h.sysid = cfg_.sysid;
  h.compid = cfg_.compid;
  const std::size_t n = mav::pack(h, m, buf.data());
  if (n > 0 && ::sendto(fd_, buf.data(), n, 0, reinterpret_cast<const sockaddr*>(dest_.data()), dest_len_) ==
                   static_cast<ssize_t>(n))
    frames_out_.fetch_add(1, std::memory_order_relaxed);
}

void MavlinkLink::run() noexcept {
  std::array<uint8_t, 2048> buf{};
  while (!stop_.load(std::memory_order_relaxed)) {
    pollfd pfd{fd_, POLLIN, 0};
    const int r = ::poll(&pfd, 1, cfg_.poll_timeout_ms);
    if (r > 0) {
      for (;;) {
        sockaddr_storage from{};
        socklen_t from_len = sizeof from;
        const ssize_t n =
            ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
        if (n < 0) break;
        // One datagram, whole frames: nothing of it is kept for the next one (a false start marker inside an
        // unhandled frame must not swallow the frames after it).
        parser_.feed_datagram(buf.data(), static_cast<std::size_t>(n),
                              [&](const mav::Frame& f) { on_frame(f, &from, from_len); });
        for (std::size_t d = 0; d < drops_.size(); ++d)
          drops_[d].store(parser_.dropped(static_cast<mav::Drop>(d)), std::memory_order_relaxed);
        lost_.store(parser_.lost(), std::memory_order_relaxed);
      }
    }
    PilotMessage m;
    while (out_.messages.pop(m)) {
      if (m.kind == PilotMessage::Kind::kAck) {
        mav::CommandAck a;
        a.command = m.command;
        a.result = m.result;
        a.target_system = m.sysid;
        a.target_component = m.compid;
        send(a);
      } else {
        mav::StatusText t;
        t.severity = m.severity;
        t.text = m.text;
        send(t);
      }
    }
    send_telemetry(clock_.now_ns());
  }
}

void MavlinkLink::on_frame(const mav::Frame& f, const void* from, unsigned from_len) noexcept {
  frames_in_.fetch_add(1, std::memory_order_relaxed);
  if (f.sysid == cfg_.sysid) {  // our own frames looped back, or a second vehicle with our id
    ignored_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto for_us = [&](uint8_t target_system) { return target_system == 0 || target_system == cfg_.sysid; };
  auto post = [&](const PilotRequest& r) {
    if (!in_.requests.push(r)) in_.requests_dropped.fetch_add(1, std::memory_order_relaxed);
  };
  switch (f.msgid) {
    case mav::Heartbeat::kId: {
      // A ground station is present: the link-loss failsafe's heartbeat, and where telemetry goes from now
      // on. Other systems' heartbeats (a companion computer, a camera) are not a pilot.
      mav::Heartbeat hb;
      decode(f, hb);
      if (hb.type != mav::kMavTypeGcs) break;
      in_.heartbeat_ns.store(clock_.now_ns(), std::memory_order_relaxed);
      if (from_len <= dest_.size()) {
        std::memcpy(dest_.data(), from, from_len);
        dest_len_ = from_len;
      }
      return;
    }
    case mav::ManualControl::kId: {
      mav::ManualControl mc;
      decode(f, mc);
      if (!for_us(mc.target)) break;
      ManualInput mi;
      mi.x = mc.x;
      mi.y = mc.y;
      mi.z = mc.z;
      mi.r = mc.r;
      mi.buttons = mc.buttons;
      mi.t_ns = clock_.now_ns();
      in_.manual.write(mi);
      return;
    }
    case mav::CommandLong::kId: {
      mav::CommandLong c;
      decode(f, c);
      if (!for_us(c.target_system)) break;
      PilotRequest r;
      r.command = c.command;
      r.sysid = f.sysid;
      r.compid = f.compid;
      if (c.command == mav::kCmdComponentArmDisarm && (c.param[0] == 1.0f || c.param[0] == 0.0f)) {
        r.kind = c.param[0] == 1.0f ? PilotRequest::Kind::kArm : PilotRequest::Kind::kDisarm;
        post(r);  // a "force" param2 is not honoured: arming checks always apply
        return;
      }
      if (c.command == mav::kCmdDoSetMode &&
          (static_cast<uint32_t>(c.param[0]) & mav::kModeFlagCustomModeEnabled) && c.param[1] >= 0.0f &&
          c.param[1] < 1e6f) {
        r.kind = PilotRequest::Kind::kSetMode;
        r.custom_mode = static_cast<uint32_t>(c.param[1]);
        post(r);
        return;
      }
      mav::CommandAck a;  // anything else: unsupported, answered here
      a.command = c.command;
      a.result = mav::kResultUnsupported;
      a.target_system = f.sysid;
      a.target_component = f.compid;
      send(a);
      return;
    }
    case mav::SetPositionTargetLocalNed::kId: {
      mav::SetPositionTargetLocalNed p;
      decode(f, p);
      if (!for_us(p.target_system) || p.coordinate_frame != mav::kFrameLocalNed) break;
      PositionTarget t;
      t.x_m = p.x_m;
      t.y_m = p.y_m;
      t.z_m = p.z_m;
      t.yaw_rad = p.yaw_rad;
      t.type_mask = p.type_mask;
      in_.position_target.write(t);
      return;
    }
    case mav::SetAttitudeTarget::kId: {
      mav::SetAttitudeTarget a;
      decode(f, a);
      if (!for_us(a.target_system)) break;
      const double w = a.q[0], x = a.q[1], y = a.q[2], z = a.q[3];
      const double n = std::sqrt(w * w + x * x + y * y + z * z);
      if (!(n > 0.5 && n < 1.5)) break;  // not a rotation
      AttitudeTarget t;                  // ZYX Euler angles of the (normalised) quaternion
      t.roll_rad = static_cast<float>(std::atan2(2 * (w * x + y * z), n * n - 2 * (x * x + y * y)));
      t.pitch_rad = static_cast<float>(std::asin(std::clamp(2 * (w * y - z * x) / (n * n), -1.0, 1.0)));
      t.yaw_rad = static_cast<float>(std::atan2(2 * (w * z + x * y), n * n - 2 * (y * y + z * z)));
      t.type_mask = a.type_mask;
      in_.attitude_target.write(t);
      return;
    }
    default:  // a valid frame of a message we do not act on (the parser checked it against the dialect table)
      unhandled_.fetch_add(1, std::memory_order_relaxed);
      return;
  }
  ignored_.fetch_add(1, std::memory_order_relaxed);
}

void MavlinkLink::send_telemetry(int64_t now_ns) noexcept {
  Telemetry t;
  if (!out_.telemetry.read(t)) return;
  const std::array<double, 6> hz{cfg_.rates.heartbeat_hz,       cfg_.rates.sys_status_hz,
                                 cfg_.rates.attitude_hz,        cfg_.rates.local_position_hz,
                                 cfg_.rates.scaled_pressure_hz, cfg_.rates.servo_output_hz};
  const auto ms = static_cast<uint32_t>(std::max(0.0, t.t_s * 1000.0));
  for (std::size_t s = 0; s < hz.size(); ++s) {
    if (hz[s] <= 0.0 || now_ns < next_due_ns_[s]) continue;
    const auto period = static_cast<int64_t>(1e9 / hz[s]);
    next_due_ns_[s] = std::max(next_due_ns_[s] + period, now_ns);  // no bursts after a stall
    switch (s) {
      case kHeartbeat:
        send(heartbeat_of(t));
        break;
      case kSysStatus: {
        mav::SysStatus ss;
        constexpr uint32_t kGyro = 1, kAccel = 2, kPressure = 8, kMotors = 0x8000;  // MAV_SYS_STATUS_SENSOR
        ss.sensors_present = kGyro | kAccel | kPressure | kMotors;
        ss.sensors_enabled = ss.sensors_present;
        ss.sensors_health = (t.attitude_valid ? kGyro | kAccel : 0) | (t.depth_valid ? kPressure : 0) |
                            (t.loop_mode != static_cast<uint8_t>(Mode::kFailsafe) ? kMotors : 0);
        ss.voltage_battery = UINT16_MAX;  // not measured
        ss.current_battery = -1;
        ss.battery_remaining = -1;
        ss.errors_comm =
            static_cast<uint16_t>(std::min<uint64_t>(parser_.dropped(mav::Drop::kBadCrc), 0xffff));
        send(ss);
        break;
      }
      case kAttitude: {
        mav::Attitude a;
        a.time_boot_ms = ms;
        a.roll_rad = static_cast<float>(t.eta[3]);
        a.pitch_rad = static_cast<float>(t.eta[4]);
        a.yaw_rad = static_cast<float>(t.eta[5]);
        a.rollspeed_radps = static_cast<float>(t.nu[3]);
        a.pitchspeed_radps = static_cast<float>(t.nu[4]);
        a.yawspeed_radps = static_cast<float>(t.nu[5]);
        send(a);
        break;
      }
      case kLocalPosition: {
        mav::LocalPositionNed p;
        p.time_boot_ms = ms;
        p.x_m = static_cast<float>(t.eta[0]);
        p.y_m = static_cast<float>(t.eta[1]);
        p.z_m = static_cast<float>(t.eta[2]);
        const control::Vec3 v = control::rotation_zyx(t.eta[3], t.eta[4], t.eta[5]) *
                                control::Vec3(t.nu[0], t.nu[1], t.nu[2]);  // body → NED
        p.vx_mps = static_cast<float>(v(0));
        p.vy_mps = static_cast<float>(v(1));
        p.vz_mps = static_cast<float>(v(2));
        send(p);
        break;
      }
      case kPressure: {
        mav::ScaledPressure sp;
        sp.time_boot_ms = ms;
        sp.press_abs_hpa = static_cast<float>(t.pressure_pa * 0.01);
        sp.temperature_cdegc = 0;  // not reported by the loop
        send(sp);
        break;
      }
      case kServo: {
        mav::ServoOutputRaw so;
        so.time_usec = static_cast<uint32_t>(static_cast<uint64_t>(t.t_s * 1e6));
        for (std::size_t i = 0; i < 8; ++i) so.servo_us[i] = to_us(t.u[i]);
        send(so);
        break;
      }
      default:
        break;
    }
  }
}

}  // namespace firmware::link
