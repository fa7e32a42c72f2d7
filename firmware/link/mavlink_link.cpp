#include "firmware/link/mavlink_link.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <utility>

#include "control/model/kinematics.hpp"
#include "firmware/link/mavlink_messages.hpp"
#include "firmware/link/udp_socket.hpp"
#include "platform/linux/rt_setup.hpp"

namespace firmware::link {

namespace {
enum Stream : std::size_t {
  kHeartbeat,
  kSysStatus,
  kAttitude,
  kLocalPosition,
  kPressure,
  kServo,
  kVfrHud,
  kGlobalPosition,
  kScaledImu,
  kSystemTime,
  kNamedValues,
  kBatteryStatus,
};
/// The telemetry streams: their --mavlink-rate names, message ids (SET_MESSAGE_INTERVAL, REQUEST_MESSAGE) and
/// rates. One table for parsing, sending and the ground station's requests.
struct StreamInfo {
  Stream stream;
  const char* name;
  uint32_t msgid;
  double MavlinkRates::*rate_hz;
};
constexpr std::array<StreamInfo, 12> kStreams{{
    {kHeartbeat, "heartbeat", mav::Heartbeat::kId, &MavlinkRates::heartbeat_hz},
    {kSysStatus, "sys_status", mav::SysStatus::kId, &MavlinkRates::sys_status_hz},
    {kAttitude, "attitude", mav::Attitude::kId, &MavlinkRates::attitude_hz},
    {kLocalPosition, "local_position", mav::LocalPositionNed::kId, &MavlinkRates::local_position_hz},
    {kPressure, "scaled_pressure", mav::ScaledPressure::kId, &MavlinkRates::scaled_pressure_hz},
    {kServo, "servo_output", mav::ServoOutputRaw::kId, &MavlinkRates::servo_output_hz},
    {kVfrHud, "vfr_hud", mav::VfrHud::kId, &MavlinkRates::vfr_hud_hz},
    {kGlobalPosition, "global_position", mav::GlobalPositionInt::kId, &MavlinkRates::global_position_hz},
    {kScaledImu, "scaled_imu", mav::ScaledImu::kId, &MavlinkRates::scaled_imu_hz},
    {kSystemTime, "system_time", mav::SystemTime::kId, &MavlinkRates::system_time_hz},
    {kNamedValues, "named_values", mav::NamedValueFloat::kId, &MavlinkRates::named_values_hz},
    {kBatteryStatus, "battery_status", mav::BatteryStatus::kId, &MavlinkRates::battery_status_hz},
}};
static_assert(kStreams.size() == MavlinkLink::kStreamCount);
constexpr double kMaxRateHz = 100.0;

const StreamInfo* stream_of_msgid(uint32_t msgid) noexcept {
  for (const StreamInfo& i : kStreams)
    if (i.msgid == msgid) return &i;
  return nullptr;
}

/// The loop's time since start, µs, for every time_boot/time_usec field: never negative (a double out of an
/// unsigned range is undefined); the 32-bit fields take it modulo 2^32 as ArduPilot's do.
uint64_t boot_us(const Telemetry& t) noexcept {
  return t.t_s > 0.0 ? static_cast<uint64_t>(std::min(t.t_s, 1e12) * 1e6) : 0;  // NaN → 0
}

uint16_t to_us(double u) noexcept {
  // Normalised command → the PWM convention of the ESCs (1500 µs neutral, ±400 µs full scale).
  return static_cast<uint16_t>(std::lround(1500.0 + 400.0 * std::clamp(u, -1.0, 1.0)));
}
}  // namespace

bool esc_telemetry_group(const Telemetry& t, int first, mav::EscTelemetry4& m) noexcept {
  m = mav::EscTelemetry4{};
  bool any = false;
  const auto sat16 = [](double v) {
    return static_cast<uint16_t>(std::isfinite(v) ? std::clamp(std::lround(v), 0L, 65535L) : 0L);
  };
  for (int k = 0; k < 4; ++k) {
    const int i = first + k;
    if (i < 0 || i >= static_cast<int>(t.esc.size())) continue;
    const hal::EscTelemetry& e = t.esc[static_cast<std::size_t>(i)];
    if (!e.valid || e.age_ns > kEscTelemetryMaxAgeNs) continue;
    any = true;
    const auto j = static_cast<std::size_t>(k);
    const double temp = static_cast<double>(e.temperature_c);
    m.temperature_degc[j] =
        static_cast<uint8_t>(std::isfinite(temp) ? std::clamp(std::lround(temp), 0L, 255L) : 0L);
    m.voltage_cv[j] = sat16(static_cast<double>(e.voltage_v) * 100.0);
    m.current_ca[j] = sat16(static_cast<double>(e.current_a) * 100.0);
    m.rpm[j] = sat16(std::abs(static_cast<double>(e.rpm)));
    m.count[j] = static_cast<uint16_t>(e.reports & 0xFFFFu);
  }
  return any;
}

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
  if (!(hz >= 0.0 && hz <= kMaxRateHz)) {
    why = "'" + spec + "': HZ must be in [0, 100]";
    return false;
  }
  double* slot = nullptr;
  std::string names;
  for (const StreamInfo& i : kStreams) {
    if (name == i.name) slot = &(r.*i.rate_hz);
    names += names.empty() ? i.name : std::string(", ") + i.name;
  }
  if (slot == nullptr) {
    why = "'" + name + "': unknown stream (" + names + ")";
    return false;
  }
  *slot = hz;
  return true;
}

