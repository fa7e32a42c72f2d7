// The full control step of the firmware (estimate + LQI + allocation + saturation), a host-in-the-loop
// second, and the LQI/allocation linear algebra written once as a template for fixed-size and dynamic-size
// (MatrixXd) Eigen; each against its dynamic-size baseline (tests/bench/dynamic_baseline.hpp) in the same
// run, so the speed-up of fixed-size matrices is a ratio.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "control/allocation/allocator.hpp"
#include "control/estimation/estimator.hpp"
#include "control/lqr/lqr.hpp"
#include "control/lqr/lqr_design.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "host_sim/plant.hpp"
#include "tests/bench/dynamic_baseline.hpp"
#include "tests/bench/sensor_tape.hpp"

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
  const bench::SensorTape tape;
  ControlInput in;
  in.dt_s = 0.01;
  std::size_t k = 0;
  for (auto _ : state) {
    k = k + 1 == bench::SensorTape::kLength ? 0 : k + 1;
    in.state = est.update(tape.imu[k], tape.depth[k], tape.dvl[k], in.dt_s, es);
    const ControlOutput out = lqi.step(sp, in);
    const AllocationResult a = alloc.allocate(out.tau);
    in.saturated = a.saturated;
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_FullControlStep_EstimateLqiAllocate);

void BM_FullControlStep_EstimateLqiAllocate_DynamicSize(benchmark::State& state) {
  dyn::allow_heap();
  const VehicleParams p = bluerov2_heavy_defaults();
  const dyn::Estimator est;
  dyn::EstimatorState es;
  est.reset(es, Eigen::VectorXd::Zero(6));
  dyn::Lqi lqi(gains(), p);
  const dyn::Allocator alloc(p);
  dyn::Setpoint sp;
  sp.eta_d << 1.0, 2.0, 1.0, 0.0, 0.0, 0.3;
  // The same samples, held in the baseline's own (dynamic) measurement structs.
  const bench::SensorTape fixed;
  std::vector<dyn::ImuMeasurement> imu(bench::SensorTape::kLength);
  std::vector<dyn::DepthMeasurement> depth(bench::SensorTape::kLength);
  std::vector<dyn::DvlMeasurement> dvl(bench::SensorTape::kLength);
  for (std::size_t i = 0; i < imu.size(); ++i) {
    imu[i].fresh = fixed.imu[i].fresh;
    imu[i].gyro_radps = fixed.imu[i].gyro_radps;
    imu[i].accel_mps2 = fixed.imu[i].accel_mps2;
    depth[i].fresh = fixed.depth[i].fresh;
    depth[i].depth_m = fixed.depth[i].depth_m;
    dvl[i].fresh = fixed.dvl[i].fresh;
    dvl[i].velocity_mps = fixed.dvl[i].velocity_mps;
  }
  dyn::ControlInput in;
  in.dt_s = 0.01;
  std::size_t k = 0;
  for (auto _ : state) {
    k = k + 1 == bench::SensorTape::kLength ? 0 : k + 1;
    in.state = est.update(imu[k], depth[k], dvl[k], in.dt_s, es);
    const Eigen::VectorXd tau = lqi.step(sp, in);
    const dyn::AllocationResult a = alloc.allocate(tau);
    in.saturated = a.saturated;
    benchmark::DoNotOptimize(a.u.data());
  }
}
BENCHMARK(BM_FullControlStep_EstimateLqiAllocate_DynamicSize);

/// One simulated second of a host-in-the-loop run: 100 loop steps (LQI + allocation + saturation on the
/// plant's state, as rov-sim's truth-estimator scenarios) and 1000 RK4 plant steps, from the same start each
/// iteration.
void BM_HostInTheLoopSecond(benchmark::State& state) {
  const VehicleParams p = bluerov2_heavy_defaults();
  host_sim::Plant plant(p, 0.001);
  plant.set_current(Vec3(0.1, 0.2, 0.0));
  Lqi lqi(gains(), p);
  const Allocator alloc(p);
  Setpoint sp;
  sp.eta_d << 1.0, 2.0, 1.0, 0.0, 0.0, 0.3;
  const Vec6 eta0 = (Vec6() << 0.0, 0.0, 0.5, 0.0, 0.0, 0.0).finished();
  for (auto _ : state) {
    plant.set_state(eta0, Vec6::Zero());
    lqi.reset();
    ControlInput in;
    in.dt_s = 0.01;
    for (int step = 0; step < 100; ++step) {
      in.state.eta = plant.state().eta;
      in.state.nu = plant.state().nu;
      const ControlOutput out = lqi.step(sp, in);
      const AllocationResult a = alloc.allocate(out.tau);
      in.saturated = a.saturated;
      plant.set_commands(a.u);
      for (int j = 0; j < 10; ++j) plant.step();
    }
    benchmark::DoNotOptimize(plant.state());
  }
}
BENCHMARK(BM_HostInTheLoopSecond)->Unit(benchmark::kMicrosecond);

void BM_HostInTheLoopSecond_DynamicSize(benchmark::State& state) {
  dyn::allow_heap();
  const VehicleParams p = bluerov2_heavy_defaults();
  Eigen::VectorXd current(3);
  current << 0.1, 0.2, 0.0;
  dyn::Lqi lqi(gains(), p);
  const dyn::Allocator alloc(p);
  dyn::Setpoint sp;
  sp.eta_d << 1.0, 2.0, 1.0, 0.0, 0.0, 0.3;
  dyn::Plant plant(p, 0.001);
  plant.set_current(current);
  Eigen::VectorXd eta0 = Eigen::VectorXd::Zero(6);
  eta0(2) = 0.5;
  for (auto _ : state) {
    plant.set_state(eta0, Eigen::VectorXd::Zero(6));
    lqi.reset();
    dyn::ControlInput in;
    in.dt_s = 0.01;
    for (int step = 0; step < 100; ++step) {
      in.state.eta = plant.eta();
      in.state.nu = plant.nu();
      const Eigen::VectorXd tau = lqi.step(sp, in);
      const dyn::AllocationResult a = alloc.allocate(tau);
      in.saturated = a.saturated;
      plant.set_commands(a.u);
      for (int j = 0; j < 10; ++j) plant.step();
    }
    benchmark::DoNotOptimize(plant.eta().data());
  }
}
BENCHMARK(BM_HostInTheLoopSecond_DynamicSize)->Unit(benchmark::kMicrosecond);

/// LQI law + pseudo-inverse allocation + uniform saturation, the same expression for both matrix kinds.
template <typename Mat, typename Vec>
struct LinearCore {
  Mat k;       // 6×18
  Mat a;       // 8×6
  Vec trim;    // 6
  Vec x;       // 18
  Vec tau, u;  // 6, 8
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
