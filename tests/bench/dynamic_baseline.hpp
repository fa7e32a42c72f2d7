#pragma once
/// Dynamic-size baselines of the loop's math, for the benchmarks only: the same algorithms as control/ and
/// host_sim/ (same operations, same order, same branches), written the way a user of Eigen::MatrixXd /
/// VectorXd writes them: sizes at run time, temporaries returned by value, heap storage behind every vector.
/// The ratio fixed / dynamic in rov_bench is then the price of dynamic sizes and nothing else. The scalar
/// helpers (wrap_angle) and the parameters are shared with the fixed-size code.
///
/// EIGEN_RUNTIME_NO_MALLOC is defined project-wide; it only asserts when someone switched heap use off
/// (Eigen::internal::set_is_malloc_allowed(false), which the firmware loop does around its step) and the
/// assertion is compiled out under NDEBUG. allow_heap() switches it back on so that these baselines also run
/// in debug builds.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "control/allocation/allocator.hpp"
#include "control/estimation/estimator.hpp"
#include "control/lqr/lqr_gains.hpp"
#include "control/model/kinematics.hpp"
#include "control/model/model.hpp"
#include "control/pid/pid_linear.hpp"
#include "control/pid/pid_model_based.hpp"
#include "control/types.hpp"
#include "control/vehicle_params.hpp"

namespace dyn {

using Eigen::MatrixXd;
using Eigen::VectorXd;

inline void allow_heap() {
  Eigen::internal::set_is_malloc_allowed(true);
}

inline VectorXd to_dyn(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return VectorXd(v);
}

/// a × b of two 3-vectors (Eigen's cross() needs a compile-time size of 3).
inline VectorXd cross3(const VectorXd& a, const VectorXd& b) {
  VectorXd c(3);
  c << a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0);
  return c;
}

inline MatrixXd rotation(double sphi, double cphi, double sth, double cth, double spsi, double cpsi) {
  MatrixXd r(3, 3);
  r << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
      spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,   //
      -sth, cth * sphi, cth * cphi;
  return r;
}

inline MatrixXd rotation_zyx(double phi, double theta, double psi) {
  return rotation(std::sin(phi), std::cos(phi), std::sin(theta), std::cos(theta), std::sin(psi),
                  std::cos(psi));
}

/// The plain structs of control/types.hpp and control/estimation/estimator.hpp with dynamic vectors.
struct VehicleState {
  VectorXd eta = VectorXd::Zero(6), nu = VectorXd::Zero(6);
  control::StateHealth health{};
};
struct Setpoint {
  VectorXd eta_d = VectorXd::Zero(6), nu_d = VectorXd::Zero(6), nu_dot_d = VectorXd::Zero(6);
};
struct ControlInput {
  VehicleState state{};
  double dt_s = 0.01;
  bool saturated = false;
  VectorXd current_ned_mps = VectorXd::Zero(3);
};
struct ImuMeasurement {
  VectorXd gyro_radps = VectorXd::Zero(3), accel_mps2 = VectorXd::Zero(3);
  bool fresh = false;
};
struct DepthMeasurement {
  double depth_m = 0.0;
  bool fresh = false;
};
struct DvlMeasurement {
  VectorXd velocity_mps = VectorXd::Zero(3);
  bool fresh = false;
};

// ---- control::Model ----
class Model {
 public:
  explicit Model(const control::VehicleParams& p) : p_(p) {
    const control::Model f(p);  // the same numbers; only the storage differs
    m_rb_ = f.M_rb();
    m_a_ = f.M_a();
    m_ = f.M();
    m_inv_ = f.M_inv();
    t_ = f.T();
    lin_ = p.linear_damping;
    quad_ = p.quadratic_damping;
    rg_ = p.cg_m;
    rb_ = p.cb_m;
  }
  const MatrixXd& M() const { return m_; }
  const MatrixXd& M_rb() const { return m_rb_; }
  const MatrixXd& M_a() const { return m_a_; }
  const MatrixXd& T() const { return t_; }
  const control::VehicleParams& params() const { return p_; }

