// Before any timing: each dynamic-size baseline must compute what its fixed-size counterpart computes (same
// math, only the storage differs), else the ratios in the table compare different work. rov_bench aborts
// with the name of the first baseline that disagrees; bench.smoke in ctest runs this.
#include <cstdio>
#include <cstdlib>

#include "control/allocation/allocator.hpp"
#include "control/estimation/estimator.hpp"
#include "control/lqr/lqr.hpp"
#include "control/lqr/lqr_design.hpp"
#include "control/pid/pid_linear.hpp"
#include "control/pid/pid_model_based.hpp"
#include "host_sim/plant.hpp"
#include "tests/bench/dynamic_baseline.hpp"

namespace {

using namespace control;

constexpr double kTol = 1e-9;  // relative: the two evaluation orders may differ in the last bits

bool close(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && (a - b).norm() <= kTol * (1.0 + b.norm());
}

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "rov_bench: the dynamic-size baseline of %s does not match the fixed-size code\n",
               what);
  std::abort();
}

LqrGains check_gains() {
  const Model m(bluerov2_heavy_defaults());
  LqrWeights w;
  w.q = (Eigen::VectorXd(12) << 10, 10, 20, 20, 20, 10, 1, 1, 1, 1, 1, 1).finished().asDiagonal();
  w.r = Mat6::Identity() * 0.01;
  w.q_integral = Mat6::Identity() * 2.0;
  return pack_gains({design_lqr_point(m, 0.0, 0.0, w), design_lqr_point(m, 0.785, 0.0, w)},
                    Vec6::Constant(2.0));
}

void check_plant() {
  const VehicleParams p = bluerov2_heavy_defaults();
  host_sim::Plant f(p, 0.001);
  dyn::Plant d(p, 0.001);
  Vec8 u;
  u << 0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.3, -0.1;
  f.set_commands(u);
  d.set_commands(Eigen::VectorXd(u));
  f.set_current(Vec3(0.1, 0.2, 0.0));
  d.set_current(Eigen::Vector3d(0.1, 0.2, 0.0));
  for (int k = 0; k < 500; ++k) {
    f.step();
    d.step();
  }
  if (!close(d.eta(), f.state().eta) || !close(d.nu(), f.state().nu)) fail("the plant RK4 step");
}

void check_controllers_and_allocation() {
  const VehicleParams p = bluerov2_heavy_defaults();
  const Allocator fa(p);
  const dyn::Allocator da(p);
  Setpoint sp;
  sp.eta_d << 1.0, -1.0, 2.0, 0.0, 0.0, 0.5;
  dyn::Setpoint dsp;
  dsp.eta_d = sp.eta_d;
  ControlInput in;
  in.dt_s = 0.01;
  in.state.eta << 0.2, 0.1, 1.5, 0.05, -0.03, 0.4;
  in.state.nu << 0.1, 0.0, 0.05, 0.0, 0.01, 0.02;
  in.current_ned_mps = Vec3(0.1, -0.05, 0.0);
  dyn::ControlInput din;
  din.dt_s = in.dt_s;
  din.state.eta = in.state.eta;
  din.state.nu = in.state.nu;
  din.current_ned_mps = in.current_ned_mps;

  Lqr lqr(check_gains(), p);
  Lqi lqi(check_gains(), p);
  dyn::Lqr dlqr(check_gains(), p);
  dyn::Lqi dlqi(check_gains(), p);
  const PidLinear pl(report_pid_linear_params());
  const dyn::PidLinear dpl(report_pid_linear_params());
  const PidModelBased pm(report_pid_model_based_params(), p);
  const dyn::PidModelBased dpm(report_pid_model_based_params(), p);
  PidLinear::State pls;
  dyn::PidLinear::State dpls;
  PidModelBased::State pms;
  dyn::PidModelBased::State dpms;
  pl.reset(pls, in, sp);
  dpl.reset(dpls, din, dsp);
  pm.reset(pms, in, sp);
  dpm.reset(dpms, din, dsp);
  for (int k = 0; k < 200; ++k) {
    in.state.eta(0) = 0.2 + 3.0 * std::sin(k * 0.05);  // through saturation and back
    din.state.eta(0) = in.state.eta(0);
    const Wrench t_lqr = lqr.step(sp, in).tau, t_lqi = lqi.step(sp, in).tau;
    const Wrench t_pl = pl.step(in, sp, pls).tau, t_pm = pm.step(in, sp, pms).tau;
    if (!close(dlqr.step(dsp, din), t_lqr)) fail("Lqr::step");
    if (!close(dlqi.step(dsp, din), t_lqi)) fail("Lqi::step");
    if (!close(dpl.step(din, dsp, dpls), t_pl)) fail("PidLinear::step");
    if (!close(dpm.step(din, dsp, dpms), t_pm)) fail("PidModelBased::step");
    const AllocationResult a = fa.allocate(t_lqi);
    const dyn::AllocationResult b = da.allocate(Eigen::VectorXd(t_lqi));
    if (!close(b.u, a.u) || !close(b.achieved, a.achieved) || a.saturated != b.saturated)
      fail("Allocator::allocate");
    in.saturated = din.saturated = a.saturated;
  }
}

void check_estimator() {
  const Estimator fe;
  const dyn::Estimator de;
  EstimatorState fs;
  dyn::EstimatorState ds;
  fe.reset(fs, Vec6::Zero());
  de.reset(ds, Eigen::VectorXd::Zero(6));
  for (int k = 0; k < 1200; ++k) {
    const double t = k * 1e-3;
    ImuMeasurement imu;
    imu.fresh = true;
    imu.gyro_radps << 0.01 * std::sin(t), 0.02 * std::cos(t), 0.005;
    imu.accel_mps2 << 0.1 * std::sin(t), 0.05, -9.80665;
    DepthMeasurement depth;
    depth.fresh = true;
    depth.depth_m = 0.5 + 0.1 * std::sin(t);
    DvlMeasurement dvl;
    dvl.fresh = (k % 12) == 0;
    dvl.velocity_mps << 0.2, 0.1 * std::sin(t), 0.0;
    dyn::ImuMeasurement dimu;
    dimu.fresh = imu.fresh;
    dimu.gyro_radps = imu.gyro_radps;
    dimu.accel_mps2 = imu.accel_mps2;
    dyn::DepthMeasurement ddepth;
    ddepth.fresh = depth.fresh;
    ddepth.depth_m = depth.depth_m;
    dyn::DvlMeasurement ddvl;
    ddvl.fresh = dvl.fresh;
    ddvl.velocity_mps = dvl.velocity_mps;
    const VehicleState f = fe.update(imu, depth, dvl, 0.01, fs);
    const dyn::VehicleState d = de.update(dimu, ddepth, ddvl, 0.01, ds);
    if (!close(d.eta, f.eta) || !close(d.nu, f.nu) || d.health.xy_valid != f.health.xy_valid ||
        d.health.attitude_valid != f.health.attitude_valid)
      fail("Estimator::update");
  }
}

const bool kChecked = [] {
  dyn::allow_heap();
  check_plant();
  check_controllers_and_allocation();
  check_estimator();
  return true;
}();

}  // namespace
