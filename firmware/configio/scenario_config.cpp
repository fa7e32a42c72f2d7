#include "firmware/configio/scenario_config.hpp"

#include <cmath>
#include <filesystem>

#include "firmware/configio/failsafe_config.hpp"
#include "firmware/configio/mag_config.hpp"
#include "firmware/configio/vehicle_config.hpp"

namespace firmware::config {

namespace fs = std::filesystem;

namespace {
control::Vec6 vec6_or(const TomlDoc& d, const std::string& key, const control::Vec6& fallback) {
  return d.has(key) ? control::Vec6(d.vec<6>(key)) : fallback;
}
std::string existing(const TomlDoc& d, const std::string& key, const std::string& path) {
  const std::string r = resolve_path(path, d.file());
  std::error_code ec;
  if (!fs::exists(r, ec)) d.fail(key, "file not found (paths are relative to the working directory or the repo)");
  return r;
}
}  // namespace

Scenario parse_scenario(const TomlDoc& d) {
  d.check_known("", {"scenario", "initial", "setpoint", "setpoints", "environment", "truth", "sensors", "fault",
                     "failsafe", "identify", "excite"});
  d.check_known("scenario", {"name", "duration_s", "vehicle", "controller", "controllers", "rate_hz", "plant_rate_hz",
                             "estimator", "arm_at_s", "seed", "description"});
  Scenario s;
  s.file = d.file();
  s.name = d.string_or("scenario.name", fs::path(d.file()).stem().string());
  s.duration_s = positive_or(d, "scenario.duration_s", 30.0);
  if (s.duration_s > 24 * 3600) d.fail("scenario.duration_s", "must be <= 86400 s");
  s.vehicle_file = existing(d, "scenario.vehicle", d.string_or("scenario.vehicle", "firmware/config/bluerov2_heavy.toml"));
  if (d.has("scenario.controllers")) {
    const std::size_t n = d.array_size("scenario.controllers");
    if (n == 0) d.fail("scenario.controllers", "must list at least one controller file");
    for (std::size_t i = 0; i < n; ++i) {
      const std::string key = "scenario.controllers[" + std::to_string(i) + "]";
      s.controller_files.push_back(existing(d, key, d.string(key)));
    }
  } else if (d.has("scenario.controller")) {
    s.controller_files.push_back(existing(d, "scenario.controller", d.string("scenario.controller")));
  }
  s.rate_hz = positive_or(d, "scenario.rate_hz", 100.0);
  if (s.rate_hz > 1000.0) d.fail("scenario.rate_hz", "must be <= 1000 Hz");
  s.plant_rate_hz = positive_or(d, "scenario.plant_rate_hz", 1000.0);
  if (s.plant_rate_hz < s.rate_hz || s.plant_rate_hz > 100000.0)
    d.fail("scenario.plant_rate_hz", "must be between rate_hz and 100000 Hz");
  s.estimator = d.string_or("scenario.estimator", "truth");
  if (s.estimator != "truth" && s.estimator != "sensors") d.fail("scenario.estimator", "must be \"truth\" or \"sensors\"");
  // A scenario that cannot run is refused: fewer than 10 steps, or arming after the end.
  if (s.duration_s * s.rate_hz < 10.0)
    d.fail("scenario.duration_s", "must last at least 10 loop steps (10 / rate_hz = " + std::to_string(10.0 / s.rate_hz) +
                                      " s)");
  s.arm_at_s = non_negative_or(d, "scenario.arm_at_s", 0.0);
  if (s.arm_at_s >= s.duration_s) d.fail("scenario.arm_at_s", "must be before the end (duration_s)");
  const long long seed = d.integer_or("scenario.seed", 1);
  if (seed < 0) d.fail("scenario.seed", "must be >= 0");
  s.seed = static_cast<uint64_t>(seed);

  d.check_known("initial", {"eta", "nu"});
  s.eta0 = vec6_or(d, "initial.eta", control::Vec6::Zero());
  s.nu0 = vec6_or(d, "initial.nu", control::Vec6::Zero());
  if (std::abs(s.eta0(4)) > 1.4) d.fail("initial.eta", "pitch must be within ±1.4 rad (Euler singularity at ±90°)");

  const std::size_t nsp = d.array_size("setpoint");
  if (nsp > 64) d.fail("setpoint", "at most 64 [[setpoint]] entries");
  double last_t = -1.0;
  for (std::size_t i = 0; i < nsp; ++i) {
    const std::string b = "setpoint[" + std::to_string(i) + "]";
    d.check_known(b, {"t_s", "eta_d", "nu_d"});
    TimedSetpoint ts;
    ts.t_s = non_negative_or(d, b + ".t_s", 0.0);
    if (ts.t_s < last_t) d.fail(b + ".t_s", "set-points must be in time order");
    last_t = ts.t_s;
    ts.sp.eta_d = d.vec<6>(b + ".eta_d");
    if (std::abs(ts.sp.eta_d(4)) > 1.4) d.fail(b + ".eta_d", "pitch must be within ±1.4 rad");
    ts.sp.nu_d = vec6_or(d, b + ".nu_d", control::Vec6::Zero());
    s.setpoints.push_back(ts);
  }

  d.check_known("setpoints", {"trajectory", "margin", "jerk_time_s"});
  s.trajectory = d.boolean_or("setpoints.trajectory", false);
  s.trajectory_margin = positive_or(d, "setpoints.margin", 0.8);
  if (s.trajectory_margin > 1.0) d.fail("setpoints.margin", "must be in (0, 1]: the share of the thrusters' capacity planned for");
  s.trajectory_jerk_time_s = positive_or(d, "setpoints.jerk_time_s", 0.15);
  if (s.trajectory_jerk_time_s < 0.01 || s.trajectory_jerk_time_s > 1.0)
    d.fail("setpoints.jerk_time_s", "must be within [0.01, 1] s");

  d.check_known("environment", {"current_ned_mps", "current_start_s", "current_gm_std_mps", "current_gm_tau_s", "random_current",
                                "random_current_mean_mps", "random_current_variance", "random_current_sample_s",
                                "tau_noise_std", "tau_noise_sample_s", "tau_noise_cutoff_hz"});
  auto& e = s.environment;
  if (d.has("environment.current_ned_mps")) e.current_ned_mps = d.vec<3>("environment.current_ned_mps");
  if (e.current_ned_mps.norm() > 5.0) d.fail("environment.current_ned_mps", "a current over 5 m/s is not physical here");
  e.current_start_s = non_negative_or(d, "environment.current_start_s", 0.0);
  e.current_gm_std_mps = non_negative_or(d, "environment.current_gm_std_mps", 0.0);
  e.current_gm_tau_s = positive_or(d, "environment.current_gm_tau_s", 60.0);
  e.random_current = d.boolean_or("environment.random_current", false);
  if (d.has("environment.random_current_mean_mps"))
    e.random_current_mean_mps = d.vec<3>("environment.random_current_mean_mps");
  e.random_current_variance = non_negative_or(d, "environment.random_current_variance", 0.01);
  e.random_current_sample_s = positive_or(d, "environment.random_current_sample_s", 0.1);
  if (d.has("environment.tau_noise_std")) {
    e.tau_noise_std = d.vec<6>("environment.tau_noise_std");
    if ((e.tau_noise_std.array() < 0).any()) d.fail("environment.tau_noise_std", "must be >= 0");
  }
  e.tau_noise_sample_s = positive_or(d, "environment.tau_noise_sample_s", 0.01);
  e.tau_noise_cutoff_hz = positive_or(d, "environment.tau_noise_cutoff_hz", 1.0);
  e.seed = s.seed * 7919 + 1;

  d.check_known("truth", {"weight_n", "buoyancy_n", "mass_scale", "added_mass_scale", "damping_scale", "inertia_scale",
                          "thruster_time_constant_s", "free_surface_hull_m", "battery_initial_soc", "added_mass",
                          "linear_damping", "quadratic_damping"});
  auto& t = s.truth;
  t.weight_n = non_negative_or(d, "truth.weight_n", 0.0);
  t.buoyancy_n = non_negative_or(d, "truth.buoyancy_n", 0.0);
  t.mass_scale = positive_or(d, "truth.mass_scale", 1.0);
  t.added_mass_scale = non_negative_or(d, "truth.added_mass_scale", 1.0);
  t.damping_scale = non_negative_or(d, "truth.damping_scale", 1.0);
  t.inertia_scale = positive_or(d, "truth.inertia_scale", 1.0);
  t.thruster_time_constant_s = d.number_or("truth.thruster_time_constant_s", -1.0);
  t.free_surface_hull_m = non_negative_or(d, "truth.free_surface_hull_m", 0.0);
  if (t.free_surface_hull_m > 5.0) d.fail("truth.free_surface_hull_m", "must be <= 5 m");
  if (d.has("truth.battery_initial_soc")) {
    t.battery_initial_soc = d.number("truth.battery_initial_soc");
    if (!(t.battery_initial_soc >= 0.0 && t.battery_initial_soc <= 1.0))
      d.fail("truth.battery_initial_soc", "must be in [0, 1]");
  }

  const auto per_dof = [&](const char* key, bool& given, control::Vec6& v) {
    if (!d.has(key)) return;
    v = d.vec<6>(key);
    if ((v.array() < 0).any()) d.fail(key, "must be >= 0 (magnitudes, as the vehicle file's)");
    given = true;
  };
  per_dof("truth.added_mass", t.added_mass_given, t.added_mass);
  per_dof("truth.linear_damping", t.linear_damping_given, t.linear_damping);
  per_dof("truth.quadratic_damping", t.quadratic_damping_given, t.quadratic_damping);

  d.check_known("sensors", {"dvl", "dvl_rate_hz", "dvl_noise_std_mps", "dvl_dropout_probability", "seafloor_depth_m", "dvl_max_tilt_deg",
                            "dvl_lever_arm_m", "dvl_delay_s", "dvl_outlier_probability", "dvl_outlier_mps",
                            "gyro_bias_walk_radps", "accel_bias_walk_mps2",
                            "gyro_noise_std_radps", "gyro_bias_radps", "accel_noise_std_mps2", "depth_noise_std_pa",
                            "magnetometer", "mag_chip", "mag_field_ut", "mag_inclination_deg", "mag_declination_deg",
                            "mag_hard_iron_ut", "mag_soft_iron", "mag_noise_std_ut", "mag_rate_hz", "record_mag"});
  s.dvl = d.boolean_or("sensors.dvl", true);
  s.dvl_noise.rate_hz = positive_or(d, "sensors.dvl_rate_hz", 8.0);
  if (s.dvl_noise.rate_hz > 50) d.fail("sensors.dvl_rate_hz", "must be <= 50 Hz");
  s.dvl_noise.noise_std_mps = non_negative_or(d, "sensors.dvl_noise_std_mps", s.dvl_noise.noise_std_mps);
  s.dvl_noise.dropout_probability = non_negative_or(d, "sensors.dvl_dropout_probability", s.dvl_noise.dropout_probability);
  if (s.dvl_noise.dropout_probability > 1) d.fail("sensors.dvl_dropout_probability", "must be in [0, 1]");
  s.dvl_noise.seafloor_depth_m = positive_or(d, "sensors.seafloor_depth_m", s.dvl_noise.seafloor_depth_m);
  const double tilt_deg = positive_or(d, "sensors.dvl_max_tilt_deg", 30.0);
  if (tilt_deg > 90) d.fail("sensors.dvl_max_tilt_deg", "must be <= 90");
  s.dvl_noise.max_tilt_rad = tilt_deg * 3.14159265358979323846 / 180.0;
  if (d.has("sensors.dvl_lever_arm_m")) {
    const control::Vec3 r = d.vec<3>("sensors.dvl_lever_arm_m");
    if (!(r.cwiseAbs().maxCoeff() <= 2.0)) d.fail("sensors.dvl_lever_arm_m", "each component must be within ±2 m");
    for (int i = 0; i < 3; ++i) s.dvl_noise.lever_arm_m[i] = r(i);
    s.dvl_lever_arm_given = true;
  }
  s.dvl_noise.delay_s = non_negative_or(d, "sensors.dvl_delay_s", s.dvl_noise.delay_s);
  if (s.dvl_noise.delay_s > 0.5) d.fail("sensors.dvl_delay_s", "must be <= 0.5 s");
  s.dvl_noise.outlier_probability = non_negative_or(d, "sensors.dvl_outlier_probability", s.dvl_noise.outlier_probability);
  if (s.dvl_noise.outlier_probability > 1) d.fail("sensors.dvl_outlier_probability", "must be in [0, 1]");
  s.dvl_noise.outlier_mps = non_negative_or(d, "sensors.dvl_outlier_mps", s.dvl_noise.outlier_mps);
  s.imu_noise.gyro_bias_walk_radps = non_negative_or(d, "sensors.gyro_bias_walk_radps", s.imu_noise.gyro_bias_walk_radps);
  s.imu_noise.accel_bias_walk_mps2 = non_negative_or(d, "sensors.accel_bias_walk_mps2", s.imu_noise.accel_bias_walk_mps2);
  s.imu_noise.gyro_noise_std_radps = non_negative_or(d, "sensors.gyro_noise_std_radps", s.imu_noise.gyro_noise_std_radps);
  if (d.has("sensors.gyro_bias_radps")) {
    const control::Vec3 b = d.vec<3>("sensors.gyro_bias_radps");
    for (int i = 0; i < 3; ++i) s.imu_noise.gyro_bias_radps[i] = b(i);
  }
  s.imu_noise.accel_noise_std_mps2 = non_negative_or(d, "sensors.accel_noise_std_mps2", s.imu_noise.accel_noise_std_mps2);
  s.depth_noise.noise_std_pa = non_negative_or(d, "sensors.depth_noise_std_pa", s.depth_noise.noise_std_pa);
  parse_scenario_magnetometer(d, s);

  const std::size_t nf = d.array_size("fault");
  for (std::size_t i = 0; i < nf; ++i) {
    const std::string b = "fault[" + std::to_string(i) + "]";
    d.check_known(b, {"t_s", "kind", "thruster", "active", "value"});
    FaultEvent f;
    f.t_s = non_negative_or(d, b + ".t_s", 0.0);
    const std::string kind = d.string(b + ".kind");
    const FaultKindInfo* info = find_fault_kind(kind);
    if (info == nullptr) d.fail(b + ".kind", "unknown fault kind (docs/failsafes.md lists them)");
    f.kind = info->kind;
    f.active = d.boolean_or(b + ".active", true);
    switch (info->arg) {
      case FaultArg::kNone:
        break;
      case FaultArg::kThruster: {
        const long long th = d.integer(b + ".thruster");
        if (th < 1 || th > 8) d.fail(b + ".thruster", "must be 1…8");
        f.thruster = static_cast<int>(th);
        break;
      }
      case FaultArg::kPositiveScalar:
        f.value = d.numbers(b + ".value");
        if (f.value.size() != 1 || !(f.value[0] > 0)) d.fail(b + ".value", "must be [N] with N > 0");
        break;
      case FaultArg::kVec3:
        f.value = d.numbers(b + ".value");
        if (f.value.size() != 3) d.fail(b + ".value", "must be [x, y, z] (m/s, µT or rad/s by kind)");
        break;
    }
    if (f.t_s >= s.duration_s) d.fail(b + ".t_s", "must be before the end (duration_s)");
    // The same physical bounds as the steady values elsewhere in the scenario.
    if (f.value.size() == 3) {
      const double n = std::sqrt(f.value[0] * f.value[0] + f.value[1] * f.value[1] + f.value[2] * f.value[2]);
      if (f.kind == FaultKind::kCurrentNedMps && n > 5.0)
        d.fail(b + ".value", "a current over 5 m/s is not physical here (as environment.current_ned_mps)");
      if (f.kind == FaultKind::kGyroBiasRadps && n > 40.0)
        d.fail(b + ".value", "must be under 40 rad/s in norm (the IMU's range)");
      if (f.kind == FaultKind::kMagDisturbanceNedUt && n > 500.0)
        d.fail(b + ".value", "must be under 500 µT in norm");
    }
    if (f.kind == FaultKind::kBuoyancyN && f.value.size() == 1 && f.value[0] > 1e5)
      d.fail(b + ".value", "must be at most 1e5 N");
    s.faults.push_back(f);
  }
  parse_failsafe(d, "failsafe", s.failsafe);
  parse_scenario_identify(d, s);
  return s;
}

void parse_scenario_identify(const TomlDoc& d, Scenario& s) {
  const std::size_t n = d.array_size("excite");
  if (!d.has("identify") && n == 0) return;
  d.check_known("identify", {"start_s", "gap_s", "depth_m"});
  if (n == 0) d.fail("excite", "[identify] needs at least one [[excite]] segment");
  if (!s.setpoints.empty()) d.fail("setpoint", "a scenario flies [[setpoint]] or the identification manoeuvre ([identify]), not both");
  if (s.trajectory) d.fail("setpoints.trajectory", "the identification manoeuvre makes its own smooth set-points");
  if (n > IdentPlan::kMax) d.fail("excite", "at most " + std::to_string(IdentPlan::kMax) + " [[excite]] segments");
  IdentPlan& p = s.ident;
  p.start_s = positive_or(d, "identify.start_s", p.start_s);
  p.gap_s = non_negative_or(d, "identify.gap_s", p.gap_s);
  p.depth_m = d.number_or("identify.depth_m", p.depth_m);
  if (!(p.depth_m <= 100.0)) d.fail("identify.depth_m", "must be <= 100 m (< 0: the depth at the start)");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string b = "excite[" + std::to_string(i) + "]";
    d.check_known(b, {"dof", "kind", "amplitude", "hold_s", "ramp_s", "f0_hz", "f1_hz", "duration_s"});
    ExciteSegment& e = p.seg[i];
    const std::string dof = d.string(b + ".dof");
    e.dof = -1;
    for (std::size_t k = 0; k < kDofNames.size(); ++k)
      if (dof == kDofNames[k]) e.dof = static_cast<int>(k);
    if (e.dof < 0) d.fail(b + ".dof", "must be surge, sway, heave, roll, pitch or yaw");
    const std::string kind = d.string(b + ".kind");
    if (kind == "doublet") {
      e.kind = ExciteKind::kDoublet;
    } else if (kind == "chirp") {
      e.kind = ExciteKind::kChirp;
    } else if (kind == "free") {
      e.kind = ExciteKind::kFree;
      // A free decay oscillates on the restoring moment: only roll and pitch have one.
      if (e.dof != 3 && e.dof != 4) d.fail(b + ".dof", "a \"free\" segment is roll or pitch, not " + dof);
    } else {
      d.fail(b + ".kind", "must be \"doublet\" (velocity steps), \"chirp\" or \"free\" (free decay)");
    }
    if (!d.has(b + ".amplitude"))
      d.fail(b + ".amplitude", "required (doublet: speed, m/s or rad/s; chirp: m or rad; free: the tilt, rad)");
    e.amplitude = positive_or(d, b + ".amplitude", 0.0);
    e.hold_s = positive_or(d, b + ".hold_s", e.hold_s);
    e.ramp_s = positive_or(d, b + ".ramp_s", e.ramp_s);
    if (e.kind == ExciteKind::kDoublet && e.ramp_s > e.hold_s) d.fail(b + ".ramp_s", "must be <= hold_s");
    e.f0_hz = positive_or(d, b + ".f0_hz", e.f0_hz);
    e.f1_hz = positive_or(d, b + ".f1_hz", e.f1_hz);
    if (e.f1_hz > 5.0) d.fail(b + ".f1_hz", "must be <= 5 Hz");
    if (e.kind == ExciteKind::kFree)
      e.free_s = positive_or(d, b + ".duration_s", e.free_s);
    else
      e.chirp_s = positive_or(d, b + ".duration_s", e.chirp_s);
    if (e.kind == ExciteKind::kChirp && e.chirp_s * e.f0_hz < 1.0)
      d.fail(b + ".duration_s", "a chirp must last at least one period of f0_hz");
    // Attitude excitation stays clear of the Euler singularity and the envelope's usual limits.
    const double peak = e.kind == ExciteKind::kDoublet ? e.amplitude * e.hold_s : e.amplitude;
    if (e.kind == ExciteKind::kFree && peak > 0.3)
      d.fail(b + ".amplitude", "free-decay tilt " + std::to_string(peak) + " rad: must be <= 0.3 rad");
    if (e.dof >= 3 && e.dof <= 4 && peak > 0.8)
      d.fail(b + ".amplitude", "roll/pitch excursion " + std::to_string(peak) + " rad: must be <= 0.8 rad");
  }
  p.n = n;
  s.identify = true;
  if (p.schedule() > s.duration_s)
    d.fail("scenario.duration_s", "the manoeuvre ends at " + std::to_string(p.end_s()) + " s: must last at least that");
}