  static VectorXd coriolis_force(const MatrixXd& ms, const VectorXd& nu) {
    const VectorXd nu1 = nu.head(3), nu2 = nu.tail(3);
    const VectorXd d = ms * nu;
    const VectorXd d1 = d.head(3), d2 = d.tail(3);
    VectorXd out(6);
    out.head(3) = -cross3(d1, nu2);
    out.tail(3) = -cross3(d1, nu1) - cross3(d2, nu2);
    return out;
  }
  VectorXd damping_force(const VectorXd& nu_r) const {
    return (lin_ + quad_.cwiseProduct(nu_r.cwiseAbs())).cwiseProduct(nu_r);
  }
  VectorXd g_trig(double sphi, double cphi, double sth, double cth) const {
    const double W = p_.weight_n, B = p_.buoyancy_n;
    VectorXd out(6);
    out(0) = (W - B) * sth;
    out(1) = -(W - B) * cth * sphi;
    out(2) = -(W - B) * cth * cphi;
    out(3) = -(rg_(1) * W - rb_(1) * B) * cth * cphi + (rg_(2) * W - rb_(2) * B) * cth * sphi;
    out(4) = (rg_(2) * W - rb_(2) * B) * sth + (rg_(0) * W - rb_(0) * B) * cth * cphi;
    out(5) = -(rg_(0) * W - rb_(0) * B) * cth * sphi - (rg_(1) * W - rb_(1) * B) * sth;
    return out;
  }
  VectorXd g(const VectorXd& eta) const {
    return g_trig(std::sin(eta(3)), std::cos(eta(3)), std::sin(eta(4)), std::cos(eta(4)));
  }
  /// control::Model::derivative: (η̇, ν̇).
  void derivative(const VectorXd& eta, const VectorXd& nu, const VectorXd& tau, const VectorXd& current_ned,
                  VectorXd& eta_dot, VectorXd& nu_dot) const {
    const double sphi = std::sin(eta(3)), cphi = std::cos(eta(3));
    const double sth = std::sin(eta(4)), cth = std::cos(eta(4));
    const double spsi = std::sin(eta(5)), cpsi = std::cos(eta(5));
    const MatrixXd r = rotation(sphi, cphi, sth, cth, spsi, cpsi);
    eta_dot = VectorXd(6);
    eta_dot.head(3) = r * nu.head(3);
    double cth_t = cth, sth_t = sth;
    if (std::abs(cth) < std::sin(control::kGimbalMarginRad)) {
      cth_t = std::copysign(std::sin(control::kGimbalMarginRad), cth);
      sth_t = std::copysign(std::cos(control::kGimbalMarginRad), sth);
    }
    const double p = nu(3), q = nu(4), rr = nu(5);
    const double tth = sth_t / cth_t;
    eta_dot(3) = p + (sphi * q + cphi * rr) * tth;
    eta_dot(4) = cphi * q - sphi * rr;
    eta_dot(5) = (sphi * q + cphi * rr) / cth_t;
    VectorXd nu_r = nu;
    nu_r.head(3) -= r.transpose() * current_ned;
    const VectorXd rhs = tau - coriolis_force(m_rb_, nu) - coriolis_force(m_a_, nu_r) - damping_force(nu_r) -
                         g_trig(sphi, cphi, sth, cth);
    nu_dot = m_inv_ * rhs;
  }

 private:
  control::VehicleParams p_;
  MatrixXd m_rb_, m_a_, m_, m_inv_, t_;
  VectorXd lin_, quad_, rg_, rb_;
};

