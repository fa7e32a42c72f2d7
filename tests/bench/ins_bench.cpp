// The inertial navigation filter (control/estimation/ins.hpp): one update at the loop rate, and its
// covariance propagation P ← F P Fᵀ from F's five non-identity blocks against the dense fixed-size products
// of the same F in the same run (the ratio is the figure).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>

#include "control/estimation/ins.hpp"
#include "control/model/kinematics.hpp"
#include "tests/bench/sensor_tape.hpp"

namespace {

using namespace control;

InsTransition transition() {
  InsTransition tr;
  tr.dt_s = 0.01;
  const Mat3 r = Eigen::AngleAxisd(0.3, Vec3(0.2, 0.1, 1.0).normalized()).toRotationMatrix();
  tr.vel_att = -r * skew(Vec3(0.1, -0.05, -9.8)) * tr.dt_s;
  tr.vel_accel_bias = -r * tr.dt_s;
  tr.att_att = Eigen::AngleAxisd(0.002, Vec3(0.1, 0.2, 0.97).normalized()).toRotationMatrix().transpose();
  return tr;
}

InsMat start_covariance() {
  InsMat a;
  for (int i = 0; i < kInsStates * kInsStates; ++i) a(i) = 1e-3 * std::sin(0.7 * i);
  return a * a.transpose() + 1e-4 * InsMat::Identity();
}

void BM_InsCovariance_Blocks(benchmark::State& state) {
  const InsTransition tr = transition();
  const InsMat p0 = start_covariance();
  InsMat p = p0;
  for (auto _ : state) {
    propagate_covariance(p, tr);
    p = 0.5 * (p + p0);  // stays bounded; the same extra work as the dense baseline's
    benchmark::DoNotOptimize(p.data());
  }
}
BENCHMARK(BM_InsCovariance_Blocks);

void BM_InsCovariance_DenseBaseline(benchmark::State& state) {
  const InsTransition tr = transition();
  InsMat f = InsMat::Identity();
  const InsMat p0 = start_covariance();
  InsMat p = p0;
  for (auto _ : state) {
    f.block<3, 3>(ins::kPos, ins::kVel) = Mat3::Identity() * tr.dt_s;  // formed each step, as a filter must
    f.block<3, 3>(ins::kVel, ins::kAtt) = tr.vel_att;
    f.block<3, 3>(ins::kVel, ins::kAccelBias) = tr.vel_accel_bias;
    f.block<3, 3>(ins::kAtt, ins::kAtt) = tr.att_att;
    f.block<3, 3>(ins::kAtt, ins::kGyroBias) = -Mat3::Identity() * tr.dt_s;
    p = f * p * f.transpose();
    p = 0.5 * (p + p0);
    benchmark::DoNotOptimize(p.data());
  }
}
BENCHMARK(BM_InsCovariance_DenseBaseline);

/// One filter update at 100 Hz on the benchmarks' sensor tape (IMU, depth and magnetometer every step, the
/// DVL every 12th).
void BM_InsUpdate(benchmark::State& state) {
  const bench::SensorTape tape;
  const InsFilter filter;
  InsState s;
  filter.reset(s, Vec6::Zero());
  const PositionFixMeasurement fix{};
  std::size_t k = 0;
  for (auto _ : state) {
    k = k + 1 == bench::SensorTape::kLength ? 0 : k + 1;
    const VehicleState v = filter.update(tape.imu[k], tape.depth[k], tape.dvl[k], tape.mag[k], fix, 0.01, s);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_InsUpdate);

}  // namespace
