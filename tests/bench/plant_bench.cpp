// The plant's RK4 step (1 kHz in rov-sim), fixed-size against the same integration in dynamic-size Eigen.
#include <benchmark/benchmark.h>

#include "control/vehicle_params.hpp"
#include "host_sim/plant.hpp"
#include "tests/bench/dynamic_baseline.hpp"

namespace {

void BM_PlantRk4Step(benchmark::State& state) {
  host_sim::Plant plant(control::bluerov2_heavy_defaults(), 0.001);
  control::Vec8 u;
  u << 0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.3, -0.1;
  plant.set_commands(u);
  plant.set_current(control::Vec3(0.1, 0.2, 0.0));
  for (auto _ : state) {
    plant.step();
    benchmark::DoNotOptimize(plant.state());
  }
}
BENCHMARK(BM_PlantRk4Step);

void BM_PlantRk4Step_DynamicSize(benchmark::State& state) {
  dyn::allow_heap();
  dyn::Plant plant(control::bluerov2_heavy_defaults(), 0.001);
  Eigen::VectorXd u(8);
  u << 0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.3, -0.1;
  plant.set_commands(u);
  plant.set_current(Eigen::Vector3d(0.1, 0.2, 0.0));
  for (auto _ : state) {
    plant.step();
    benchmark::DoNotOptimize(plant.eta().data());
  }
}
BENCHMARK(BM_PlantRk4Step_DynamicSize);

}  // namespace