// ---- host_sim::Plant (no free surface: the benchmark's plant has none either) ----
class Plant {
 public:
  Plant(const control::VehicleParams& truth, double dt_s) : model_(truth), dt_s_(dt_s) {
    eta_ = VectorXd::Zero(6);
    nu_ = VectorXd::Zero(6);
    thrust_ = VectorXd::Zero(8);
    thrust_cmd_ = VectorXd::Zero(8);
    sign_ = VectorXd::Ones(8);
    max_n_ = VectorXd::Ones(8);
    current_ = VectorXd::Zero(3);
    tau_d_ = VectorXd::Zero(6);
    nu_dot_ = VectorXd::Zero(6);
    for (int i = 0; i < 8; ++i) {
      const auto& th = truth.thrusters[static_cast<std::size_t>(i)];
      sign_(i) = th.reversed ? -1.0 : 1.0;
      max_n_(i) = th.max_thrust_n;
    }
    const double tc = truth.thruster_time_constant_s;
    lag_alpha_ = tc > 0.0 ? 1.0 - std::exp(-dt_s_ / tc) : 1.0;
  }
  void set_commands(const VectorXd& u) {
    for (int i = 0; i < 8; ++i) {
      const double ui = std::isfinite(u(i)) ? std::clamp(u(i), -1.0, 1.0) : 0.0;
      thrust_cmd_(i) = sign_(i) * ui * max_n_(i);
    }
  }
  void set_current(const VectorXd& c) { current_ = c; }
  void set_state(const VectorXd& eta, const VectorXd& nu) {
    eta_ = eta;
    nu_ = nu;
  }
  void step() {
    thrust_ += lag_alpha_ * (thrust_cmd_ - thrust_);
    const VectorXd tau = model_.T() * thrust_ + tau_d_;
    const auto f = [&](const VectorXd& eta, const VectorXd& nu, VectorXd& eta_dot, VectorXd& nu_dot) {
      model_.derivative(eta, nu, tau, current_, eta_dot, nu_dot);
    };
    const double h = dt_s_;
    VectorXd k1e, k1n, k2e, k2n, k3e, k3n, k4e, k4n;
    f(eta_, nu_, k1e, k1n);
    f(eta_ + 0.5 * h * k1e, nu_ + 0.5 * h * k1n, k2e, k2n);
    f(eta_ + 0.5 * h * k2e, nu_ + 0.5 * h * k2n, k3e, k3n);
    f(eta_ + h * k3e, nu_ + h * k3n, k4e, k4n);
    nu_dot_ = k1n;
    eta_ += (h / 6.0) * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
    nu_ += (h / 6.0) * (k1n + 2.0 * k2n + 2.0 * k3n + k4n);
    eta_(3) = control::wrap_angle(eta_(3));
    eta_(5) = control::wrap_angle(eta_(5));
    t_s_ += h;
  }
  const VectorXd& eta() const { return eta_; }
  const VectorXd& nu() const { return nu_; }

 private:
  Model model_;
  double dt_s_;
  VectorXd eta_, nu_, thrust_, thrust_cmd_, sign_, max_n_, current_, tau_d_, nu_dot_;
  double lag_alpha_ = 1.0, t_s_ = 0.0;
};

// ---- control::Allocator::allocate (healthy mask) ----
struct AllocationResult {
  VectorXd u, achieved;
  bool saturated = false;
  double scale[3] = {1.0, 1.0, 1.0};
};

inline double feasible_scale(const VectorXd& a, const VectorXd& b) {
  if ((a + b).cwiseAbs().maxCoeff() <= 1.0) return 1.0;
  double alpha = 1.0;
  for (int i = 0; i < b.size(); ++i) {
    if (b(i) > 0.0) {
      alpha = std::min(alpha, (1.0 - a(i)) / b(i));
    } else if (b(i) < 0.0) {
      alpha = std::min(alpha, (1.0 + a(i)) / -b(i));
    }
  }
  return std::clamp(alpha, 0.0, 1.0);
}

class Allocator {
 public:
  explicit Allocator(const control::VehicleParams& p) {
    const control::Allocator f(p);
    a_ = f.matrix();
    tk_ = f.entries()[0].tk;
    sign_ = f.sign();
  }
  AllocationResult allocate(const VectorXd& tau) const {
    AllocationResult r;
    if (!tau.allFinite()) {
      r.u = VectorXd::Zero(8);
      r.achieved = VectorXd::Zero(6);
      return r;
    }
    VectorXd u = a_.col(2) * tau(2) + a_.col(3) * tau(3) + a_.col(4) * tau(4);
    const double peak = u.cwiseAbs().maxCoeff();
    if (peak > 1.0) {
      u /= peak;
      r.scale[0] = 1.0 / peak;
      r.scale[1] = r.scale[2] = 0.0;
    } else {
      const VectorXd u_yaw = a_.col(5) * tau(5);
      const double s_yaw = feasible_scale(u, u_yaw);
      u += s_yaw * u_yaw;
      const VectorXd u_xy = a_.col(0) * tau(0) + a_.col(1) * tau(1);
      const double s_xy = feasible_scale(u, u_xy);
      u += s_xy * u_xy;
      r.scale[1] = s_yaw;
      r.scale[2] = s_xy;
    }
    r.saturated = r.scale[0] < 1.0 || r.scale[1] < 1.0 || r.scale[2] < 1.0;
    u = u.cwiseMax(-1.0).cwiseMin(1.0);
    r.achieved = tk_ * u;
    r.u = u.cwiseProduct(sign_);
    return r;
  }

