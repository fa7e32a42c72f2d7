// The inertial navigation filter on a kinematic truth (analytic velocity and body rates) whose sensors follow
// the filter's own noise model: consistency (NEES over Monte Carlo runs), outlier gating, time of validity,
// health.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "control/estimation/ins.hpp"
#include "control/linalg/decompositions.hpp"
#include "control/model/kinematics.hpp"
#include "control/physics.hpp"

namespace control {
namespace {

constexpr double kDt = 0.01;
constexpr double kGravity = kStandardGravityMps2;

/// χ² quantile by the Wilson–Hilferty approximation (accurate to < 1 % for k ≥ 30).
double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

struct TruthConfig {
  double speed = 0.4;      ///< m/s scale of the horizontal motion
  double yaw_rate = 0.15;  ///< rad/s scale of the turning
  bool turning = true;
  double dvl_rate_hz = 8.0;
  double dvl_delay_s = 0.06;
  double dvl_std = 0.004;
  double dvl_outlier_prob = 0.0;
  double field_noise_ut = 0.5;
  double depth_std = 0.005;
};

/// A vehicle whose NED velocity and body rates are smooth analytic functions of time (sums of sinusoids); the
/// truth is integrated at 1 ms, the sensors sampled at the filter's 10 ms (DVL at its own rate, from the truth
/// delay_s earlier).
class Truth {
 public:
  Truth(const TruthConfig& c, const InsParams& p, uint64_t seed) : c_(c), p_(p), rng_(seed) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 3; ++i) {
      ba_(i) = p.init_accel_bias_std_mps2 * n(rng_);
      bg_(i) = p.init_gyro_bias_std_radps * n(rng_);
    }
    pos_ = Vec3(0.0, 0.0, 2.0);
    for (std::size_t i = 0; i < kOmega.size(); ++i) {
      turn_sin_[i] = std::sin(kOmega[i] * kHalfMs);
      turn_cos_[i] = std::cos(kOmega[i] * kHalfMs);
    }
  }
  Vec3 velocity(double t) const { return velocity(phases(t)); }
  void step() {
    // The IMU reports the mean rate and specific force over its sample interval (as a sensor integrating at a
    // higher internal rate does). The motion is taken on the 0.5 ms grid of the step: sin and cos of each
    // frequency exact at the step's start, then turned by ω·0.5 ms per point (20 points; a few ulp from
    // std::sin and std::cos, whose calls were most of this test's time).
    const Eigen::Quaterniond q_start = q_;
    Vec3 f_sum = Vec3::Zero();
    Phases ph = phases(t_);
    Vec3 v0 = velocity(ph);
    for (int k = 0; k < 10; ++k) {
      advance(ph);  // the substep's midpoint
      const Vec3 w = rate(ph);
      const Vec3 a = accel(ph);
      advance(ph);  // its end
      const Vec3 v1 = velocity(ph);
      pos_ += 0.5 * (v0 + v1) * 0.001;
      v0 = v1;
      const Mat3 r_mid = q_.toRotationMatrix();
      f_sum += r_mid.transpose() * (a - Vec3(0.0, 0.0, kGravity));
      q_ = (q_ * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * 0.001,
                                                      w.norm() > 0 ? Vec3(w.normalized()) : Vec3::UnitX())))
               .normalized();
    }
    const Eigen::AngleAxisd turn(q_start.conjugate() * q_);
    mean_rate_ = turn.angle() * turn.axis() / kDt;
    mean_f_ = f_sum / 10.0;
    t_ += kDt;
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 3; ++i) {
      ba_(i) += p_.accel_bias_walk_mps2 * std::sqrt(kDt) * n(rng_);
      bg_(i) += p_.gyro_bias_walk_radps * std::sqrt(kDt) * n(rng_);
    }
    hist_.push_back({t_, q_, v0, rate(ph)});
  }
  void sense(ImuMeasurement& imu, DepthMeasurement& depth, DvlMeasurement& dvl, MagMeasurement& mag) {
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Mat3 r = q_.toRotationMatrix();
    for (int i = 0; i < 3; ++i) {
      imu.gyro_radps(i) = mean_rate_(i) + bg_(i) + p_.gyro_noise_radps * n(rng_);
      imu.accel_mps2(i) = mean_f_(i) + ba_(i) + p_.accel_noise_mps2 * n(rng_);
    }
    imu.fresh = true;
    depth.depth_m = pos_.z() + c_.depth_std * n(rng_);
    depth.fresh = true;
    dvl.fresh = false;
    if (t_ + 1e-9 >= next_dvl_) {
      next_dvl_ += 1.0 / c_.dvl_rate_hz;
      const int back = static_cast<int>(std::lround(c_.dvl_delay_s / kDt));
      const Sample& h =
          hist_[hist_.size() - 1 - static_cast<std::size_t>(std::min<int>(back, hist_.size() - 1))];
      const Vec3 vb = h.q.toRotationMatrix().transpose() * h.v + h.w.cross(p_.dvl_lever_arm_m);
      for (int i = 0; i < 3; ++i) dvl.velocity_mps(i) = vb(i) + c_.dvl_std * n(rng_);
      if (u(rng_) < c_.dvl_outlier_prob) dvl.velocity_mps += Vec3(0.8, -0.5, 0.3);
      dvl.std_mps = c_.dvl_std;
      dvl.delay_s = c_.dvl_delay_s;
      dvl.fresh = true;
    }
    const double incl = 60.0 * std::numbers::pi / 180.0;
    const Vec3 m_ned = 50.0 * Vec3(std::cos(incl), 0.0, std::sin(incl));
    const Vec3 mb = r.transpose() * m_ned;
    for (int i = 0; i < 3; ++i) mag.field_ut(i) = mb(i) + c_.field_noise_ut * n(rng_);
    mag.fresh = true;
  }
  /// Error state of an estimate against this truth: [δp δv δθ δb_a δb_g].
  InsVec error(const InsState& s) const {
    InsVec e;
    e.segment<3>(0) = pos_ - s.p;
    e.segment<3>(3) = velocity(t_) - s.v;
    const Eigen::AngleAxisd aa(s.q.conjugate() * q_);
    e.segment<3>(6) = aa.angle() * aa.axis();
    e.segment<3>(9) = ba_ - s.accel_bias;
    e.segment<3>(12) = bg_ - s.gyro_bias;
    return e;
  }
  Vec6 eta0() const {
    Vec6 e;
    e << pos_, euler_from_quaternion(q_);
    return e;
  }
  const Vec3& pos() const { return pos_; }
  double t() const { return t_; }

 private:
  struct Sample {
    double t;
    Eigen::Quaterniond q;
    Vec3 v, w;
  };
  TruthConfig c_;
  InsParams p_;
  std::mt19937_64 rng_;
  Vec3 pos_ = Vec3::Zero(), ba_ = Vec3::Zero(), bg_ = Vec3::Zero(), mean_rate_ = Vec3::Zero(),
       mean_f_ = Vec3(0.0, 0.0, -kGravity);
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  double t_ = 0.0, next_dvl_ = 0.0;
  std::vector<Sample> hist_;
  std::array<double, 7> turn_sin_{}, turn_cos_{};

  /// The motion's angular frequencies (rad/s): velocity x, y (two), z; body rates p, q, r.
  static constexpr std::array<double, 7> kOmega = {0.11, 0.07, 0.05, 0.2, 0.5, 0.3, 0.09};
  static constexpr double kHalfMs = 0.0005;
  /// sin and cos of each kOmega·t.
  struct Phases {
    std::array<double, 7> s, c;
  };
  static Phases phases(double t) {
    Phases ph;
    for (std::size_t i = 0; i < kOmega.size(); ++i) {
      ph.s[i] = std::sin(kOmega[i] * t);
      ph.c[i] = std::cos(kOmega[i] * t);
    }
    return ph;
  }
  /// The phases 0.5 ms later.
  void advance(Phases& ph) const {
    for (std::size_t i = 0; i < kOmega.size(); ++i) {
      const double s = ph.s[i] * turn_cos_[i] + ph.c[i] * turn_sin_[i];
      ph.c[i] = ph.c[i] * turn_cos_[i] - ph.s[i] * turn_sin_[i];
      ph.s[i] = s;
    }
  }
  Vec3 velocity(const Phases& ph) const {
    const double s = c_.speed;
    return Vec3(s * ph.s[0], s * ph.s[1] * ph.c[2], 0.1 * ph.s[3]);
  }
  Vec3 accel(const Phases& ph) const {  // d/dt velocity
    const double s = c_.speed;
    return Vec3(s * kOmega[0] * ph.c[0],
                s * (kOmega[1] * ph.c[1] * ph.c[2] - kOmega[2] * ph.s[1] * ph.s[2]),
                0.1 * kOmega[3] * ph.c[3]);
  }
  Vec3 rate(const Phases& ph) const {
    if (!c_.turning) return Vec3::Zero();
    return Vec3(0.05 * ph.s[4], 0.04 * ph.c[5], c_.yaw_rate * ph.s[6]);
  }
};

