#include "firmware/flightlog/schema.hpp"

#include <stdexcept>

#include "firmware/loop/arm_refusal.hpp"
#include "firmware/loop/events.hpp"
#include "firmware/loop/flight_mode.hpp"
#include "firmware/loop/loop.hpp"
#include "firmware/loop/supervisor.hpp"

namespace firmware::flightlog {

std::size_t RecordDesc::size() const noexcept {
  std::size_t n = 0;
  for (const FieldDesc& f : fields) n += size_of(f.type);
  return n;
}

namespace {
using F = FieldType;
constexpr const char* kEta[6] = {"x", "y", "z", "phi", "theta", "psi"};
constexpr const char* kNu[6] = {"u", "v", "w", "p", "q", "r"};
constexpr const char* kEtaUnit[6] = {"m", "m", "m", "rad", "rad", "rad"};
constexpr const char* kNuUnit[6] = {"m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"};
constexpr const char* kXyz[3] = {"x", "y", "z"};

struct Builder {
  RecordDesc d;
  Builder(RecordType id, const char* name, const char* what) : d{id, name, what, {}} {
    add("t_s", F::kF64, "s");
  }
  Builder& add(const std::string& name, F t, const std::string& unit) {
    d.fields.push_back({name, t, unit});
    return *this;
  }
  Builder& vec(const char* const* names, const char* const* units, int n, const std::string& prefix,
               const std::string& suffix = "") {
    for (int i = 0; i < n; ++i) add(prefix + names[i] + suffix, F::kF32, units[i]);
    return *this;
  }
  Builder& xyz(const std::string& prefix, const std::string& unit) {
    for (const char* a : kXyz) add(prefix + "_" + a, F::kF32, unit);
    return *this;
  }
};

template <class R>
RecordDesc checked(Builder& b) {
  if (b.d.id != RecordTypeOf<R>::value || b.d.size() != sizeof(R))
    throw std::logic_error("flight log schema: record " + b.d.name + " has " + std::to_string(b.d.size()) +
                           " bytes of fields, its struct " + std::to_string(sizeof(R)));
  return b.d;
}

std::vector<RecordDesc> build() {
  std::vector<RecordDesc> s;
  {
    Builder b(RecordType::kState, "state", "per step: estimate, set-point, tau, thruster commands, mode");
    b.vec(kEta, kEtaUnit, 6, "").vec(kNu, kNuUnit, 6, "");
    b.vec(kEta, kEtaUnit, 6, "", "_d").vec(kNu, kNuUnit, 6, "", "_d");
    const char* tau[6] = {"tau_x", "tau_y", "tau_z", "tau_k", "tau_m", "tau_n"};
    const char* tau_unit[6] = {"N", "N", "N", "N*m", "N*m", "N*m"};
    b.vec(tau, tau_unit, 6, "");
    for (int i = 1; i <= 8; ++i) b.add("cmd_" + std::to_string(i), F::kF32, "1");
    b.add("mode", F::kU8, "enum:mode")
        .add("supervisor", F::kU8, "enum:supervisor")
        .add("saturated", F::kU8, "1");
    b.add("failed_mask", F::kU8, "bits").add("thrusters_armed", F::kU8, "1");
    s.push_back(checked<StateRecord>(b));
  }
  {
    Builder b(RecordType::kTiming, "timing", "per step: step and task durations, jitter, deadline misses");
    b.add("step_us", F::kF32, "us").add("jitter_us", F::kF32, "us");
    for (int t = 0; t < static_cast<int>(Task::kCount); ++t)
      b.add(std::string("task_") + to_string(static_cast<Task>(t)) + "_us", F::kF32, "us");
    b.add("consecutive_misses", F::kU32, "1").add("deadline_misses", F::kU32, "1");
    s.push_back(checked<TimingRecord>(b));
  }
  {
    Builder b(RecordType::kTruth, "truth", "per step, simulation only: the plant's pose and velocity");
    b.vec(kEta, kEtaUnit, 6, "").vec(kNu, kNuUnit, 6, "");
    s.push_back(checked<TruthRecord>(b));
  }
  {
    Builder b(RecordType::kImu, "imu", "each new IMU sample (body frame, after the mounting)");
    b.add("timestamp_ns", F::kI64, "ns").xyz("gyro", "rad/s").xyz("accel", "m/s^2");
    b.add("temperature_c", F::kF32, "degC").add("valid", F::kU8, "1");
    s.push_back(checked<ImuRecord>(b));
  }
  {
    Builder b(RecordType::kDepth, "depth", "each new pressure sample");
    b.add("timestamp_ns", F::kI64, "ns")
        .add("pressure_pa", F::kF32, "Pa")
        .add("temperature_c", F::kF32, "degC");
    b.add("valid", F::kU8, "1");
    s.push_back(checked<DepthRecord>(b));
  }
  {
    Builder b(RecordType::kDvl, "dvl", "each new DVL sample (body velocity)");
    b.add("timestamp_ns", F::kI64, "ns").xyz("velocity", "m/s").add("figure_of_merit", F::kF32, "m/s");
    b.add("altitude_m", F::kF32, "m").add("velocity_valid", F::kU8, "1");
    s.push_back(checked<DvlRecord>(b));
  }
  {
    Builder b(RecordType::kMag, "mag", "each new magnetometer sample (raw, body frame)");
    b.add("timestamp_ns", F::kI64, "ns").xyz("field", "uT").add("temperature_c", F::kF32, "degC");
    b.add("valid", F::kU8, "1");
    s.push_back(checked<MagRecord>(b));
  }
  {
    Builder b(RecordType::kNav, "nav", "each new navigation-source sample (truth-feedback mode)");
    b.add("timestamp_ns", F::kI64, "ns").vec(kEta, kEtaUnit, 6, "").vec(kNu, kNuUnit, 6, "");
    b.add("valid", F::kU8, "1");
    s.push_back(checked<NavRecord>(b));
  }
  {
    Builder b(RecordType::kBattery, "battery",
              "each new power sample of the battery monitor, else 1 Hz; valid = 0 without one");
    b.add("voltage_v", F::kF32, "V").add("current_a", F::kF32, "A").add("consumed_mah", F::kF32, "mAh");
    b.add("remaining_pct", F::kF32, "%").add("valid", F::kU8, "1");
    s.push_back(checked<BatteryRecord>(b));
  }
  {
    Builder b(RecordType::kEvent, "event", "each loop event");
    b.add("code", F::kU8, "enum:event").add("detail", F::kI32, "1").add("value", F::kF64, "1");
    s.push_back(checked<EventRecord>(b));
  }
  {
    Builder b(RecordType::kMode, "mode", "each change of the supervisor state or the flight mode");
    b.add("mode", F::kU8, "enum:mode").add("supervisor", F::kU8, "enum:supervisor");
    b.add("flight_mode", F::kU8, "enum:flight_mode");
    s.push_back(checked<ModeRecord>(b));
  }
  {
    Builder b(RecordType::kLogStats, "log_stats", "the writer at each flush: records pushed and dropped");
    b.add("records_pushed", F::kU64, "1")
        .add("records_dropped", F::kU64, "1")
        .add("bytes_written", F::kU64, "B");
    b.add("file_index", F::kU32, "1").add("writer_cpu_s", F::kF32, "s");
    s.push_back(checked<LogStatsRecord>(b));
  }
  {
    Builder b(RecordType::kMove, "move",
              "simulation only, at start: a commanded move and its time-optimal bound");
    b.vec(kEta, kEtaUnit, 6, "from_").vec(kEta, kEtaUnit, 6, "to_").add("bound_s", F::kF32, "s");
    s.push_back(checked<MoveRecord>(b));
  }
  {
    Builder b(RecordType::kEsc, "esc", "each new ESC report (DroneCAN esc.Status) of a thruster");
    b.add("thruster", F::kU8, "1").add("node_id", F::kU8, "1");
    b.add("voltage_v", F::kF32, "V").add("current_a", F::kF32, "A").add("temperature_c", F::kF32, "degC");
    b.add("rpm", F::kI32, "rpm").add("power_rating_pct", F::kU8, "%");
    b.add("error_count", F::kU32, "1").add("reports", F::kU32, "1");
    s.push_back(checked<EscRecord>(b));
  }
  return s;
}

template <class E>
void put_enum(std::string& o, const char* name, int count, const char* (*str)(E)) {
  for (int i = 0; i < count; ++i)
    o += std::string("enum ") + name + " " + std::to_string(i) + " " + str(static_cast<E>(i)) + "\n";
}
const char* mode_str(Mode m) {
  return to_string(m);
}
const char* sup_str(SupervisorState s) {
  return to_string(s);
}
const char* event_str(EventCode c) {
  return to_string(c);
}
const char* flight_str(FlightMode m) {
  return flight_mode_name(m);
}
const char* refusal_str(ArmRefusal r) {
  return to_string(r);
}
}  // namespace

const std::vector<RecordDesc>& schema() {
  static const std::vector<RecordDesc> s = build();
  return s;
}

std::string header_text(const Meta& meta) {
  std::string o = "rovlog " + std::to_string(kFormatVersion) + "\nendian little\n";
  for (const auto& [k, v] : meta) {
    std::string value = v;
    for (char& c : value)
      if (c == '\n' || c == '\r') c = ' ';
    o += "meta " + k + " " + value + "\n";
  }
  put_enum(o, "mode", 3, mode_str);
  put_enum(o, "supervisor", static_cast<int>(SupervisorState::kCount), sup_str);
  put_enum(o, "flight_mode", static_cast<int>(FlightMode::kSurface) + 1, flight_str);
  put_enum(o, "event", static_cast<int>(EventCode::kBatteryCritical) + 1, event_str);  // the last code
  put_enum(o, "arm_refusal", static_cast<int>(ArmRefusal::kCount), refusal_str);
  for (const RecordDesc& r : schema()) {
    o += "record " + std::to_string(static_cast<int>(r.id)) + " " + r.name + " " + std::to_string(r.size()) +
         " " + r.what + "\n";
    for (const FieldDesc& f : r.fields)
      o += "field " + f.name + " " + to_string(f.type) + " " + f.unit + "\n";
  }
  return o + "end\n";
}

}  // namespace firmware::flightlog