 private:
  MatrixXd a_, tk_;
  VectorXd sign_;
};

// ---- control::Lqr / control::Lqi (one design point, a set-point hold: no feed-forward) ----
class LqrCore {
 public:
  LqrCore(const control::LqrGains& g, const control::VehicleParams& nominal)
      : model_(nominal), has_lqi_(g.has_lqi) {
    for (int i = 0; i < g.count; ++i) {
      k_.push_back(g.points[static_cast<std::size_t>(i)].k);
      k_lqi_.push_back(g.points[static_cast<std::size_t>(i)].k_lqi);
      roll_.push_back(g.points[static_cast<std::size_t>(i)].roll_rad);
      pitch_.push_back(g.points[static_cast<std::size_t>(i)].pitch_rad);
    }
    limit_ = g.integral_limit;
    cached_ = VectorXd::Constant(6, std::numeric_limits<double>::quiet_NaN());
    trim_ = VectorXd::Zero(6);
    xi_ = VectorXd::Zero(6);
  }

 protected:
  bool error_state(const VectorXd& eta_d, const VectorXd& nu_d, const VectorXd& nu_dot_d,
                   const VehicleState& st, VectorXd& dx) {
    const VectorXd &eta = st.eta, &nu = st.nu;
    if (k_.empty() || !st.health.attitude_valid || !eta.allFinite() || !nu.allFinite() ||
        !eta_d.allFinite() || !nu_d.allFinite() || !nu_dot_d.allFinite())
      return false;
    if (!(eta_d == cached_)) {
      cached_ = eta_d;
      trim_ = model_.g(eta_d);
      cos_ = std::cos(eta_d(5));
      sin_ = std::sin(eta_d(5));
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < k_.size(); ++i) {
        const double d =
            std::hypot(control::wrap_angle(eta_d(3) - roll_[i]), control::wrap_angle(eta_d(4) - pitch_[i]));
        if (d < best) {
          best = d;
          active_ = i;
        }
      }
    }
    const VectorXd e = eta - eta_d;
    dx = VectorXd(12);
    dx(0) = cos_ * e(0) + sin_ * e(1);
    dx(1) = -sin_ * e(0) + cos_ * e(1);
    dx(2) = e(2);
    for (int i = 3; i < 6; ++i) dx(i) = control::wrap_angle(e(i));
    dx.tail(6) = nu - nu_d;
    if (!st.health.xy_valid) dx.head(2).setZero();
    if (!st.health.depth_valid) dx(2) = 0.0;
    if (!st.health.velocity_valid) dx.segment(6, 2).setZero();
    return true;
  }
  VectorXd feed_forward(const VectorXd& nu_d, const VectorXd& nu_dot_d) const {
    if (nu_d.isZero(0.0) && nu_dot_d.isZero(0.0)) return VectorXd::Zero(6);
    return model_.M() * nu_dot_d + Model::coriolis_force(model_.M_rb(), nu_d) +
           Model::coriolis_force(model_.M_a(), nu_d) + model_.damping_force(nu_d);
  }
  Model model_;
  bool has_lqi_;
  std::vector<MatrixXd> k_, k_lqi_;
  std::vector<double> roll_, pitch_;
  VectorXd limit_, cached_, trim_, xi_;
  double cos_ = 1.0, sin_ = 0.0;
  std::size_t active_ = 0;
};

class Lqr : public LqrCore {
 public:
  using LqrCore::LqrCore;
  /// Returns τ, or an empty vector when the input is unusable.
  VectorXd step(const Setpoint& sp, const ControlInput& in) {
    const VectorXd &eta_d = sp.eta_d, &nu_d = sp.nu_d, &nu_dot_d = sp.nu_dot_d;
    VectorXd dx;
    if (!error_state(eta_d, nu_d, nu_dot_d, in.state, dx)) return VectorXd();
    return trim_ + feed_forward(nu_d, nu_dot_d) - k_[active_] * dx;
  }
};

