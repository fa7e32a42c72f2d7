#include "control/thrusters/t200.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>

namespace thrusters {

namespace {
using Table = T200Table;

/// One published row (t200_data.inc), columns in the spreadsheet's order.
struct PublishedRow {
  double pwm_us;
  double rpm;
  double current_a;
  double voltage_v;
  double power_w;
  double force_kgf;
  double efficiency_g_per_w;
};
constexpr PublishedRow kPublished[] = {
#include "control/thrusters/t200_data.inc"
};
static_assert(std::size(kPublished) == static_cast<std::size_t>(Table::kVoltages * Table::kPoints),
              "six sheets of 201 rows");

constexpr const PublishedRow& row(int sheet, int k) {
  return kPublished[static_cast<std::size_t>(sheet * Table::kPoints + k)];
}

/// Every sheet on the 1100…1900 µs grid in 4 µs steps at one voltage, 10…20 V in 2 V steps; reverse thrust
/// negative, forward positive, neutral zero.
constexpr bool published_rows_are_on_the_grid() {
  for (int j = 0; j < Table::kVoltages; ++j) {
    for (int k = 0; k < Table::kPoints; ++k) {
      const PublishedRow& r = row(j, k);
      if (r.pwm_us != Table::kFirstUs + Table::kStepUs * k) return false;
      if (r.voltage_v != 10.0 + 2.0 * j) return false;
      if (r.pwm_us < kT200NeutralUs ? r.force_kgf > 0.0 : (r.pwm_us > kT200NeutralUs && r.force_kgf < 0.0)) {
        return false;
      }
      if (r.pwm_us == kT200NeutralUs && (r.force_kgf != 0.0 || r.current_a != 0.0)) return false;
    }
  }
  return true;
}
static_assert(published_rows_are_on_the_grid());

/// Thrust: the published force, made monotone outward from neutral on each side (the running largest
/// magnitude from 1500 µs out to 1900 and to 1100 µs), so that the inverse is single-valued; the
/// measurement's few dips of 0.01…0.02 kgf (5 rows of 1206) are lifted to the largest magnitude before them.
/// Current: as published.
constexpr Table build() {
  Table t;
  for (int j = 0; j < Table::kVoltages; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    t.voltage_v[jj] = row(j, 0).voltage_v;
    for (int k = 0; k < Table::kPoints; ++k) {
      t.current_a[jj][static_cast<std::size_t>(k)] = row(j, k).current_a;
    }
    constexpr int kMid = (Table::kPoints - 1) / 2;
    double fwd = 0.0;
    double rev = 0.0;
    for (int d = 0; d <= kMid; ++d) {
      const double f = row(j, kMid + d).force_kgf;
      const double r = -row(j, kMid - d).force_kgf;
      fwd = f > fwd ? f : fwd;
      rev = r > rev ? r : rev;
      t.thrust_kgf[jj][static_cast<std::size_t>(kMid + d)] = fwd;
      t.thrust_kgf[jj][static_cast<std::size_t>(kMid - d)] = -rev;
    }
  }
  return t;
}

constexpr Table kTable = build();
constexpr int kNeutralIndex = 100;
static_assert(Table::kFirstUs + Table::kStepUs * kNeutralIndex == kT200NeutralUs);
static_assert(Table::kFirstUs + Table::kStepUs * (Table::kPoints - 1) == kT200MaxUs);

struct VoltageBracket {
  std::size_t lo;
  double w;  ///< weight of column lo + 1
};
VoltageBracket bracket(double supply_v) noexcept {
  double v = std::isfinite(supply_v) ? supply_v : kT200MinV;
  v = std::clamp(v, kT200MinV, kT200MaxV);
  const auto lo =
      std::min<std::size_t>(static_cast<std::size_t>((v - kT200MinV) / 2.0), Table::kVoltages - 2);
  const double w = (v - kTable.voltage_v[lo]) / (kTable.voltage_v[lo + 1] - kTable.voltage_v[lo]);
  return {lo, w};
}

double column_at(const std::array<std::array<double, Table::kPoints>, Table::kVoltages>& c,
                 const VoltageBracket& b, int k) noexcept {
  const auto kk = static_cast<std::size_t>(k);
  return (1.0 - b.w) * c[b.lo][kk] + b.w * c[b.lo + 1][kk];
}

/// Linear interpolation over the pulse width of one voltage-interpolated curve.
double interpolate(const std::array<std::array<double, Table::kPoints>, Table::kVoltages>& c, double pulse_us,
                   double supply_v) noexcept {
  if (!std::isfinite(pulse_us)) return 0.0;
  const double x = (std::clamp(pulse_us, kT200MinUs, kT200MaxUs) - Table::kFirstUs) / Table::kStepUs;
  const int k = std::min(static_cast<int>(x), Table::kPoints - 2);
  const double f = x - k;
  const VoltageBracket b = bracket(supply_v);
  return (1.0 - f) * column_at(c, b, k) + f * column_at(c, b, k + 1);
}
}  // namespace

const char* to_string(ThrusterType t) noexcept {
  return t == ThrusterType::kT200 ? "t200" : "linear";
}

bool parse_thruster_type(const char* s, ThrusterType& out) noexcept {
  if (s == nullptr) return false;
  if (std::strcmp(s, "linear") == 0) {
    out = ThrusterType::kLinear;
    return true;
  }
  if (std::strcmp(s, "t200") == 0) {
    out = ThrusterType::kT200;
    return true;
  }
  return false;
}

const T200Table& t200_table() noexcept {
  return kTable;
}

double t200_reference_thrust_n() noexcept {
  return kTable.thrust_kgf[Table::kVoltages - 1][Table::kPoints - 1] * kKgfN;
}

double t200_thrust_n(double pulse_us, double supply_v) noexcept {
  return interpolate(kTable.thrust_kgf, pulse_us, supply_v) * kKgfN;
}

double t200_current_a(double pulse_us, double supply_v) noexcept {
  return interpolate(kTable.current_a, pulse_us, supply_v);
}

double t200_max_forward_n(double supply_v) noexcept {
  return column_at(kTable.thrust_kgf, bracket(supply_v), Table::kPoints - 1) * kKgfN;
}

double t200_max_reverse_n(double supply_v) noexcept {
  return -column_at(kTable.thrust_kgf, bracket(supply_v), 0) * kKgfN;
}

double t200_pulse_us(double thrust_n, double supply_v) noexcept {
  if (!std::isfinite(thrust_n) || thrust_n == 0.0) return kT200NeutralUs;
  const VoltageBracket b = bracket(supply_v);
  const double target = thrust_n / kKgfN;
  const auto at = [&](int k) { return column_at(kTable.thrust_kgf, b, k); };
  // The curve is monotone on each side of neutral: bisect for the first grid point at or beyond the target,
  // then invert the linear piece before it.
  const int dir = thrust_n > 0.0 ? 1 : -1;
  const int end = dir > 0 ? Table::kPoints - 1 : 0;
  if (dir * at(end) <= dir * target) return dir > 0 ? kT200MaxUs : kT200MinUs;
  int inside = kNeutralIndex;  // |curve| < |target|
  int beyond = end;            // |curve| ≥ |target|
  while (dir * (beyond - inside) > 1) {
    const int mid = (inside + beyond) / 2;
    if (dir * at(mid) >= dir * target) {
      beyond = mid;
    } else {
      inside = mid;
    }
  }
  const double f0 = at(inside);
  const double f1 = at(beyond);
  const double frac = (target - f0) / (f1 - f0);
  const double p0 = Table::kFirstUs + Table::kStepUs * inside;
  return p0 + dir * Table::kStepUs * frac;
}

namespace {
double clamp_command(double u) noexcept {
  return std::isfinite(u) ? std::clamp(u, -1.0, 1.0) : 0.0;
}
}  // namespace

double command_pulse_us(double u, double max_thrust_n, double supply_v) noexcept {
  return t200_pulse_us(clamp_command(u) * max_thrust_n, supply_v);
}

double command_thrust_n(ThrusterType type, double u, double max_thrust_n, double supply_v) noexcept {
  if (type == ThrusterType::kT200)
    return t200_thrust_n(command_pulse_us(u, max_thrust_n, supply_v), supply_v);
  return clamp_command(u) * max_thrust_n;
}

}  // namespace thrusters
