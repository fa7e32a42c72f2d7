#include "control/estimation/ins.hpp"

#include <algorithm>
#include <cmath>

#include "control/model/kinematics.hpp"

namespace control {

namespace {
using RowH = Eigen::Matrix<double, 1, kInsStates>;

/// exp of a rotation vector as a unit quaternion.
Eigen::Quaterniond quat_exp(const Vec3& rv) noexcept {
  const double angle = rv.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * rv.x(), 0.5 * rv.y(), 0.5 * rv.z()).normalized();
  const double k = std::sin(0.5 * angle) / angle;
  return Eigen::Quaterniond(std::cos(0.5 * angle), k * rv.x(), k * rv.y(), k * rv.z());
}

/// Sequential scalar update of the error estimate dx and the covariance (linearised at the prior: y is the
/// innovation against the prior, so the part of it already explained by dx is removed first).
void scalar_update(InsMat& cov, InsVec& dx, const RowH& h, double y, double r) noexcept {
  const InsVec pht = cov * h.transpose();
  const double s = h.dot(pht) + r;
  if (!(s > 0.0)) return;
  const InsVec k = pht / s;
  dx += k * (y - h.dot(dx));
  cov -= k * pht.transpose();
}

/// The gate of one source: returns whether the sample is used. A source rejected for longer than reset_s is
/// used again (counted as a reset) so that a drifted estimate cannot lock out its correction; *forced tells
/// the caller to open the covariance first.
bool gate(InsSourceCounters& c, double nis, double threshold, double reset_s, double t_s,
          bool& forced) noexcept {
  double& reject_start = c.reject_start_s;
  c.last_nis = nis;
  forced = false;
  if (std::isfinite(nis) && nis <= threshold) {
    ++c.accepted;
    reject_start = -1.0;
    c.rejected_for_s = 0.0;
    return true;
  }
  if (reject_start < 0.0) reject_start = t_s;
  c.rejected_for_s = t_s - reject_start;
  if (std::isfinite(nis) && c.rejected_for_s >= reset_s) {
    ++c.resets;
    ++c.accepted;
    reject_start = -1.0;
    c.rejected_for_s = 0.0;
    forced = true;
    return true;
  }
  ++c.rejected;
  return false;
}

void inject(InsState& s, const InsVec& dx, const InsParams& p) noexcept {
  s.p += dx.segment<3>(ins::kPos);
  s.v += dx.segment<3>(ins::kVel);
  s.q = (s.q * quat_exp(dx.segment<3>(ins::kAtt))).normalized();
  s.accel_bias = (s.accel_bias + dx.segment<3>(ins::kAccelBias))
                     .cwiseMax(-p.accel_bias_limit_mps2)
                     .cwiseMin(p.accel_bias_limit_mps2);
  s.gyro_bias = (s.gyro_bias + dx.segment<3>(ins::kGyroBias))
                    .cwiseMax(-p.gyro_bias_limit_radps)
                    .cwiseMin(p.gyro_bias_limit_radps);
}

/// The nominal attitude, velocity and body rate at time t_s (at most the history's length back): the present
/// state with the steps that ended after t_s undone.
struct PastState {
  Eigen::Quaterniond q;
  Vec3 v, rate_radps;
};
PastState state_at(const InsState& s, double t_s) noexcept {
  PastState p{s.q, s.v, s.last_gyro - s.gyro_bias};
  for (int i = 0; i < s.history_count; ++i) {
    const int idx = (s.history_head - 1 - i + InsState::kHistory) % InsState::kHistory;
    const InsSnapshot& e = s.history[static_cast<std::size_t>(idx)];
    if (e.t_s <= t_s + 1e-9) break;
    p.q = p.q * e.dq.conjugate();
    p.v -= e.dv;
    p.rate_radps = e.rate_radps;
  }
  p.q.normalize();
  return p;
}
}  // namespace

// Initial covariance blocks are diagonal; the attitude block is in body axes, so near level its z element is
// yaw.
void InsFilter::reset(InsState& s, const Vec6& eta0) const noexcept {
  s = InsState{};
  s.p = eta0.head<3>();
  s.q = quaternion_from_euler(eta0(3), eta0(4), eta0(5));
  InsVec sd;
  sd << Vec3::Constant(p_.init_position_std_m), Vec3::Constant(p_.init_velocity_std_mps),
      p_.init_tilt_std_rad, p_.init_tilt_std_rad, p_.init_yaw_std_rad,
      Vec3::Constant(p_.init_accel_bias_std_mps2), Vec3::Constant(p_.init_gyro_bias_std_radps);
  s.cov = sd.cwiseAbs2().asDiagonal();
  s.initialised = true;
}