class Lqi : public LqrCore {
 public:
  using LqrCore::LqrCore;
  void reset() { xi_.setZero(); }
  VectorXd step(const Setpoint& sp, const ControlInput& in) {
    const VectorXd &eta_d = sp.eta_d, &nu_d = sp.nu_d, &nu_dot_d = sp.nu_dot_d;
    VectorXd dx;
    const double c_old = cos_, s_old = sin_;
    if (!has_lqi_ || !(in.dt_s >= 0.0) || !std::isfinite(in.dt_s) ||
        !error_state(eta_d, nu_d, nu_dot_d, in.state, dx))
      return VectorXd();
    if (c_old != cos_ || s_old != sin_) {
      const double c = cos_ * c_old + sin_ * s_old;
      const double s = sin_ * c_old - cos_ * s_old;
      const double x = xi_(0), y = xi_(1);
      xi_(0) = c * x + s * y;
      xi_(1) = -s * x + c * y;
    }
    if (!in.saturated) {
      xi_ += in.dt_s * dx.head(6);
      xi_ = xi_.cwiseMax(-limit_).cwiseMin(limit_);
    }
    if (!in.state.health.xy_valid) xi_.head(2).setZero();
    if (!in.state.health.depth_valid) xi_(2) = 0.0;
    const MatrixXd& k = k_lqi_[active_];
    return trim_ + feed_forward(nu_d, nu_dot_d) - k.leftCols(12) * dx - k.rightCols(6) * xi_;
  }
};

// ---- control/pid: pid_core, PidLinear, PidModelBased ----
struct BodyErrorMap {
  MatrixXd r = MatrixXd::Identity(3, 3);
  MatrixXd t = MatrixXd::Identity(3, 3);
  bool singular = false;
};

inline BodyErrorMap body_error_map(const VectorXd& eta) {
  BodyErrorMap m;
  const double sphi = std::sin(eta(3)), cphi = std::cos(eta(3));
  const double sth = std::sin(eta(4)), cth = std::cos(eta(4));
  const double spsi = std::sin(eta(5)), cpsi = std::cos(eta(5));
  m.r = rotation(sphi, cphi, sth, cth, spsi, cpsi);
  double cth_t = cth, sth_t = sth;
  constexpr double kPole = std::numbers::pi / 2.0 - control::kGimbalMarginRad;
  if (std::abs(eta(4)) > kPole) {
    m.singular = true;
    const double th = std::copysign(kPole, eta(4));
    cth_t = std::cos(th);
    sth_t = std::sin(th);
  }
  const double tth = sth_t / cth_t;
  m.t << 1.0, sphi * tth, cphi * tth, 0.0, cphi, -sphi, 0.0, sphi / cth_t, cphi / cth_t;
  return m;
}

inline VectorXd to_body(const BodyErrorMap& m, const VectorXd& e) {
  VectorXd e_b(6);
  e_b.head(3) = m.r.transpose() * e.head(3);
  e_b.tail(3) = m.t.transpose() * e.tail(3);
  return e_b;
}

inline VectorXd world_error(const VectorXd& eta_d, const VectorXd& eta) {
  VectorXd e = eta_d - eta;
  for (int i = 3; i < 6; ++i) e(i) = control::wrap_angle(e(i));
  return e;
}

struct PidGains {
  VectorXd kp, ki, kd, limit;
  double cutoff_hz = 0.0;
  bool on_measurement = true;
  explicit PidGains(const control::PidGains& g)
      : kp(g.kp),
        ki(g.ki),
        kd(g.kd),
        limit(g.integrator_limit),
        cutoff_hz(g.derivative_cutoff_hz),
        on_measurement(g.derivative_source == control::DerivativeSource::kMeasurement) {}
};

struct PidCoreState {
  VectorXd integral = VectorXd::Zero(6), derivative = VectorXd::Zero(6), prev_eta = VectorXd::Zero(6),
           prev_e_world = VectorXd::Zero(6);
  BodyErrorMap prev_map{};
  double alpha_dt_s = -1.0, alpha = 1.0;
  bool primed = false;
};

