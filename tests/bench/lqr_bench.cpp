// One control step of the LQR/LQI path: controller + allocation + priority saturation (gains designed
// before), fixed-size against the same math in dynamic-size Eigen (tests/bench/dynamic_baseline.hpp).
#include <benchmark/benchmark.h>

#include "control/allocation/allocator.hpp"
#include "control/lqr/lqr.hpp"
#include "control/lqr/lqr_design.hpp"
#include "tests/bench/dynamic_baseline.hpp"

namespace {

using namespace control;

LqrGains bench_gains() {
  const Model m(bluerov2_heavy_defaults());
  LqrWeights w;
  w.q = (Eigen::VectorXd(12) << 10, 10, 20, 20, 20, 10, 1, 1, 1, 1, 1, 1).finished().asDiagonal();
  w.r = Mat6::Identity() * 0.01;
  w.q_integral = Mat6::Identity() * 2.0;
  std::vector<LqrPointDesign> d;
  for (double roll : {0.0, 0.785, -0.785, 1.571, -1.571}) d.push_back(design_lqr_point(m, roll, 0.0, w));
  return pack_gains(d, Vec6::Constant(2.0));
}

template <typename Ctl>
void run(benchmark::State& state, bool moving_setpoint) {
  Ctl ctl(bench_gains(), bluerov2_heavy_defaults());
  const Allocator alloc(bluerov2_heavy_defaults());
  Setpoint sp;
  sp.eta_d << 1.0, -1.0, 2.0, 0.0, 0.0, 0.5;
  ControlInput in;
  in.dt_s = 0.01;
  in.state.eta << 0.2, 0.1, 1.5, 0.05, -0.03, 0.4;  // far enough that the allocation saturates sometimes
  in.state.nu << 0.1, 0.0, 0.05, 0.0, 0.01, 0.02;
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    in.state.eta(0) = 0.2 + 3.0 * std::sin(t);  // vary the state so nothing is hoisted out of the loop
    if (moving_setpoint) sp.eta_d(kYaw) = 0.5 + t;
    const ControlOutput out = ctl.step(sp, in);
    const AllocationResult a = alloc.allocate(out.tau);
    in.saturated = a.saturated;
    benchmark::DoNotOptimize(a);
  }
}

template <typename Ctl>
void run_dynamic(benchmark::State& state) {
  dyn::allow_heap();
  Ctl ctl(bench_gains(), bluerov2_heavy_defaults());
  const dyn::Allocator alloc(bluerov2_heavy_defaults());
  dyn::Setpoint sp;
  sp.eta_d << 1.0, -1.0, 2.0, 0.0, 0.0, 0.5;
  dyn::ControlInput in;
  in.dt_s = 0.01;
  in.state.eta << 0.2, 0.1, 1.5, 0.05, -0.03, 0.4;
  in.state.nu << 0.1, 0.0, 0.05, 0.0, 0.01, 0.02;
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    in.state.eta(0) = 0.2 + 3.0 * std::sin(t);
    const Eigen::VectorXd tau = ctl.step(sp, in);
    const dyn::AllocationResult a = alloc.allocate(tau);
    in.saturated = a.saturated;
    benchmark::DoNotOptimize(a.u.data());
  }
}

void BM_LqrStepAllocate_DynamicSize(benchmark::State& s) {
  run_dynamic<dyn::Lqr>(s);
}
void BM_LqiStepAllocate_DynamicSize(benchmark::State& s) {
  run_dynamic<dyn::Lqi>(s);
}

void BM_LqrStepAllocate(benchmark::State& s) {
  run<Lqr>(s, false);
}
void BM_LqiStepAllocate(benchmark::State& s) {
  run<Lqi>(s, false);
}
void BM_LqiStepAllocateMovingSetpoint(benchmark::State& s) {
  run<Lqi>(s, true);
}
void BM_AllocateOnly(benchmark::State& state) {
  const Allocator alloc(bluerov2_heavy_defaults());
  Wrench tau;
  tau << 150, -40, 60, 3, -2, 10;
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    tau(0) = 150.0 * std::sin(t);
    benchmark::DoNotOptimize(alloc.allocate(tau));
  }
}

BENCHMARK(BM_LqrStepAllocate);
BENCHMARK(BM_LqiStepAllocate);
BENCHMARK(BM_LqiStepAllocateMovingSetpoint);
BENCHMARK(BM_AllocateOnly);
BENCHMARK(BM_LqrStepAllocate_DynamicSize);
BENCHMARK(BM_LqiStepAllocate_DynamicSize);

}  // namespace