void InsFilter::restart_from(InsState& s, const VehicleState& v) const noexcept {
  const Vec3 ab = s.accel_bias, gb = s.gyro_bias;
  const double t = s.t_s;
  const bool aligned = s.heading_aligned;
  const MagReference ref{s.mag_ref_norm_ut, s.mag_ref_inclination_rad, s.mag_ref_samples};
  const InsSourceCounters dvl = s.dvl, depth = s.depth, heading = s.heading, fix = s.fix;
  reset(s, v.eta);
  s.v = s.q * v.nu.head<3>();
  s.accel_bias = ab;
  s.gyro_bias = gb;
  s.t_s = t;
  s.levelled = true;
  s.heading_aligned = aligned;
  s.mag_ref_norm_ut = ref.norm_ut;
  s.mag_ref_inclination_rad = ref.inclination_rad;
  s.mag_ref_samples = ref.samples;
  s.dvl = dvl;
  s.depth = depth;
  s.heading = heading;
  s.fix = fix;
  set_gyro_bias(s, gb);
}

void InsFilter::set_gyro_bias(InsState& s, const Vec3& bias_radps) const noexcept {
  s.gyro_bias = bias_radps;
  const double v = p_.calibrated_gyro_bias_std_radps * p_.calibrated_gyro_bias_std_radps;
  s.cov.block<3, kInsStates>(ins::kGyroBias, 0).setZero();
  s.cov.block<kInsStates, 3>(0, ins::kGyroBias).setZero();
  s.cov.block<3, 3>(ins::kGyroBias, ins::kGyroBias) = Mat3::Identity() * v;
}

double InsFilter::xy_std_m(const InsState& s) noexcept {
  // Largest eigenvalue of the 2×2 position covariance.
  const double a = s.cov(0, 0), b = s.cov(0, 1), d = s.cov(1, 1);
  const double tr = 0.5 * (a + d), det = a * d - b * b;
  const double lmax = tr + std::sqrt(std::max(tr * tr - det, 0.0));
  return std::sqrt(std::max(lmax, 0.0));
}

void propagate_covariance(InsMat& cov, const InsTransition& f) noexcept {
  // F P by row strips, then (F P) Fᵀ by column strips; each strip is formed from strips not yet changed
  // (position reads velocity, velocity attitude, before those change). 990 multiplications against 6750.
  using Rows = Eigen::Matrix<double, 3, kInsStates>;
  using Cols = Eigen::Matrix<double, kInsStates, 3>;
  const double dt = f.dt_s;
  cov.middleRows<3>(ins::kPos) += dt * cov.middleRows<3>(ins::kVel);
  const Rows att_rows = cov.middleRows<3>(ins::kAtt);
  cov.middleRows<3>(ins::kVel).noalias() +=
      f.vel_att.lazyProduct(att_rows) + f.vel_accel_bias.lazyProduct(cov.middleRows<3>(ins::kAccelBias));
  cov.middleRows<3>(ins::kAtt).noalias() =
      f.att_att.lazyProduct(att_rows) - dt * cov.middleRows<3>(ins::kGyroBias);
  cov.middleCols<3>(ins::kPos) += dt * cov.middleCols<3>(ins::kVel);
  const Cols att_cols = cov.middleCols<3>(ins::kAtt);
  cov.middleCols<3>(ins::kVel).noalias() +=
      att_cols.lazyProduct(f.vel_att.transpose()) +
      cov.middleCols<3>(ins::kAccelBias).lazyProduct(f.vel_accel_bias.transpose());
  cov.middleCols<3>(ins::kAtt).noalias() =
      att_cols.lazyProduct(f.att_att.transpose()) - dt * cov.middleCols<3>(ins::kGyroBias);
}