inline VectorXd clamp_integral(const PidGains& g, const VectorXd& integral) {
  VectorXd out(6);
  for (int i = 0; i < 6; ++i) out(i) = g.ki(i) > 0.0 ? std::clamp(integral(i), -g.limit(i), g.limit(i)) : 0.0;
  return out;
}

inline bool input_usable(const ControlInput& in, const Setpoint& sp) {
  return std::isfinite(in.dt_s) && in.dt_s > 0.0 && in.state.eta.allFinite() && in.state.nu.allFinite() &&
         in.current_ned_mps.allFinite() && sp.eta_d.allFinite() && sp.nu_d.allFinite() &&
         sp.nu_dot_d.allFinite();
}

/// pid_core_step: returns τ_PID, e_b through `e_b`.
inline VectorXd pid_core_step(const PidGains& g, const BodyErrorMap& map, const VectorXd& e_world,
                              const VectorXd& eta, const VectorXd& nu_d, double dt_s, bool saturated,
                              PidCoreState& s, VectorXd& e_b) {
  e_b = to_body(map, e_world);
  if (s.primed) {
    VectorXd e_prev(6);
    if (g.on_measurement) {
      e_prev.head(3) = e_world.head(3) + (eta.head(3) - s.prev_eta.head(3));
      for (int i = 3; i < 6; ++i) e_prev(i) = e_world(i) + control::wrap_angle(eta(i) - s.prev_eta(i));
    } else {
      e_prev.head(3) = s.prev_e_world.head(3);
      for (int i = 3; i < 6; ++i)
        e_prev(i) = e_world(i) + control::wrap_angle(s.prev_e_world(i) - e_world(i));
    }
    VectorXd raw = (e_b - to_body(s.prev_map, e_prev)) / dt_s;
    if (g.on_measurement) {
      raw.head(3) += nu_d.head(3);
      raw.tail(3) += map.t.transpose() * (map.t * nu_d.tail(3));
    }
    if (dt_s != s.alpha_dt_s) {
      s.alpha = g.cutoff_hz > 0.0 ? 1.0 - std::exp(-2.0 * std::numbers::pi * g.cutoff_hz * dt_s) : 1.0;
      s.alpha_dt_s = dt_s;
    }
    s.derivative += s.alpha * (raw - s.derivative);
  } else {
    s.derivative.setZero();
    s.primed = true;
  }
  if (!saturated) s.integral = clamp_integral(g, s.integral + g.ki.cwiseProduct(e_b) * dt_s);
  VectorXd tau = g.kp.cwiseProduct(e_b) + s.integral + g.kd.cwiseProduct(s.derivative);
  s.prev_eta = eta;
  s.prev_e_world = e_world;
  s.prev_map = map;
  return tau;
}

class PidLinear {
 public:
  explicit PidLinear(const control::PidLinearParams& p) : g_(p.pid) {}
  struct State {
    PidCoreState core{};
    VectorXd e_b = VectorXd::Zero(6), tau = VectorXd::Zero(6);
  };
  void reset(State& s, const ControlInput& in, const Setpoint& sp) const {
    s = State{};
    if (!input_usable(in, sp)) return;
    const VectorXd &eta = in.state.eta, &eta_d = sp.eta_d;
    const BodyErrorMap map = body_error_map(eta);
    const VectorXd e = world_error(eta_d, eta);
    s.core.integral = VectorXd::Zero(6);
    s.core.derivative.setZero();
    s.core.prev_eta = eta;
    s.core.prev_e_world = e;
    s.core.prev_map = map;
    s.core.primed = false;
    s.e_b = to_body(map, e);
  }
  VectorXd step(const ControlInput& in, const Setpoint& sp, State& s) const {
    if (!input_usable(in, sp)) return VectorXd();
    const VectorXd &eta = in.state.eta, &eta_d = sp.eta_d, &nu_d = sp.nu_d;
    const BodyErrorMap map = body_error_map(eta);
    VectorXd e_b;
    const VectorXd tau =
        pid_core_step(g_, map, world_error(eta_d, eta), eta, nu_d, in.dt_s, in.saturated, s.core, e_b);
    s.e_b = e_b;
    s.tau = tau;
    return tau;
  }

