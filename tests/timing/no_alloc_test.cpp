// Proof of no allocation after start, for every controller and estimator mode: the firmware loop and the host
// world run ≥ 10 000 steps with the test binary's operator new/malloc counter on.
#include <gtest/gtest.h>

#include <memory>

#include "control/allocation/allocator.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/loop/loop.hpp"
#include "firmware/loop/scheduler.hpp"
#include "host_sim/sim_devices.hpp"
#include "platform/linux/linux_clock.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::src;

/// Wraps the simulated IMU and records whether Eigen's heap was switched off while the loop read it.
class ProbeImu final : public hal::Imu {
 public:
  explicit ProbeImu(hal::Imu& inner) : inner_(inner) {}
  hal::Status read(hal::ImuSample& out) noexcept override {
    ++reads_;
    if (Eigen::internal::is_malloc_allowed()) ++eigen_malloc_allowed_;
    return inner_.read(out);
  }
  hal::Imu& inner_;
  int reads_ = 0, eigen_malloc_allowed_ = 0;
};

struct RunResult {
  uint64_t allocations = 0;
  int imu_reads = 0, eigen_allowed = 0;
  uint64_t steps = 0;
};

RunResult run_steps(const std::string& controller, EstimatorMode mode, int steps, bool toggle_modes) {
  const std::string vf = src("firmware/config/bluerov2_heavy.toml");
  const auto vehicle = config::load_vehicle(vf);
  host_sim::EnvironmentParams env;
  env.current_ned_mps = control::Vec3(0.2, 0.1, 0.0);
  env.tau_noise_std = control::Vec6::Constant(0.5);
  env.current_gm_std_mps = 0.02;
  host_sim::World world(vehicle, env, 0.001);
  host_sim::SimImu imu(world, {}, 1);
  ProbeImu probe(imu);
  host_sim::SimDepth depth(world, {}, 2);
  host_sim::SimDvl dvl(world, {}, 3);
  host_sim::SimNavigation nav(world);
  host_sim::SimThrusters thr(world);
  host_sim::SimLeak leak(world);
  LoopDevices dev{&thr, &nav, &probe, &depth, &dvl, &leak};
  LoopConfig cfg;
  cfg.estimator = mode;
  TimelineSetpoints sp;
  control::Setpoint s1;
  s1.eta_d << 1, 2, 1, 0, 0, 0.5;
  (void)sp.add(0.0, s1);
  control::Setpoint s2;
  s2.eta_d << -1, 0, 2, 0.2, 0, -0.5;
  (void)sp.add(40.0, s2);
  const control::Allocator alloc(vehicle);
  auto ctl = make_controller(src("firmware/config/" + controller), vehicle, vf, kDesignAtStartAllowed);
  host_sim::SimClock clock(world, false);
  platform::linux_os::LinuxClock stopwatch;
  Scheduler sched(clock, stopwatch, 10'000'000);
  auto loop = std::make_unique<Loop>(cfg, dev, std::move(ctl.slot), alloc, sp, stopwatch);
  loop->request_arm();
  sched.start();
  alloc::reset();
  LogRecord r;
  {
    alloc::CountingScope counting;  // everything below: loop, world, scheduler, log drain
    for (int k = 0; k < steps; ++k) {
      const int64_t t = sched.wait_next();
      if (toggle_modes && k % 2000 == 1000) loop->request_disarm();
      if (toggle_modes && k % 2000 == 1500) loop->request_arm();
      sched.begin_step();
      loop->step(t, sched.consecutive_misses());
      sched.end_step();
      while (loop->log().pop(r)) {
      }
    }
  }
  RunResult out;
  out.allocations = alloc::count();
  out.imu_reads = probe.reads_;
  out.eigen_allowed = probe.eigen_malloc_allowed_;
  out.steps = sched.steps();
  loop->shutdown();
  return out;
}

class NoAlloc : public ::testing::TestWithParam<std::tuple<const char*, EstimatorMode>> {};

TEST_P(NoAlloc, ZeroHeapAllocationsOverTenThousandSteps) {
  const auto [controller, mode] = GetParam();
  const RunResult r = run_steps(controller, mode, 12000, true);
  EXPECT_EQ(r.steps, 12000u);
  EXPECT_EQ(r.allocations, 0u) << controller;
  if (mode == EstimatorMode::kSensors) {
    EXPECT_GT(r.imu_reads, 11000);
    EXPECT_EQ(r.eigen_allowed, 0) << "EIGEN_RUNTIME_NO_MALLOC must be switched off inside the step";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryController, NoAlloc,
                         ::testing::Combine(::testing::Values("pid_linear.toml", "pid_model_based.toml",
                                                              "lqr_report.toml", "lqi_default.toml"),
                                            ::testing::Values(EstimatorMode::kTruth,
                                                              EstimatorMode::kSensors)));

// The counter itself must see allocations, or the tests above prove nothing.
TEST(AllocCounter, CountsOperatorNewAndMalloc) {
  alloc::reset();
  {
    alloc::CountingScope c;
    // Through volatile pointers, so the compiler cannot elide the new/delete and malloc/free pairs.
    int* volatile p = new int(3);
    delete p;
    void* volatile m = std::malloc(16);
    std::free(m);
    std::vector<double>* volatile v = new std::vector<double>(100);
    delete v;
  }
  EXPECT_GE(alloc::count(), 3u);
}

}  // namespace
}  // namespace firmware
