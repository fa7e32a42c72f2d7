// One control step of each PID followed by the allocation (what the loop runs every 10 ms), fixed-size
// against the same math in dynamic-size Eigen (tests/bench/dynamic_baseline.hpp).
#include <benchmark/benchmark.h>

#include "control/allocation/allocator.hpp"
#include "control/pid/pid_linear.hpp"
#include "control/pid/pid_model_based.hpp"
#include "control/vehicle_params.hpp"
#include "tests/bench/dynamic_baseline.hpp"

namespace {

control::ControlInput moving_input() {
  control::ControlInput in;
  in.state.eta << 0.4, -0.2, 1.1, 0.05, -0.03, 0.7;
  in.state.nu << 0.2, -0.05, 0.1, 0.01, 0.02, -0.03;
  in.current_ned_mps = control::Vec3(0.1, -0.05, 0.0);
  in.dt_s = 0.01;
  return in;
}

template <class C>
void step_and_allocate(benchmark::State& state, const C& c) {
  const control::Allocator alloc(control::bluerov2_heavy_defaults());
  control::Setpoint sp;
  sp.eta_d << 1, 1, 2, 0, 0, 0;
  control::ControlInput in = moving_input();
  typename C::State s;
  c.reset(s, in, sp);
  double k = 0.0;
  for (auto _ : state) {
    in.state.eta(0) = 0.4 + 1e-6 * k;  // a state that changes, so nothing is hoisted out of the loop
    k += 1.0;
    const control::ControlOutput out = c.step(in, sp, s);
    const control::AllocationResult a = alloc.allocate(out.tau);
    in.saturated = a.saturated;
    benchmark::DoNotOptimize(a);
  }
}

void BM_PidLinearStepAndAllocate(benchmark::State& state) {
  step_and_allocate(state, control::PidLinear(control::report_pid_linear_params()));
}
BENCHMARK(BM_PidLinearStepAndAllocate);

void BM_PidModelBasedStepAndAllocate(benchmark::State& state) {
  step_and_allocate(state, control::PidModelBased(control::report_pid_model_based_params(),
                                                  control::bluerov2_heavy_defaults()));
}
BENCHMARK(BM_PidModelBasedStepAndAllocate);

/// The same loop over the dynamic-size controller and allocator.
template <class C>
void step_and_allocate_dynamic(benchmark::State& state, const C& c) {
  dyn::allow_heap();
  const dyn::Allocator alloc(control::bluerov2_heavy_defaults());
  dyn::Setpoint sp;
  sp.eta_d << 1, 1, 2, 0, 0, 0;
  const control::ControlInput f = moving_input();
  dyn::ControlInput in;
  in.state.eta = f.state.eta;
  in.state.nu = f.state.nu;
  in.current_ned_mps = f.current_ned_mps;
  in.dt_s = f.dt_s;
  typename C::State s;
  c.reset(s, in, sp);
  double k = 0.0;
  for (auto _ : state) {
    in.state.eta(0) = 0.4 + 1e-6 * k;
    k += 1.0;
    const Eigen::VectorXd tau = c.step(in, sp, s);
    const dyn::AllocationResult a = alloc.allocate(tau);
    in.saturated = a.saturated;
    benchmark::DoNotOptimize(a.u.data());
  }
}

void BM_PidLinearStepAndAllocate_DynamicSize(benchmark::State& state) {
  step_and_allocate_dynamic(state, dyn::PidLinear(control::report_pid_linear_params()));
}
BENCHMARK(BM_PidLinearStepAndAllocate_DynamicSize);

void BM_PidModelBasedStepAndAllocate_DynamicSize(benchmark::State& state) {
  step_and_allocate_dynamic(state, dyn::PidModelBased(control::report_pid_model_based_params(),
                                                      control::bluerov2_heavy_defaults()));
}
BENCHMARK(BM_PidModelBasedStepAndAllocate_DynamicSize);

void BM_PidLinearStepOnly(benchmark::State& state) {
  const control::PidLinear c(control::report_pid_linear_params());
  control::Setpoint sp;
  sp.eta_d << 1, 1, 2, 0, 0, 0;
  control::ControlInput in = moving_input();
  control::PidLinear::State s;
  c.reset(s, in, sp);
  for (auto _ : state) {
    in.state.eta(0) += 1e-9;
    benchmark::DoNotOptimize(c.step(in, sp, s));
  }
}
BENCHMARK(BM_PidLinearStepOnly);

}  // namespace