 private:
  PidGains g_;
};

class PidModelBased {
 public:
  PidModelBased(const control::PidModelBasedParams& p, const control::VehicleParams& v)
      : g_(p.pid), lambda_(p.lambda_per_s), model_(v) {
    m_rb_sym_ = 0.5 * (model_.M_rb() + model_.M_rb().transpose());
    m_a_sym_ = 0.5 * (model_.M_a() + model_.M_a().transpose());
  }
  struct State {
    PidCoreState core{};
    VectorXd e_b = VectorXd::Zero(6), tau_model = VectorXd::Zero(6), tau_pid = VectorXd::Zero(6);
  };
  void reset(State& s, const ControlInput& in, const Setpoint& sp) const {
    s = State{};
    if (!input_usable(in, sp)) return;
    const VectorXd &eta = in.state.eta, &eta_d = sp.eta_d;
    const BodyErrorMap map = body_error_map(eta);
    const VectorXd e = world_error(eta_d, eta);
    s.core.prev_eta = eta;
    s.core.prev_e_world = e;
    s.core.prev_map = map;
    s.core.primed = false;
    s.e_b = to_body(map, e);
  }
  VectorXd model_force(const ControlInput& in, const Setpoint& sp, const BodyErrorMap& map,
                       const VectorXd& e_b) const {
    const VectorXd &nu = in.state.nu, &nu_d = sp.nu_d, &nu_dot_d = sp.nu_dot_d, &eta = in.state.eta,
                   &current = in.current_ned_mps;
    const VectorXd nu_ref = nu_d + lambda_.cwiseProduct(e_b);
    const VectorXd nu_ref_dot = nu_dot_d + lambda_.cwiseProduct(nu_d - nu);
    VectorXd nu_ref_rel = nu_ref;
    nu_ref_rel.head(3) -= map.r.transpose() * current;
    return model_.M() * nu_ref_dot + Model::coriolis_force(m_rb_sym_, nu) +
           Model::coriolis_force(m_a_sym_, nu_ref_rel) + model_.damping_force(nu_ref_rel) + model_.g(eta);
  }
  VectorXd step(const ControlInput& in, const Setpoint& sp, State& s) const {
    if (!input_usable(in, sp)) return VectorXd();
    const VectorXd &eta = in.state.eta, &eta_d = sp.eta_d, &nu_d = sp.nu_d;
    const BodyErrorMap map = body_error_map(eta);
    VectorXd e_b;
    const VectorXd tau_pid =
        pid_core_step(g_, map, world_error(eta_d, eta), eta, nu_d, in.dt_s, in.saturated, s.core, e_b);
    s.e_b = e_b;
    s.tau_pid = tau_pid;
    s.tau_model = model_force(in, sp, map, e_b);
    return s.tau_model + s.tau_pid;
  }

 private:
  PidGains g_;
  VectorXd lambda_;
  Model model_;
  MatrixXd m_rb_sym_, m_a_sym_;
};

// ---- control::Estimator::update (IMU, depth, DVL; no magnetometer) ----
struct EstimatorState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // Eigen has no dynamic-size quaternion
  VectorXd gyro_bias = VectorXd::Zero(3), velocity_body = VectorXd::Zero(3), xy_m = VectorXd::Zero(2),
           rates = VectorXd::Zero(3), accel_body = VectorXd::Zero(3);
  double z_m = 0.0, z_rate = 0.0, imu_age = 1e9, depth_age = 1e9, dvl_age = 1e9, dvl_dt = 0.0;
};

inline VectorXd euler_from_rotation(const MatrixXd& r) {
  VectorXd e(3);
  e << std::atan2(r(2, 1), r(2, 2)), -std::asin(std::clamp(r(2, 0), -1.0, 1.0)), std::atan2(r(1, 0), r(0, 0));
  return e;
}

