#include "firmware/configio/failsafe_config.hpp"

#include <numbers>

namespace firmware::config {

void parse_failsafe(const TomlDoc& d, const std::string& t, FailsafeConfig& f) {
  d.check_known(t, {"leak",
                    "imu_lost",
                    "depth_lost",
                    "nav_lost",
                    "depth_limit",
                    "crash",
                    "link_lost",
                    "sensor_timeout_s",
                    "stuck_samples",
                    "max_depth_m",
                    "crash_attitude_deg",
                    "crash_time_s",
                    "link_timeout_s",
                    "link_surface_s",
                    "runaway",
                    "controller_fault",
                    "max_rate_dps",
                    "max_speed_mps",
                    "runaway_time_s",
                    "battery_low",
                    "battery_critical",
                    "battery_low_v",
                    "battery_critical_v",
                    "battery_low_mah",
                    "battery_critical_mah",
                    "battery_low_timer_s"});
  auto action = [&](const char* key, FailsafeAction& a) {
    const std::string k = t + "." + key;
    if (!d.has(k)) return;
    const std::string v = d.string(k);
    if (v == "warn")
      a = FailsafeAction::kWarn;
    else if (v == "hold")
      a = FailsafeAction::kHold;
    else if (v == "surface")
      a = FailsafeAction::kSurface;
    else if (v == "disarm")
      a = FailsafeAction::kDisarm;
    else
      d.fail(k, "must be \"warn\", \"hold\", \"surface\" or \"disarm\"");
  };
  action("leak", f.leak);
  action("imu_lost", f.imu_lost);
  action("depth_lost", f.depth_lost);
  action("nav_lost", f.nav_lost);
  action("depth_limit", f.depth_limit);
  action("crash", f.crash);
  action("link_lost", f.link_lost);
  action("runaway", f.runaway);
  action("controller_fault", f.controller_fault);
  action("battery_low", f.battery_low);
  action("battery_critical", f.battery_critical);
  f.sensor_timeout_s = positive_or(d, t + ".sensor_timeout_s", f.sensor_timeout_s);
  const long long stuck = d.integer_or(t + ".stuck_samples", f.stuck_samples);
  if (stuck < 2 || stuck > 100000) d.fail(t + ".stuck_samples", "must be in [2, 100000]");
  f.stuck_samples = static_cast<uint32_t>(stuck);
  f.max_depth_m = positive_or(d, t + ".max_depth_m", f.max_depth_m);
  const double deg =
      positive_or(d, t + ".crash_attitude_deg", f.crash_attitude_rad * 180.0 / std::numbers::pi);
  if (deg > 180) d.fail(t + ".crash_attitude_deg", "must be <= 180");
  f.crash_attitude_rad = deg * std::numbers::pi / 180.0;
  f.crash_time_s = positive_or(d, t + ".crash_time_s", f.crash_time_s);
  f.link_timeout_s = positive_or(d, t + ".link_timeout_s", f.link_timeout_s);
  f.link_surface_s = non_negative_or(d, t + ".link_surface_s", f.link_surface_s);
  const double dps = positive_or(d, t + ".max_rate_dps", f.max_rate_radps * 180.0 / std::numbers::pi);
  if (dps > 3600) d.fail(t + ".max_rate_dps", "must be <= 3600 °/s");
  f.max_rate_radps = dps * std::numbers::pi / 180.0;
  f.max_speed_mps = positive_or(d, t + ".max_speed_mps", f.max_speed_mps);
  if (f.max_speed_mps > 50) d.fail(t + ".max_speed_mps", "must be <= 50 m/s");
  f.runaway_time_s = positive_or(d, t + ".runaway_time_s", f.runaway_time_s);
  // Battery (0 = off, as ArduSub's BATT_LOW_VOLT etc.); the critical level must lie below the low one.
  f.battery_low_v = non_negative_or(d, t + ".battery_low_v", f.battery_low_v);
  f.battery_critical_v = non_negative_or(d, t + ".battery_critical_v", f.battery_critical_v);
  f.battery_low_mah = non_negative_or(d, t + ".battery_low_mah", f.battery_low_mah);
  f.battery_critical_mah = non_negative_or(d, t + ".battery_critical_mah", f.battery_critical_mah);
  f.battery_low_timer_s = non_negative_or(d, t + ".battery_low_timer_s", f.battery_low_timer_s);
  if (f.battery_low_v > 100.0) d.fail(t + ".battery_low_v", "must be <= 100 V");
  if (f.battery_low_v > 0.0 && f.battery_critical_v >= f.battery_low_v)
    d.fail(t + ".battery_critical_v", "must be below battery_low_v (or 0: off)");
  if (f.battery_low_mah > 0.0 && f.battery_critical_mah >= f.battery_low_mah)
    d.fail(t + ".battery_critical_mah", "must be below battery_low_mah (or 0: off)");
}

}  // namespace firmware::config
