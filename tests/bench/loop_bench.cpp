// The full control step of the firmware (estimate + LQI + allocation + saturation), and the same LQI/allocation
// linear algebra written once as a template and instantiated with fixed-size and dynamic-size (MatrixXd) Eigen, so
// the speed-up of fixed-size matrices is a ratio measured in one run.
#include <benchmark/benchmark.h>

#include <cmath>

#include "control/allocation/allocator.hpp"
#include "control/estimation/estimator.hpp"
#include "control/lqr/lqr.hpp"
#include "control/lqr/lqr_design.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/configio/vehicle_config.hpp"

namespace {

using namespace control;

LqrGains gains() {
  const Model m(bluerov2_heavy_defaults());
  LqrWeights w;
  w.q = (Eigen::VectorXd(12) << 10, 10, 20, 20, 20, 10, 1, 1, 1, 1, 1, 1).finished().asDiagonal();
  w.r = Mat6::Identity() * 0.01;
  w.q_integral = Mat6::Identity() * 2.0;
  return pack_gains({design_lqr_point(m, 0.0, 0.0, w)}, Vec6::Constant(2.0));
}

void BM_FullControlStep_EstimateLqiAllocate(benchmark::State& state) {
  const VehicleParams p = bluerov2_heavy_defaults();
  const Estimator est;
  EstimatorState es;
  est.reset(es, Vec6::Zero());
  Lqi lqi(gains(), p);
  const Allocator alloc(p);
  Setpoint sp;
  sp.eta_d << 1.0, 2.0, 1.0, 0.0, 0.0, 0.3;
  ImuMeasurement imu;
  imu.fresh = true;
  DepthMeasurement depth;
  depth.fresh = true;
  DvlMeasurement dvl;
  ControlInput in;
  in.dt_s = 0.01;
  int k = 0;
  for (auto _ : state) {
    ++k;
    const double t = k * 1e-3;
    imu.gyro_radps << 0.01 * std::sin(t), 0.02 * std::cos(t), 0.005;
    imu.accel_mps2 << 0.1 * std::sin(t), 0.05, -9.80665;
    depth.depth_m = 0.5 + 0.1 * std::sin(t);
    dvl.fresh = (k % 12) == 0;  // an 8 Hz DVL at a 100 Hz loop
    dvl.velocity_mps << 0.2, 0.1 * std::sin(t), 0.0;
    in.state = est.update(imu, depth, dvl, in.dt_s, es);
    const ControlOutput out = lqi.step(sp, in);
    const AllocationResult a = alloc.allocate(out.tau);
    in.saturated = a.saturated;
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_FullControlStep_EstimateLqiAllocate);

/// LQI law + pseudo-inverse allocation + uniform saturation, the same expression for both matrix kinds.
template <typename Mat, typename Vec>
struct LinearCore {
  Mat k;      // 6×18
  Mat a;      // 8×6
  Vec trim;   // 6
  Vec x;      // 18
  Vec tau, u; // 6, 8
  LinearCore() {
    const LqrGains g = gains();
    k = g.points[0].k_lqi;
    a = Allocator(bluerov2_heavy_defaults()).matrix();
    trim = Vec6(0, 0, -2.0, 0, 0, 0);
    x = Vec::Zero(18);
  }
  void step(double t) {
    for (int i = 0; i < 18; ++i) x(i) = 0.01 * i + t;  // cheap, so the matrix work dominates
    tau = trim - k * x;
    u = a * tau;
    const double peak = u.cwiseAbs().maxCoeff();
    if (peak > 1.0) u /= peak;
  }
};

void BM_LqiAllocateCore_FixedSize(benchmark::State& state) {
  struct Fixed {
    Mat6x18 k = gains().points[0].k_lqi;
    Mat86 a = Allocator(bluerov2_heavy_defaults()).matrix();
    Vec6 trim = Vec6(0, 0, -2.0, 0, 0, 0);
    Eigen::Matrix<double, 18, 1> x = Eigen::Matrix<double, 18, 1>::Zero();
    Vec6 tau;
    Vec8 u;
    void step(double t) {
      for (int i = 0; i < 18; ++i) x(i) = 0.01 * i + t;  // cheap, so the matrix work dominates
      tau = trim - k * x;
      u = a * tau;
      const double peak = u.cwiseAbs().maxCoeff();
      if (peak > 1.0) u /= peak;
    }
  } c;
  double t = 0;
  for (auto _ : state) {
    c.step(t = t > 1.0 ? 0.0 : t + 1e-3);
    benchmark::DoNotOptimize(c.u);
  }
}
BENCHMARK(BM_LqiAllocateCore_FixedSize);

void BM_LqiAllocateCore_DynamicSize(benchmark::State& state) {
  LinearCore<Eigen::MatrixXd, Eigen::VectorXd> c;
  double t = 0;
  for (auto _ : state) {
    c.step(t = t > 1.0 ? 0.0 : t + 1e-3);
    benchmark::DoNotOptimize(c.u.data());
  }
}
BENCHMARK(BM_LqiAllocateCore_DynamicSize);

}  // namespace