class Estimator {
 public:
  explicit Estimator(const control::EstimatorParams& p = {}) : p_(p) {}
  void reset(EstimatorState& s, const VectorXd& eta0) const {
    s = EstimatorState{};
    s.q = control::quaternion_from_euler(eta0(3), eta0(4), eta0(5));
    s.xy_m = eta0.head(2);
    s.z_m = eta0(2);
  }
  VehicleState update(const ImuMeasurement& imu_in, const DepthMeasurement& depth,
                      const DvlMeasurement& dvl_in, double dt_s, EstimatorState& s) const {
    const VectorXd &gyro = imu_in.gyro_radps, &accel = imu_in.accel_mps2, &dvl_v = dvl_in.velocity_mps;
    s.imu_age += dt_s;
    s.depth_age += dt_s;
    s.dvl_age += dt_s;
    s.dvl_dt += dt_s;
    if (dvl_in.fresh && dvl_v.allFinite()) {
      if (s.dvl_age < p_.sensor_timeout_s && s.dvl_dt > 1e-3) {
        const VectorXd a = (dvl_v - s.velocity_body) / s.dvl_dt;
        const double k = s.dvl_dt / (p_.accel_comp_tau_s + s.dvl_dt);
        s.accel_body += k * (a - s.accel_body);
      } else {
        s.accel_body.setZero();
      }
      s.dvl_dt = 0.0;
    }
    if (imu_in.fresh && gyro.allFinite() && accel.allFinite()) {
      s.imu_age = 0.0;
      VectorXd omega = gyro - s.gyro_bias;
      VectorXd f_grav = accel;
      if (s.dvl_age < p_.sensor_timeout_s) f_grav -= s.accel_body + cross3(omega, s.velocity_body);
      const double f = f_grav.norm();
      if (f > 1e-6 && std::abs(f - p_.gravity_mps2) < p_.accel_gate * p_.gravity_mps2) {
        const VectorXd down_meas = -f_grav / f;
        const Eigen::Quaterniond& q = s.q;
        VectorXd down_est(3);
        down_est << 2.0 * (q.x() * q.z() - q.w() * q.y()), 2.0 * (q.y() * q.z() + q.w() * q.x()),
            1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y());
        const VectorXd e = cross3(down_meas, down_est);
        omega += p_.kp_attitude * e;
        s.gyro_bias -= p_.ki_bias * e * dt_s;
      }
      const double rate = omega.norm();
      const double half_angle = 0.5 * rate * dt_s;
      if (half_angle > 0.5e-12) {
        const VectorXd v = omega * (std::sin(half_angle) / rate);
        s.q = (s.q * Eigen::Quaterniond(std::cos(half_angle), v(0), v(1), v(2))).normalized();
      }
      s.rates = gyro - s.gyro_bias;
    }
    const MatrixXd r = s.q.toRotationMatrix();
    const VectorXd euler = euler_from_rotation(r);
    s.z_m += s.z_rate * dt_s;
    if (depth.fresh && std::isfinite(depth.depth_m)) {
      s.depth_age = 0.0;
      const double resid = depth.depth_m - s.z_m;
      s.z_m += p_.depth_alpha * resid;
      if (dt_s > 0) s.z_rate += p_.depth_beta * resid / dt_s;
    }
    if (dvl_in.fresh && dvl_v.allFinite()) {
      s.dvl_age = 0.0;
      s.velocity_body = dvl_v;
    }
    const bool dvl_ok = s.dvl_age < p_.sensor_timeout_s;
    if (dvl_ok) {
      const VectorXd v_ned = r * s.velocity_body;
      s.xy_m += v_ned.head(2) * dt_s;
    }
    VehicleState out;
    out.eta << s.xy_m(0), s.xy_m(1), s.z_m, euler(0), euler(1), euler(2);
    if (dvl_ok) {
      out.nu.head(3) = s.velocity_body;
    } else {
      VectorXd vz(3);
      vz << 0.0, 0.0, s.z_rate;
      out.nu.head(3) = r.transpose() * vz;
    }
    out.nu.tail(3) = s.rates;
    out.health.attitude_valid = s.imu_age < p_.sensor_timeout_s;
    out.health.depth_valid = s.depth_age < p_.sensor_timeout_s;
    out.health.velocity_valid = dvl_ok;
    out.health.xy_valid = dvl_ok;
    return out;
  }

 private:
  control::EstimatorParams p_;
};

}  // namespace dyn