void parse_scenario_magnetometer(const TomlDoc& d, Scenario& s) {
  s.magnetometer = d.boolean_or("sensors.magnetometer", false);
  s.mag_chip = d.string_or("sensors.mag_chip", "mmc5983ma");
  if (s.mag_chip != "mmc5983ma" && s.mag_chip != "ak09915")
    d.fail("sensors.mag_chip", "must be \"mmc5983ma\" or \"ak09915\"");
  auto& m = s.mag_field;
  m.strength_ut = number_in_range(d, "sensors.mag_field_ut", m.strength_ut, 10.0, 100.0);
  m.inclination_deg = number_in_range(d, "sensors.mag_inclination_deg", m.inclination_deg, -89.0, 89.0);
  m.declination_deg = number_in_range(d, "sensors.mag_declination_deg", m.declination_deg, -180.0, 180.0);
  if (d.has("sensors.mag_hard_iron_ut")) {
    m.hard_iron_ut = d.vec<3>("sensors.mag_hard_iron_ut");
    if (m.hard_iron_ut.norm() > 500.0) d.fail("sensors.mag_hard_iron_ut", "must be under 500 µT in norm");
  }
  if (d.has("sensors.mag_soft_iron")) {
    m.soft_iron = parse_mat3(d, "sensors.mag_soft_iron");
    check_soft_iron(d, "sensors.mag_soft_iron", m.soft_iron);
  }
  m.noise_std_ut = number_in_range(d, "sensors.mag_noise_std_ut", m.noise_std_ut, 0.0, 10.0);
  m.rate_hz = number_in_range(d, "sensors.mag_rate_hz", m.rate_hz, 1.0, 200.0);
  s.record_mag = d.string_or("sensors.record_mag", "");
}