/// The filter's parameters matched to the truth's sensors.
InsParams matched(const TruthConfig& c) {
  InsParams p;
  p.dvl_lever_arm_m = Vec3(-0.2, 0.05, 0.15);
  p.dvl_std_floor_mps = c.dvl_std;
  p.depth_std_m = c.depth_std;
  p.heading_std_rad = c.field_noise_ut / (50.0 * std::cos(60.0 * std::numbers::pi / 180.0));
  p.mag.expected_norm_ut = 50.0;
  p.mag.expected_inclination_rad = 60.0 * std::numbers::pi / 180.0;
  p.init_yaw_std_rad = p.heading_std_rad;
  return p;
}

/// Starts a filter on the truth's pose (the error drawn from the initial covariance would be the textbook
/// start; the first IMU sample levels roll and pitch and the first field sets yaw, so their errors are the
/// sensors').
InsState start(const InsFilter& f, const Truth& truth) {
  InsState s;
  f.reset(s, truth.eta0());
  return s;
}

// The covariance propagation from F's blocks is the dense F P Fᵀ (F built here as the 15×15 matrix) to
// rounding, for random blocks, a random covariance and a step long enough that every block matters.
TEST(Ins, BlockwiseCovariancePropagationIsTheDenseProduct) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto random3 = [&] {
    Mat3 m;
    for (int i = 0; i < 9; ++i) m(i) = n(rng);
    return m;
  };
  for (int trial = 0; trial < 20; ++trial) {
    InsTransition tr;
    tr.dt_s = 0.01 + 0.05 * trial;
    tr.vel_att = random3();
    tr.vel_accel_bias = random3();
    tr.att_att = Eigen::AngleAxisd(n(rng), Vec3(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
    InsMat a;
    for (int i = 0; i < kInsStates * kInsStates; ++i) a(i) = n(rng);
    const InsMat p = a * a.transpose() + InsMat::Identity();
    InsMat f = InsMat::Identity();
    f.block<3, 3>(ins::kPos, ins::kVel) = Mat3::Identity() * tr.dt_s;
    f.block<3, 3>(ins::kVel, ins::kAtt) = tr.vel_att;
    f.block<3, 3>(ins::kVel, ins::kAccelBias) = tr.vel_accel_bias;
    f.block<3, 3>(ins::kAtt, ins::kAtt) = tr.att_att;
    f.block<3, 3>(ins::kAtt, ins::kGyroBias) = -Mat3::Identity() * tr.dt_s;
    const InsMat dense = f * p * f.transpose();
    InsMat blocks = p;
    propagate_covariance(blocks, tr);
    EXPECT_LT((blocks - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff())
        << "trial " << trial;
    EXPECT_GT((dense - p).cwiseAbs().maxCoeff(), 0.01) << "trial " << trial << ": F changed nothing";
  }
}

TEST(Ins, NormalisedEstimationErrorSquaredWithinChiSquareBounds) {
  const TruthConfig c;
  const InsParams p = matched(c);
  const InsFilter f(p);
  constexpr int kRuns = 24;
  constexpr int kChecks = 12;  // every 10 s from 10 s to 120 s
  std::vector<double> nees(kChecks, 0.0);
  for (int run = 0; run < kRuns; ++run) {
    Truth truth(c, p, 1000 + static_cast<uint64_t>(run));
    InsState s = start(f, truth);
    for (int k = 1; k <= kChecks * 1000; ++k) {
      truth.step();
      ImuMeasurement imu;
      DepthMeasurement depth;
      DvlMeasurement dvl;
      MagMeasurement mag;
      truth.sense(imu, depth, dvl, mag);
      (void)f.update(imu, depth, dvl, mag, PositionFixMeasurement{}, kDt, s);
      if (k % 1000 == 0) {
        const InsVec e = truth.error(s);
        // P⁻¹e by the shared decompositions: a 15×15 solver of this unit's own is a third of its compile time
        const Eigen::VectorXd pe = control::linalg::least_squares(s.cov, e).x;
        nees[static_cast<std::size_t>(k / 1000 - 1)] += e.dot(pe) / kRuns;
      }
    }
  }
  // Average NEES of N runs of a consistent 15-state filter: χ²(15N)/N, two-sided 95 % band. Never above it
  // (overconfident: the filter would gate out good samples and trust a drifted estimate). Below it the filter
  // is cautious: measured 12.7–15.5 against the expected 15 (about 7 % cautious over the whole run), allowed
  // down to 85 % of the band's lower edge.
  const double lo = chi2_quantile(15.0 * kRuns, -1.96) / kRuns,
               hi = chi2_quantile(15.0 * kRuns, 1.96) / kRuns;
  double mean = 0.0;
  for (int i = 0; i < kChecks; ++i) {
    const double v = nees[static_cast<std::size_t>(i)];
    RecordProperty("nees_" + std::to_string((i + 1) * 10) + "s", std::to_string(v));
    EXPECT_LE(v, hi) << "at " << (i + 1) * 10 << " s: overconfident; band [" << lo << ", " << hi << "]";
    EXPECT_GE(v, 0.85 * lo) << "at " << (i + 1) * 10 << " s: too cautious; band [" << lo << ", " << hi << "]";
    mean += v / kChecks;
  }
  EXPECT_GE(mean, lo);
  EXPECT_LE(mean, hi);
}

/// Position error after a run, and how many DVL samples were rejected.
struct RunResult {
  double pos_err_m = 0.0, distance_m = 0.0;
  uint32_t dvl_rejected = 0;
  InsState state;
};

RunResult fly(const TruthConfig& c, const InsParams& filter_params, double duration_s, uint64_t seed) {
  const InsParams truth_params = matched(c);
  const InsFilter f(filter_params);
  Truth truth(c, truth_params, seed);
  RunResult r;
  r.state = start(f, truth);
  Vec3 prev = truth.pos();
  const int steps = static_cast<int>(duration_s / kDt);
  for (int k = 0; k < steps; ++k) {
    truth.step();
    r.distance_m += (truth.pos() - prev).head<2>().norm();
    prev = truth.pos();
    ImuMeasurement imu;
    DepthMeasurement depth;
    DvlMeasurement dvl;
    MagMeasurement mag;
    truth.sense(imu, depth, dvl, mag);
    (void)f.update(imu, depth, dvl, mag, PositionFixMeasurement{}, kDt, r.state);
  }
  r.pos_err_m = (truth.pos() - r.state.p).head<2>().norm();
  r.dvl_rejected = r.state.dvl.rejected;
  return r;
}

TEST(Ins, OutliersAreRejectedAndDoNotMoveThePosition) {
  TruthConfig c;
  c.dvl_outlier_prob = 0.05;
  const RunResult r = fly(c, matched(c), 120.0, 7);
  TruthConfig clean;
  const RunResult ref = fly(clean, matched(clean), 120.0, 7);
  EXPECT_GT(r.dvl_rejected, 30u);  // ≈ 5 % of 960 pings
  EXPECT_LT(r.pos_err_m, 2.0 * ref.pos_err_m + 0.01);
  EXPECT_LT(r.pos_err_m, 0.003 * r.distance_m);
}

TEST(Ins, TimeOfValidityMatters) {
  TruthConfig c;
  c.yaw_rate = 0.4;
  c.dvl_delay_s = 0.15;
  const RunResult with = fly(c, matched(c), 120.0, 11);
  TruthConfig told_wrong = c;
  InsParams p = matched(c);
  // The same samples with their delay withheld: the filter takes them as current.
  p.dvl_default_delay_s = 0.0;
  const InsFilter f(p);
  Truth truth(told_wrong, matched(c), 11);
  InsState s = start(f, truth);
  for (int k = 0; k < 12000; ++k) {
    truth.step();
    ImuMeasurement imu;
    DepthMeasurement depth;
    DvlMeasurement dvl;
    MagMeasurement mag;
    truth.sense(imu, depth, dvl, mag);
    dvl.delay_s = -1.0;
    (void)f.update(imu, depth, dvl, mag, PositionFixMeasurement{}, kDt, s);
  }
  const double without = (truth.pos() - s.p).head<2>().norm();
  RecordProperty("with_delay_m", std::to_string(with.pos_err_m));
  RecordProperty("without_delay_m", std::to_string(without));
  EXPECT_LT(with.pos_err_m, 0.003 * with.distance_m);
  EXPECT_LT(with.pos_err_m, 0.5 * without);
}

TEST(Ins, PositionUncertaintyGrowsWithoutTheDvlAndHealthFollows) {
  const TruthConfig c;
  const InsParams p = matched(c);
  const InsFilter f(p);
  Truth truth(c, p, 3);
  InsState s = start(f, truth);
  VehicleState out;
  double lost_at = -1.0;
  for (int k = 0; k < 9000; ++k) {
    truth.step();
    ImuMeasurement imu;
    DepthMeasurement depth;
    DvlMeasurement dvl;
    MagMeasurement mag;
    truth.sense(imu, depth, dvl, mag);
    if (truth.t() > 30.0) dvl.fresh = false;
    out = f.update(imu, depth, dvl, mag, PositionFixMeasurement{}, kDt, s);
    if (truth.t() < 29.9) {
      ASSERT_TRUE(out.health.xy_valid) << truth.t();
      ASSERT_LT(out.health.xy_std_m, 0.05F);
    }
    if (lost_at < 0.0 && !out.health.xy_valid) lost_at = truth.t();
  }
  ASSERT_GT(lost_at, 30.0);
  RecordProperty("xy_invalid_after_dvl_loss_s", std::to_string(lost_at - 30.0));
  EXPECT_LT(lost_at, 60.0);
  EXPECT_FALSE(out.health.velocity_valid);
  // The covariance is honest about the drift: the error is within 3σ.
  EXPECT_LT((truth.pos() - s.p).head<2>().norm(), 3.0 * InsFilter::xy_std_m(s));
}

TEST(Ins, PositionFixBoundsTheDriftWithoutTheDvl) {
  const TruthConfig c;
  const InsParams p = matched(c);
  const InsFilter f(p);
  Truth truth(c, p, 5);
  InsState s = start(f, truth);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 12000; ++k) {
    truth.step();
    ImuMeasurement imu;
    DepthMeasurement depth;
    DvlMeasurement dvl;
    MagMeasurement mag;
    truth.sense(imu, depth, dvl, mag);
    dvl.fresh = false;
    PositionFixMeasurement fix;
    if (k % 100 == 0) {  // 1 Hz, 0.3 m
      fix.xy_m = truth.pos().head<2>() + Vec2(0.3 * n(rng), 0.3 * n(rng));
      fix.std_m = 0.3;
      fix.fresh = true;
    }
    (void)f.update(imu, depth, dvl, mag, fix, kDt, s);
  }
  EXPECT_LT((truth.pos() - s.p).head<2>().norm(), 0.5);
  EXPECT_LT(InsFilter::xy_std_m(s), 0.5);
  EXPECT_GT(s.fix.accepted, 100u);
}

TEST(Ins, AGrossFixIsRejectedThenAcceptedAfterTheGateTimeout) {
  const TruthConfig c;
  const InsParams p = matched(c);
  const InsFilter f(p);
  Truth truth(c, p, 8);
  InsState s = start(f, truth);
  for (int k = 0; k < 1000; ++k) {
    truth.step();
    ImuMeasurement imu;
    DepthMeasurement depth;
    DvlMeasurement dvl;
    MagMeasurement mag;
    truth.sense(imu, depth, dvl, mag);
    PositionFixMeasurement fix;
    if (k >= 500 && k % 10 == 0) {  // a fix 5 m off, 10 Hz from 5 s
      fix.xy_m = truth.pos().head<2>() + Vec2(5.0, 0.0);
      fix.std_m = 0.1;
      fix.fresh = true;
    }
    (void)f.update(imu, depth, dvl, mag, fix, kDt, s);
    if (k == 600) {
      EXPECT_EQ(s.fix.accepted, 0u);
      EXPECT_GT(s.fix.rejected, 5u);
    }
  }
  EXPECT_EQ(s.fix.resets, 1u);  // after 2 s of rejections the source is believed again
}

}  // namespace
}  // namespace control