void InsFilter::propagate(const Vec3& gyro, const Vec3& accel, double dt_s, InsState& s) const noexcept {
  const Vec3 w = gyro - s.gyro_bias;
  const Vec3 f = accel - s.accel_bias;
  const Mat3 r = s.q.toRotationMatrix();
  // The specific force rotated with the attitude at mid-step: with the start's, a pitch rate q would tilt
  // gravity by q·dt/2 every step (2 mm/s² at 0.04 rad/s), a bias no state explains.
  const Vec3 a = (s.q * quat_exp(0.5 * w * dt_s)) * f + Vec3(0.0, 0.0, p_.gravity_mps2);
  const Eigen::Quaterniond dq = quat_exp(w * dt_s);
  s.p += s.v * dt_s + 0.5 * a * dt_s * dt_s;
  s.v += a * dt_s;
  s.q = (s.q * dq).normalized();
  InsSnapshot& h = s.history[static_cast<std::size_t>(s.history_head)];
  h.dq = dq;
  h.dv = a * dt_s;
  h.rate_radps = w;
  h.t_s = s.t_s;
  s.history_head = (s.history_head + 1) % InsState::kHistory;
  s.history_count = std::min(s.history_count + 1, InsState::kHistory);

  InsTransition tr;
  tr.dt_s = dt_s;
  tr.vel_att = -r * skew(f) * dt_s;
  tr.vel_accel_bias = -r * dt_s;
  tr.att_att = dq.toRotationMatrix().transpose();
  propagate_covariance(s.cov, tr);
  const double qv = p_.accel_noise_mps2 * dt_s, qa = p_.gyro_noise_radps * dt_s;
  for (int i = 0; i < 3; ++i) {
    s.cov(ins::kVel + i, ins::kVel + i) += qv * qv;
    s.cov(ins::kAtt + i, ins::kAtt + i) += qa * qa;
    s.cov(ins::kAccelBias + i, ins::kAccelBias + i) +=
        p_.accel_bias_walk_mps2 * p_.accel_bias_walk_mps2 * dt_s;
    s.cov(ins::kGyroBias + i, ins::kGyroBias + i) += p_.gyro_bias_walk_radps * p_.gyro_bias_walk_radps * dt_s;
  }
}