const FaultKindInfo* find_fault_kind(std::string_view name) noexcept {
  for (const FaultKindInfo& k : kFaultKinds)
    if (name == k.name) return &k;
  return nullptr;
}

const FaultKindInfo& fault_kind_info(FaultKind kind) noexcept {
  for (const FaultKindInfo& k : kFaultKinds)
    if (k.kind == kind) return k;
  return kFaultKinds[0];
}

Scenario load_scenario(const std::string& path) { return parse_scenario(TomlDoc::load(path)); }

control::VehicleParams apply_truth(control::VehicleParams p, const TruthOverrides& t) {
  if (t.added_mass_given) p.added_mass = t.added_mass;
  if (t.linear_damping_given) p.linear_damping = t.linear_damping;
  if (t.quadratic_damping_given) p.quadratic_damping = t.quadratic_damping;
  if (t.weight_n > 0) p.weight_n = t.weight_n;
  if (t.buoyancy_n > 0) p.buoyancy_n = t.buoyancy_n;
  p.mass_kg *= t.mass_scale;
  p.added_mass *= t.added_mass_scale;
  p.linear_damping *= t.damping_scale;
  p.quadratic_damping *= t.damping_scale;
  p.inertia_kgm2 *= t.inertia_scale;
  if (t.thruster_time_constant_s >= 0) p.thruster_time_constant_s = t.thruster_time_constant_s;
  if (t.battery_initial_soc >= 0) p.battery.initial_soc = t.battery_initial_soc;
  return p;
}

}  // namespace firmware::config