MavlinkLink::MavlinkLink(MavlinkConfig cfg, hal::Clock& clock, PilotInbox& in, PilotOutbox& out,
                         ParamStore& params, ParamSaver save)
    : cfg_(std::move(cfg)), clock_(clock), in_(in), out_(out), params_(params), save_(std::move(save)) {}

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
  h.autopilot = mav::kMavAutopilotArdupilotmega;  // ArduSub's identity (docs/pilot.md, "Identity")
  const auto fm = static_cast<FlightMode>(t.flight_mode);
  h.custom_mode = custom_mode(fm);
  h.base_mode = mav::kModeFlagCustomModeEnabled | mav::kModeFlagManualInputEnabled |
                (fm != FlightMode::kManual ? mav::kModeFlagStabilizeEnabled : 0) |
                (fm == FlightMode::kGuided || fm == FlightMode::kAuto ? mav::kModeFlagGuidedEnabled : 0) |
                (fm == FlightMode::kAuto ? mav::kModeFlagAutoEnabled : 0) |
                (t.armed ? mav::kModeFlagSafetyArmed : 0);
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
  (void)platform::linux_os::run_as_background_thread("rov-mavlink");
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
    // The parameter list, paced: a few per pass so a command behind the request is not queued behind 80.
    for (int k = 0; k < 8 && param_next_ < kParamCount; ++k) send_param(param_next_++);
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
      if (!for_us(mc.target) || f.sysid != params_.get_int(Param::kSysidMygcs)) break;
      last_buttons_ = mc.buttons;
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
      on_command(c.command, c.param, f.sysid, f.compid);
      return;
    }
    case mav::CommandInt::kId: {  // the same commands; x, y, z are params 5-7
      mav::CommandInt c;
      decode(f, c);
      if (!for_us(c.target_system)) break;
      on_command(
          c.command,
          {c.param1, c.param2, c.param3, c.param4, static_cast<float>(c.x), static_cast<float>(c.y), c.z},
          f.sysid, f.compid);
      return;
    }
    case mav::SetMode::kId: {  // the legacy mode message: as DO_SET_MODE, answered by STATUSTEXT only
      mav::SetMode m;
      decode(f, m);
      if (!for_us(m.target_system) || (m.base_mode & mav::kModeFlagCustomModeEnabled) == 0) break;
      PilotRequest r;
      r.kind = PilotRequest::Kind::kSetMode;
      r.custom_mode = m.custom_mode;
      r.sysid = f.sysid;
      r.compid = f.compid;
      post(r);
      return;
    }
    case mav::TimeSync::kId: {  // a request (tc1 = 0) is answered with our time; answers to others are not
                                // ours
      mav::TimeSync t;
      decode(f, t);
      if (t.tc1 != 0) break;
      mav::TimeSync reply;
      reply.tc1 = clock_.now_ns();
      reply.ts1 = t.ts1;
      reply.target_system = f.sysid;
      reply.target_component = f.compid;
      send(reply);
      return;
    }
    case mav::MissionRequestList::kId: {  // no mission on board: an empty list of any mission type
      mav::MissionRequestList m;
      decode(f, m);
      if (!for_us(m.target_system)) break;
      mav::MissionCount c;
      c.count = 0;
      c.target_system = f.sysid;
      c.target_component = f.compid;
      c.mission_type = m.mission_type;
      send(c);
      return;
    }
    case mav::RequestDataStream::kId: {  // the legacy stream groups, mapped onto our streams
      mav::RequestDataStream m;
      decode(f, m);
      if (!for_us(m.target_system)) break;
      const double hz = m.start_stop == 0 ? 0.0 : std::min<double>(m.req_message_rate_hz, kMaxRateHz);
      if (m.start_stop != 0 && m.req_message_rate_hz == 0) return;  // "start at rate 0": nothing to change
      // MAV_DATA_STREAM: 0 all, 1 raw sensors, 2 extended status, 3 RC channels, 6 position, 10/11 extra 1/2.
      for (const StreamInfo& i : kStreams) {
        if (i.stream == kHeartbeat) continue;
        const uint8_t id = m.req_stream_id;
        const bool in = id == 0 || (id == 1 && i.stream == kPressure) ||
                        (id == 2 && i.stream == kSysStatus) || (id == 3 && i.stream == kServo) ||
                        (id == 6 && (i.stream == kLocalPosition || i.stream == kGlobalPosition)) || (id == 10 && i.stream == kAttitude) ||
                        (id == 11 && i.stream == kVfrHud);
        if (in) cfg_.rates.*i.rate_hz = hz;
      }
      return;
    }
    case mav::RcChannelsOverride::kId: {  // ArduSub's channels: 3 throttle, 4 yaw, 5 forward, 6 lateral
      mav::RcChannelsOverride rc;
      decode(f, rc);
      if (!for_us(rc.target_system) || f.sysid != params_.get_int(Param::kSysidMygcs)) break;
      // 0 and UINT16_MAX release a channel (centred); otherwise 1100…1900 µs, 1500 centre.
      const auto axis = [](uint16_t us) -> int16_t {
        if (us == 0 || us == UINT16_MAX) return 0;
        return static_cast<int16_t>(std::clamp((static_cast<int>(us) - 1500) * 5 / 2, -1000, 1000));
      };
      ManualInput mi;
      mi.x = axis(rc.chan_raw[4]);
      mi.y = axis(rc.chan_raw[5]);
      mi.z = static_cast<int16_t>(500 + axis(rc.chan_raw[2]) / 2);
      mi.r = axis(rc.chan_raw[3]);
      mi.buttons = last_buttons_;  // no buttons on RC channels: no false press or release
      mi.t_ns = clock_.now_ns();
      in_.manual.write(mi);
      return;
    }
    case mav::ParamRequestList::kId: {
      mav::ParamRequestList m;
      decode(f, m);
      if (!for_us(m.target_system)) break;
      param_next_ = 0;  // a second request restarts the list
      return;
    }
    case mav::ParamRequestRead::kId: {
      mav::ParamRequestRead m;
      decode(f, m);
      if (!for_us(m.target_system)) break;
      Param p{};
      if (m.param_index >= 0 && static_cast<std::size_t>(m.param_index) < kParamCount)
        send_param(static_cast<std::size_t>(m.param_index));
      else if (m.param_index < 0 && find_param(m.param_id.data(), m.param_id.size(), p))
        send_param(static_cast<std::size_t>(p));
      else
        break;  // no such parameter: nothing to answer (the ground station times out)
      return;
    }
    case mav::ParamSet::kId: {
      mav::ParamSet m;
      decode(f, m);
      if (!for_us(m.target_system)) break;
      std::array<char, 17> id{};
      std::memcpy(id.data(), m.param_id.data(), m.param_id.size());
      on_param_set(id.data(), m.param_value);
      return;
    }
    case mav::Ping::kId: {  // a request (target 0) is answered to its sender with the same time and sequence
      mav::Ping p;
      decode(f, p);
      if (p.target_system != 0) break;
      mav::Ping reply = p;
      reply.target_system = f.sysid;
      reply.target_component = f.compid;
      send(reply);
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

void MavlinkLink::on_command(uint16_t command, const std::array<float, 7>& param, uint8_t sysid,
                             uint8_t compid) noexcept {
  const auto ack = [&](uint8_t result) {
    mav::CommandAck a;
    a.command = command;
    a.result = result;
    a.target_system = sysid;
    a.target_component = compid;
    send(a);
  };
  PilotRequest r;
  r.command = command;
  r.sysid = sysid;
  r.compid = compid;
  const auto post = [&](const PilotRequest& q) {
    if (!in_.requests.push(q)) in_.requests_dropped.fetch_add(1, std::memory_order_relaxed);
  };
  // A float param as a whole number in [0, max): a hostile NaN, 1e30 or −1 is no id, mode or flag (and never
  // reaches a float-to-integer conversion that could not hold it).
  const auto whole = [&](int i, float max, uint32_t& out) {
    const float v = param[static_cast<std::size_t>(i)];
    if (!(v >= 0.0f && v < max) || v != std::floor(v)) return false;
    out = static_cast<uint32_t>(v);
    return true;
  };
  uint32_t a = 0, b = 0;
  switch (command) {
    case mav::kCmdComponentArmDisarm:
      if (param[0] == 1.0f || param[0] == 0.0f) {
        r.kind = param[0] == 1.0f ? PilotRequest::Kind::kArm : PilotRequest::Kind::kDisarm;
        post(r);  // a "force" param2 is not honoured: arming checks always apply
        return;
      }
      break;
    case mav::kCmdDoSetMode:
      if (whole(0, 256.0f, a) && (a & mav::kModeFlagCustomModeEnabled) && whole(1, 1e6f, b)) {
        r.kind = PilotRequest::Kind::kSetMode;
        r.custom_mode = b;
        post(r);
        return;
      }
      break;
    case mav::kCmdDoMountControl: {  // param1 pitch (deg, + up); roll, yaw and the mount mode are ignored
      const float pitch = param[0];
      if (!std::isfinite(pitch)) break;
      r.kind = PilotRequest::Kind::kMountTilt;
      r.tilt_deg = pitch;
      post(r);
      return;
    }
    case mav::kCmdDoMotorTest: {
      // param1 thruster 1…8; param2 throttle type 0 percent (0…100, 50 = stop) or 1 PWM (µs, 1500 = stop);
      // param3 the value; param4 seconds; param5 motor count (one at a time: 0 or 1). The loop checks the rest.
      uint32_t instance = 0, type = 0, count = 0;
      if (!whole(0, 9.0f, instance) || instance < 1 || !whole(1, 2.0f, type) || !whole(4, 2.0f, count) ||
          !std::isfinite(param[2]) || !std::isfinite(param[3]))
        break;
      r.kind = PilotRequest::Kind::kMotorTest;
      r.thruster = static_cast<uint8_t>(instance - 1);
      r.test_u = type == 0 ? (param[2] - 50.0f) / 50.0f : (param[2] - 1500.0f) / 400.0f;
      r.test_s = param[3];
      post(r);
      return;
    }
    case mav::kCmdGetHomePosition:
      ack(mav::kResultAccepted);
      send_home();
      return;
    case mav::kCmdRequestAutopilotCapabilities:
      ack(mav::kResultAccepted);
      send_autopilot_version();
      return;
    case mav::kCmdRequestProtocolVersion:
      ack(mav::kResultAccepted);
      send(mav::ProtocolVersion{});
      return;
    case mav::kCmdRequestMessage: {
      if (!whole(0, 16777216.0f, a)) break;  // message ids are 24 bits
      const uint32_t id = a;
      if (id == mav::AutopilotVersion::kId) {
        ack(mav::kResultAccepted);
        send_autopilot_version();
        return;
      }
      if (id == mav::ProtocolVersion::kId) {
        ack(mav::kResultAccepted);
        send(mav::ProtocolVersion{});
        return;
      }
      if (id == mav::HomePosition::kId) {
        ack(mav::kResultAccepted);
        send_home();
        return;
      }
      if (const StreamInfo* i = stream_of_msgid(id)) {
        ack(mav::kResultAccepted);
        next_due_ns_[i->stream] = 0;  // sent now, even when the stream is off
        force_[i->stream] = true;
        return;
      }
      break;
    }
    case mav::kCmdSetMessageInterval: {
      const StreamInfo* i = whole(0, 16777216.0f, a) ? stream_of_msgid(a) : nullptr;
      if (i == nullptr) break;
      const float us = param[1];
      double hz;
      if (us == -1.0f)
        hz = 0.0;  // off
      else if (us == 0.0f)
        hz = MavlinkRates{}.*i->rate_hz;  // the default
      else if (us > 0.0f)
        hz = std::min(1e6 / static_cast<double>(us), kMaxRateHz);
      else
        break;
      cfg_.rates.*i->rate_hz = hz;
      next_due_ns_[i->stream] = 0;
      ack(mav::kResultAccepted);
      return;
    }
    default:
      break;
  }
  ack(mav::kResultUnsupported);
}

void MavlinkLink::send_autopilot_version() noexcept {
  mav::AutopilotVersion v;
  v.capabilities = mav::kCapMavlink2 | mav::kCapCommandInt | mav::kCapMissionInt | mav::kCapParamFloat |
                   mav::kCapParamEncodeCCast | mav::kCapSetAttitudeTarget | mav::kCapSetPositionTargetLocalNed;
  v.flight_sw_version = kFlightSwVersion;
  v.uid = cfg_.sysid;
  send(v);
}

void MavlinkLink::send_text(uint8_t severity, const char* text) noexcept {
  mav::StatusText t;
  t.severity = severity;
  for (std::size_t i = 0; i < t.text.size() && text[i] != '\0'; ++i) t.text[i] = text[i];
  send(t);
}

void MavlinkLink::send_param(std::size_t index) noexcept {
  const ParamInfo& info = param_table()[index];
  mav::ParamValue v;
  v.param_value = params_.get(static_cast<Param>(index));  // integers as their value (PARAM_ENCODE_C_CAST)
  v.param_count = static_cast<uint16_t>(kParamCount);
  v.param_index = static_cast<uint16_t>(index);
  std::memcpy(v.param_id.data(), info.name.data(), v.param_id.size());
  v.param_type = static_cast<uint8_t>(info.type);
  send(v);
}

void MavlinkLink::on_param_set(const char* id, float value) noexcept {
  char buf[51];  // a STATUSTEXT holds 50 characters
  Param p{};
  if (!find_param(id, 16, p)) {
    std::snprintf(buf, sizeof buf, "param %.16s unknown", id);
    send_text(mav::kSeverityWarning, buf);
    ignored_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  Telemetry t;
  const bool armed = out_.telemetry.read(t) && t.armed;
  char why[40];
  const float before = params_.get(p);
  if (!params_.set(p, value, armed, why, sizeof why)) {
    std::snprintf(buf, sizeof buf, "%.16s refused: %.24s", param_info(p).name.data(), why);
    send_text(mav::kSeverityWarning, buf);
  } else if (params_.get(p) != before) {
    std::string err;
    if (save_ && !save_(err)) {
      std::snprintf(buf, sizeof buf, "params not saved: %.30s", err.c_str());
      send_text(mav::kSeverityError, buf);
    }
    if (param_info(p).apply == ParamApply::kRestart) {
      std::snprintf(buf, sizeof buf, "%.16s: used from the next start", param_info(p).name.data());
      send_text(mav::kSeverityNotice, buf);
    }
  }
  send_param(static_cast<std::size_t>(p));  // the value now stored: the new one, or the old one if refused
}

void MavlinkLink::send_home() noexcept {
  // No global position under water: the local origin (the start pose), latitude/longitude/altitude 0.
  mav::HomePosition h;
  Telemetry t;
  h.time_usec = out_.telemetry.read(t) ? boot_us(t) : 0;
  send(h);
}

void MavlinkLink::send_telemetry(int64_t now_ns) noexcept {
  Telemetry t;
  if (!out_.telemetry.read(t)) return;
  const auto ms = static_cast<uint32_t>(boot_us(t) / 1000);
  for (const StreamInfo& info : kStreams) {
    const std::size_t s = info.stream;
    const double hz = cfg_.rates.*info.rate_hz;
    if (!force_[s] && (hz <= 0.0 || now_ns < next_due_ns_[s])) continue;
    force_[s] = false;
    if (hz > 0.0) {
      const auto period = static_cast<int64_t>(1e9 / hz);
      next_due_ns_[s] = std::max(next_due_ns_[s] + period, now_ns);  // no bursts after a stall
    }
    switch (s) {
      case kHeartbeat:
        send(heartbeat_of(t));
        break;
      case kSysStatus: {
        mav::SysStatus ss;
        constexpr uint32_t kGyro = 1, kAccel = 2, kPressure = 8, kMotors = 0x8000;  // MAV_SYS_STATUS_SENSOR
        ss.sensors_present = kGyro | kAccel | kPressure | kMotors;
        ss.sensors_enabled = ss.sensors_present;
        // No geofence, so never a breached one: its health bit set (MAVProxy reports "fence breach" when the
        // bit is clear, present or not).
        constexpr uint32_t kGeofence = 1u << 20;
        ss.sensors_health = (t.attitude_valid ? kGyro | kAccel : 0) | (t.depth_valid ? kPressure : 0) |
                            (t.loop_mode != static_cast<uint8_t>(Mode::kFailsafe) ? kMotors : 0) | kGeofence;
        // Battery: mV, cA, % (UINT16_MAX / −1 / −1 when there is no monitor or no valid sample).
        constexpr uint32_t kBattery = 1u << 25;  // MAV_SYS_STATUS_SENSOR_BATTERY
        if (t.battery_present) {
          ss.sensors_present |= kBattery;
          ss.sensors_enabled |= kBattery;
          if (t.battery_valid && !t.battery_critical) ss.sensors_health |= kBattery;
        }
        ss.voltage_battery = t.battery_valid ? static_cast<uint16_t>(std::clamp(t.battery_v * 1000.0, 0.0, 65534.0))
                                             : UINT16_MAX;
        ss.current_battery =
            t.battery_valid ? static_cast<int16_t>(std::clamp(t.battery_a * 100.0, 0.0, 32767.0)) : int16_t{-1};
        ss.battery_remaining = t.battery_valid && t.battery_remaining_pct >= 0.0
                                   ? static_cast<int8_t>(std::lround(t.battery_remaining_pct))
                                   : int8_t{-1};
        ss.errors_comm =
            static_cast<uint16_t>(std::min<uint64_t>(parser_.dropped(mav::Drop::kBadCrc), 0xffff));
        send(ss);
        break;
      }
      case kBatteryStatus: {
        if (!t.battery_present) break;
        mav::BatteryStatus b;
        if (t.battery_valid) {
          // No cell voltages measured: the pack's in cell 0 (the message's rule), up to 65.534 V.
          b.voltages_mv[0] = static_cast<uint16_t>(std::clamp(t.battery_v * 1000.0, 0.0, 65534.0));
          b.current_battery_ca = static_cast<int16_t>(std::clamp(t.battery_a * 100.0, 0.0, 32767.0));
          b.current_consumed_mah = static_cast<int32_t>(std::lround(t.battery_consumed_mah));
          b.battery_remaining = t.battery_remaining_pct >= 0.0
                                    ? static_cast<int8_t>(std::lround(t.battery_remaining_pct))
                                    : int8_t{-1};
        }
        b.charge_state = t.battery_critical ? 3 : t.battery_low ? 2 : 1;
        send(b);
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
        so.time_usec = static_cast<uint32_t>(boot_us(t));
        for (std::size_t i = 0; i < 8; ++i) so.servo_us[i] = to_us(t.u[i]);
        for (std::size_t i = 0; i < t.aux_us.size(); ++i) so.servo_us[8 + i] = t.aux_us[i];  // lights, tilt
        send(so);
        // With ESC telemetry (DroneCAN ESCs), ArduSub's ESC_TELEMETRY messages at the same rate.
        mav::EscTelemetry1To4 lo;
        mav::EscTelemetry5To8 hi;
        if (esc_telemetry_group(t, 0, lo)) send(lo);
        if (esc_telemetry_group(t, 4, hi)) send(hi);
        break;
      }
      case kVfrHud: {  // ArduSub's convention: depth as negative altitude
        mav::VfrHud h;
        const control::Vec3 v = control::rotation_zyx(t.eta[3], t.eta[4], t.eta[5]) *
                                control::Vec3(t.nu[0], t.nu[1], t.nu[2]);  // body → NED
        h.groundspeed_mps = static_cast<float>(std::hypot(v(0), v(1)));
        h.airspeed_mps = h.groundspeed_mps;  // no water-speed sensor: speed over ground
        h.alt_m = static_cast<float>(-t.eta[2]);
        h.climb_mps = static_cast<float>(-v(2));
        const double deg = std::fmod(t.eta[5] * 180.0 / 3.14159265358979323846 + 360.0, 360.0);
        h.heading_deg = static_cast<int16_t>(std::isfinite(deg) ? std::lround(deg) % 360 : 0);
        double sum = 0.0;
        for (double u : t.u) sum += std::abs(u);
        h.throttle_pct = static_cast<uint16_t>(std::lround(std::clamp(100.0 * sum / 8.0, 0.0, 100.0)));
        send(h);
        break;
      }
      case kGlobalPosition: {  // no global position: latitude/longitude 0; relative_alt = −depth (ArduSub)
        mav::GlobalPositionInt g;
        g.time_boot_ms = ms;
        const control::Vec3 v = control::rotation_zyx(t.eta[3], t.eta[4], t.eta[5]) *
                                control::Vec3(t.nu[0], t.nu[1], t.nu[2]);
        const auto cm = [](double mps) {
          return static_cast<int16_t>(std::clamp(std::lround(mps * 100.0), -32767L, 32767L));
        };
        const auto mm = [](double m) {
          return static_cast<int32_t>(std::clamp(std::llround(m * 1000.0), -2000000000LL, 2000000000LL));
        };
        g.alt_mm = mm(-t.eta[2]);
        g.relative_alt_mm = mm(-t.eta[2]);
        g.vx_cmps = cm(v(0));
        g.vy_cmps = cm(v(1));
        g.vz_cmps = cm(v(2));
        const double deg = std::fmod(t.eta[5] * 180.0 / 3.14159265358979323846 + 360.0, 360.0);
        g.hdg_cdeg = std::isfinite(deg) ? static_cast<uint16_t>(std::lround(deg * 100.0) % 36000) : UINT16_MAX;
        send(g);
        break;
      }
      case kScaledImu: {
        if (!t.imu_valid) break;  // truth mode, or no sample yet: nothing measured to report
        mav::ScaledImu m;
        m.time_boot_ms = ms;
        const auto i16 = [](double v) {
          return static_cast<int16_t>(std::clamp(std::isfinite(v) ? std::lround(v) : 0L, -32767L, 32767L));
        };
        constexpr double kG = 9.80665;
        m.xacc_mg = i16(t.accel_mps2[0] / kG * 1000.0);
        m.yacc_mg = i16(t.accel_mps2[1] / kG * 1000.0);
        m.zacc_mg = i16(t.accel_mps2[2] / kG * 1000.0);
        m.xgyro_mradps = i16(t.gyro_radps[0] * 1000.0);
        m.ygyro_mradps = i16(t.gyro_radps[1] * 1000.0);
        m.zgyro_mradps = i16(t.gyro_radps[2] * 1000.0);
        if (t.mag_valid) {  // µT → mgauss
          m.xmag_mgauss = i16(t.mag_ut[0] * 10.0);
          m.ymag_mgauss = i16(t.mag_ut[1] * 10.0);
          m.zmag_mgauss = i16(t.mag_ut[2] * 10.0);
        }
        m.temperature_cdegc = i16(t.imu_temperature_c * 100.0);
        if (m.temperature_cdegc == 0) m.temperature_cdegc = 1;  // 0 means "not reported"
        send(m);
        break;
      }
      case kSystemTime: {
        mav::SystemTime st;
        timespec ts{};
        ::clock_gettime(CLOCK_REALTIME, &ts);
        st.time_unix_usec = static_cast<uint64_t>(ts.tv_sec) * 1000000u + static_cast<uint64_t>(ts.tv_nsec) / 1000u;
        st.time_boot_ms = ms;
        send(st);
        break;
      }
      case kNamedValues: {
        const std::pair<const char*, float> values[] = {{"PilotGain", t.pilot_gain},
                                                        {"Lights1", t.lights[0]},
                                                        {"Lights2", t.lights[1]},
                                                        {"CamTilt", t.cam_tilt_deg}};
        for (const auto& [name, value] : values) {
          mav::NamedValueFloat nv;
          nv.time_boot_ms = ms;
          nv.value = value;
          for (std::size_t i = 0; i < nv.name.size() && name[i] != '\0'; ++i) nv.name[i] = name[i];
          send(nv);
        }
        break;
      }
      default:
        break;
    }
  }
}

}  // namespace firmware::link