VehicleState InsFilter::update(const ImuMeasurement& imu, const DepthMeasurement& depth,
                               const DvlMeasurement& dvl, const MagMeasurement& mag,
                               const PositionFixMeasurement& fix, double dt_s, InsState& s) const noexcept {
  s.imu_age_s += dt_s;
  s.depth_age_s += dt_s;
  s.dvl_age_s += dt_s;
  s.fix_age_s += dt_s;
  s.mag_age_s += dt_s;
  s.t_s += dt_s;

  if (imu.fresh && imu.gyro_radps.allFinite() && imu.accel_mps2.allFinite()) {
    s.imu_age_s = 0.0;
    s.last_gyro = imu.gyro_radps;
    s.last_accel = imu.accel_mps2;
    if (!s.levelled) {
      // Roll and pitch from gravity (the vehicle is still at start); the start pose's heading stays.
      const Vec3& f = imu.accel_mps2;
      const Vec3 e = euler_from_quaternion(s.q);
      s.q = quaternion_from_euler(std::atan2(-f.y(), -f.z()), std::atan2(f.x(), std::hypot(f.y(), f.z())),
                                  e(2));
      s.levelled = true;
    }
    s.have_imu = true;
  }
  // Between samples (and for a dead IMU until it times out) the last sample stands in; the covariance keeps
  // growing.
  if (s.have_imu && dt_s > 0.0) propagate(s.last_gyro, s.last_accel, dt_s, s);

  InsVec dx = InsVec::Zero();
  bool corrected = false;
  bool forced = false;

  // Depth. At the surface the pressure sensor may be in air, reading the atmosphere however high the vehicle
  // bobs: a sample shallower than surface_depth_m says only "at or above the surface" and is not fused as a
  // depth (fused, its conflict with the vertical motion the IMU and DVL see was explained as tilt, and the
  // attitude diverged).
  if (depth.fresh && std::isfinite(depth.depth_m)) {
    s.depth_age_s = 0.0;
  }
  if (depth.fresh && std::isfinite(depth.depth_m) && depth.depth_m >= p_.surface_depth_m) {
    const double y = depth.depth_m - s.p.z();
    const double r = p_.depth_std_m * p_.depth_std_m;
    const double nis = y * y / (s.cov(ins::kPos + 2, ins::kPos + 2) + r);
    if (gate(s.depth, nis, p_.gate_depth, p_.gate_reset_s, s.t_s, forced)) {
      if (forced) s.cov(ins::kPos + 2, ins::kPos + 2) += y * y;
      RowH h = RowH::Zero();
      h(ins::kPos + 2) = 1.0;
      scalar_update(s.cov, dx, h, y, r);
      corrected = true;
    }
  }

  // DVL at its time of validity.
  if (dvl.fresh && dvl.velocity_mps.allFinite() && s.have_imu) {
    const double sd = std::max(dvl.std_mps, p_.dvl_std_floor_mps);
    const double delay = dvl.delay_s >= 0.0 ? dvl.delay_s : p_.dvl_default_delay_s;
    if (sd <= p_.dvl_std_max_mps && delay <= 0.5) {
      s.dvl_age_s = 0.0;
      const PastState past = state_at(s, s.t_s - delay);
      const Mat3 rt = past.q.toRotationMatrix().transpose();
      const Vec3 vb = rt * past.v;
      const Vec3 y = dvl.velocity_mps - (vb + past.rate_radps.cross(p_.dvl_lever_arm_m));
      Eigen::Matrix<double, 3, kInsStates> h = Eigen::Matrix<double, 3, kInsStates>::Zero();
      h.block<3, 3>(0, ins::kVel) = rt;
      h.block<3, 3>(0, ins::kAtt) = skew(vb);
      h.block<3, 3>(0, ins::kGyroBias) = skew(p_.dvl_lever_arm_m);
      // The sample observes the error state of delay seconds ago; the update is made on today's: H ← H·Φ⁻¹
      // with Φ⁻¹ ≈ I − A·delay. Its largest term is gravity's: a tilt error δθ has since changed the velocity
      // error by about g·δθ·delay (15 mm/s per mrad at 0.15 s), far more than the DVL's noise.
      if (delay > 0.0) {
        const Vec3 f = s.last_accel - s.accel_bias, w = s.last_gyro - s.gyro_bias;
        h.block<3, 3>(0, ins::kAtt) += delay * (skew(f) + skew(vb) * skew(w));
        h.block<3, 3>(0, ins::kAccelBias) += delay * Mat3::Identity();
        h.block<3, 3>(0, ins::kGyroBias) += delay * skew(vb);
      }
      const double r = sd * sd;
      const Mat3 smat = h * s.cov * h.transpose() + Mat3::Identity() * r;
      // S is symmetric positive definite (r > 0) and 3×3: Eigen's closed-form (cofactor) inverse is as exact
      // as a factorisation at this size and a fraction of its compile time.
      const double nis = y.dot(smat.inverse() * y);
      s.dvl_innovation_mps = y;
      if (gate(s.dvl, nis, p_.gate_dvl, p_.gate_reset_s, s.t_s, forced)) {
        if (forced) s.cov.block<3, 3>(ins::kVel, ins::kVel) += Mat3::Identity() * y.squaredNorm();
        for (int i = 0; i < 3; ++i) scalar_update(s.cov, dx, h.row(i), y(i), r);
        corrected = true;
      }
    }
  }

  // Magnetometer heading.
  if (p_.mag.enabled && mag.fresh && mag.field_ut.allFinite() && s.levelled) {
    const Vec3 e = euler_from_quaternion(s.q);
    const MagHeading mh = mag_heading(p_.mag.calibration, p_.mag.declination_rad, mag.field_ut, e(0), e(1));
    s.mag_norm_ut = mh.norm_ut;
    s.mag_inclination_rad = mh.inclination_rad;
    if (mh.norm_ut > 1e-3 && std::cos(e(0)) * std::cos(e(1)) >= std::cos(p_.mag.max_tilt_rad)) {
      MagReference ref{s.mag_ref_norm_ut, s.mag_ref_inclination_rad, s.mag_ref_samples};
      const bool accept = screen_magnetometer(p_.mag, mh, ref);
      s.mag_ref_norm_ut = ref.norm_ut;
      s.mag_ref_inclination_rad = ref.inclination_rad;
      s.mag_ref_samples = ref.samples;
      s.mag_rejected = !accept;
      if (!accept) {
        ++s.mag_rejections;
      } else {
        ++s.mag_accepted;
        s.mag_age_s = 0.0;
        const double y = wrap_angle(mh.heading_rad - e(2));
        s.mag_heading_error_rad = y;
        if (!s.heading_aligned) {
          // First accepted field: its heading outright (the start pose's ψ is a guess), with its own
          // uncertainty.
          s.q = quaternion_from_euler(e(0), e(1), mh.heading_rad);
          s.heading_aligned = true;
          s.cov.row(ins::kAtt + 2).setZero();
          s.cov.col(ins::kAtt + 2).setZero();
          s.cov(ins::kAtt + 2, ins::kAtt + 2) = p_.heading_std_rad * p_.heading_std_rad;
        } else {
          // The innovation is the field's heading (levelled with the estimated roll and pitch) less the
          // estimated yaw; both depend on the attitude error, the first through the tilt compensation (an
          // error in roll or pitch shows as a heading error of about tan(inclination) times it, and would
          // otherwise be averaged as if it were noise). Its gradient in δθ, H = −∂(ψ_mag − ψ)/∂δθ by central
          // differences, is taken on the field the estimate predicts (reference norm, inclination and
          // declination), not on the noisy sample: a gradient computed from the sample is correlated with the
          // sample's noise and biases the update.
          const double ci = std::cos(s.mag_ref_inclination_rad), si = std::sin(s.mag_ref_inclination_rad);
          const Vec3 m_ned = s.mag_ref_norm_ut * Vec3(ci * std::cos(p_.mag.declination_rad),
                                                      ci * std::sin(p_.mag.declination_rad), si);
          const Vec3 m_pred = s.q.conjugate() * m_ned;
          const MagCalibration identity{};
          auto implied = [&](const Vec3& d) {
            const Vec3 ed = euler_from_quaternion(s.q * quat_exp(d));
            return wrap_angle(
                mag_heading(identity, p_.mag.declination_rad, m_pred, ed(0), ed(1)).heading_rad - ed(2));
          };
          constexpr double kStep = 1e-4;
          RowH h = RowH::Zero();
          for (int i = 0; i < 3; ++i) {
            const Vec3 d = Vec3::Unit(i) * kStep;
            h(ins::kAtt + i) = -wrap_angle(implied(d) - implied(-d)) / (2.0 * kStep);
          }
          {
            const double rr = p_.heading_std_rad * p_.heading_std_rad;
            const double nis = y * y / (h * s.cov * h.transpose() + rr);
            if (gate(s.heading, nis, p_.gate_heading, p_.gate_reset_s, s.t_s, forced)) {
              if (forced) s.cov(ins::kAtt + 2, ins::kAtt + 2) += y * y;
              scalar_update(s.cov, dx, h, y, rr);
              corrected = true;
            }
          }
        }
      }
    }
  }

  // Absolute horizontal position.
  if (fix.fresh && fix.xy_m.allFinite() && fix.std_m > 0.0) {
    const Vec2 y = fix.xy_m - s.p.head<2>();
    const double r = fix.std_m * fix.std_m;
    const Eigen::Matrix2d smat = s.cov.block<2, 2>(0, 0) + Eigen::Matrix2d::Identity() * r;
    const double nis = y.dot(smat.inverse() * y);  // 2×2 SPD: closed form, as for the DVL's
    if (gate(s.fix, nis, p_.gate_fix, p_.gate_reset_s, s.t_s, forced)) {
      s.fix_age_s = 0.0;
      if (forced) s.cov.block<2, 2>(0, 0) += Eigen::Matrix2d::Identity() * y.squaredNorm();
      for (int i = 0; i < 2; ++i) {
        RowH h = RowH::Zero();
        h(ins::kPos + i) = 1.0;
        scalar_update(s.cov, dx, h, y(i), r);
      }
      corrected = true;
    }
  }

  if (corrected) {
    inject(s, dx, p_);
    s.cov = 0.5 * (s.cov + s.cov.transpose());
  }

  const Mat3 r = s.q.toRotationMatrix();
  const Vec3 euler = euler_from_quaternion(s.q);
  VehicleState out;
  out.eta << s.p, euler;
  out.nu.head<3>() = r.transpose() * s.v;
  out.nu.tail<3>() = s.last_gyro - s.gyro_bias;
  const double vel_std =
      std::sqrt(std::max(s.cov(ins::kVel, ins::kVel), s.cov(ins::kVel + 1, ins::kVel + 1)));
  const double xy_std = xy_std_m(s);
  out.health.attitude_valid = s.levelled && s.imu_age_s < p_.sensor_timeout_s;
  out.health.depth_valid = s.depth_age_s < p_.sensor_timeout_s;
  out.health.velocity_valid = out.health.attitude_valid && vel_std < p_.velocity_std_limit_mps;
  out.health.xy_valid = out.health.velocity_valid && xy_std < p_.xy_std_limit_m;
  out.health.heading_valid = s.heading_aligned && s.mag_age_s < p_.mag.timeout_s;
  out.health.xy_std_m = static_cast<float>(xy_std);
  return out;
}

}  // namespace control
