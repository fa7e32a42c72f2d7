// Loop timing budget: (1) deterministic, with a clock that charges each task a scripted cost; (2) measured,
// over 100 000 real steps of every controller on this machine (figures printed; skipped under emulation).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "control/allocation/allocator.hpp"
#include "firmware/app/controller_factory.hpp"
#include "firmware/configio/lqr_design_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/loop/loop.hpp"
#include "firmware/loop/scheduler.hpp"
#include "host_sim/sim_devices.hpp"
#include "platform/linux/linux_clock.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware {
namespace {

using rov_test::src;

/// Timebase and stopwatch in one: sleeping jumps to the deadline; every now_ns() inside a step charges the
/// cost of the task that just ended (the loop reads the stopwatch once at the start and once after each
/// task).
class ScriptedClock final : public hal::Clock {
 public:
  int64_t now_ns() noexcept override {
    if (in_step_) {
      if (call_ > 0 && call_ <= static_cast<int>(Task::kCount))
        t_ += cost_ns[static_cast<std::size_t>(call_ - 1)];
      ++call_;
    }
    return t_;
  }
  void sleep_until_ns(int64_t d) noexcept override {
    if (d > t_) t_ = d;
  }
  void begin() { in_step_ = true, call_ = 0; }
  void end() { in_step_ = false; }
  std::array<int64_t, static_cast<std::size_t>(Task::kCount)> cost_ns{};
  int64_t t_ = 0;
  bool in_step_ = false;
  int call_ = 0;
};

struct BudgetRig {
  explicit BudgetRig(const std::string& controller, hal::Clock* timebase = nullptr,
                     hal::Clock* stopwatch = nullptr, const std::atomic<int64_t>* heartbeat_ns = nullptr)
      : vehicle(config::load_vehicle(src("firmware/config/bluerov2_heavy.toml"))),
        world(vehicle, host_sim::EnvironmentParams{}, 0.001),
        nav(world),
        thr(world),
        alloc(vehicle) {
    control::Setpoint s;
    s.eta_d << 1, 2, 1, 0, 0, 0;
    (void)sp.add(0.0, s);
    auto ctl = make_controller(src("firmware/config/" + controller), vehicle,
                               src("firmware/config/bluerov2_heavy.toml"), kDesignAtStartAllowed);
    LoopDevices dev{&thr, &nav, nullptr, nullptr, nullptr, nullptr};
    dev.heartbeat_ns = heartbeat_ns;
    sim_clock = std::make_unique<host_sim::SimClock>(world, false);
    tb = timebase ? timebase : sim_clock.get();
    sw = stopwatch ? stopwatch : &real;
    loop = std::make_unique<Loop>(LoopConfig{}, dev, std::move(ctl.slot), alloc, sp, *sw);
    loop->request_arm();
  }
  control::VehicleParams vehicle;
  host_sim::World world;
  host_sim::SimNavigation nav;
  host_sim::SimThrusters thr;
  control::Allocator alloc;
  TimelineSetpoints sp;
  std::unique_ptr<host_sim::SimClock> sim_clock;
  platform::linux_os::LinuxClock real;
  hal::Clock* tb = nullptr;
  hal::Clock* sw = nullptr;
  std::unique_ptr<Loop> loop;
};

TEST(TimingBudget, TaskOverrunsAreDetectedAndCountedPerTask) {
  ScriptedClock clk;
  BudgetRig rig("lqr_report.toml", &clk, &clk);
  Scheduler sched(clk, clk, 10'000'000);
  // Within budget except the control task (budget 20 µs) charged 35 µs on every 4th step.
  clk.cost_ns = {5'000, 2'000, 1'000, 10'000, 2'000, 5'000, 1'000};
  sched.start();
  for (int k = 0; k < 100; ++k) {
    const int64_t t = sched.wait_next();
    clk.cost_ns[static_cast<std::size_t>(Task::kControl)] = (k % 4 == 0) ? 35'000 : 10'000;
    sched.begin_step();
    clk.begin();  // after the scheduler's own stopwatch read: the loop's first read starts the script
    rig.loop->step(t, sched.consecutive_misses());
    sched.end_step();
    clk.end();
  }
  EXPECT_EQ(rig.loop->task_overruns(Task::kControl), 25u);
  for (Task t :
       {Task::kSensors, Task::kEstimate, Task::kSetpoint, Task::kAllocate, Task::kOutput, Task::kLog})
    EXPECT_EQ(rig.loop->task_overruns(t), 0u) << to_string(t);
  EXPECT_DOUBLE_EQ(rig.loop->task_time(Task::kControl).max_us(), 35.0);
  EXPECT_DOUBLE_EQ(rig.loop->task_time(Task::kSensors).max_us(), 5.0);
  EXPECT_EQ(sched.deadline_misses(), 0u);  // 59 µs of 10 ms: the step itself is in time
  EXPECT_EQ(rig.loop->mode(), Mode::kArmed);
}

TEST(TimingBudget, SupervisorGoesNeutralAfterConsecutiveDeadlineMisses) {
  ScriptedClock clk;
  BudgetRig rig("lqi_default.toml", &clk, &clk);
  Scheduler sched(clk, clk, 10'000'000);
  sched.start();
  auto one_step = [&] {
    const int64_t t = sched.wait_next();
    sched.begin_step();
    clk.begin();  // after the scheduler's own stopwatch read: the loop's first read starts the script
    rig.loop->step(t, sched.consecutive_misses());
    sched.end_step();
    clk.end();
  };
  clk.cost_ns = {5'000, 2'000, 1'000, 10'000, 2'000, 5'000, 1'000};
  for (int k = 0; k < 10; ++k) one_step();
  ASSERT_EQ(rig.loop->mode(), Mode::kArmed);
  // Four consecutive 12 ms steps (a stuck bus read): misses counted, still armed below the limit of 5.
  clk.cost_ns[0] = 12'000'000;
  for (int k = 0; k < 4; ++k) one_step();
  EXPECT_EQ(sched.consecutive_misses(), 4u);
  one_step();  // the 5th late step: the supervisor sees 4 misses at its start, so this one still runs armed
  EXPECT_EQ(rig.loop->mode(), Mode::kArmed);
  one_step();  // 5 consecutive misses → failsafe
  EXPECT_EQ(rig.loop->mode(), Mode::kFailsafe);
  EXPECT_FALSE(rig.thr.armed());
  EXPECT_TRUE(rig.loop->events().contains(EventCode::kOverrunSupervisor));
  // Thrusters neutral from then on, even when timing recovers.
  clk.cost_ns[0] = 5'000;
  for (int k = 0; k < 20; ++k) one_step();
  EXPECT_EQ(rig.loop->mode(), Mode::kFailsafe);
  EXPECT_EQ(rig.loop->allocation().u.norm(), 0.0);
  EXPECT_EQ(rig.world.plant().state().thrust_n.norm(), 0.0);
}

// A failsafe must not outlive the pilot's disarm: after link loss → hold → surface, the heartbeat returns,
// the pilot disarms and re-arms, and the vehicle flies the pilot's set-point again; a second link loss fails
// safe again.
TEST(LoopFailsafe, PilotDisarmEndsTheFailsafeAndTheLinkCanBeLostAgain) {
  std::atomic<int64_t> heartbeat_ns{0};
  BudgetRig rig("lqi_default.toml", nullptr, nullptr, &heartbeat_ns);
  Scheduler sched(*rig.tb, *rig.sw, 10'000'000);
  sched.start();
  bool beating = true;
  auto run_s = [&](double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 100.0); ++k) {
      const int64_t t = sched.wait_next();
      if (beating) heartbeat_ns.store(t);
      sched.begin_step();
      rig.loop->step(t, 0);
      sched.end_step();
      LogRecord r;
      while (rig.loop->log().pop(r)) {
      }
    }
  };
  const FailsafeConfig fs{};
  run_s(15.0);
  ASSERT_EQ(rig.loop->mode(), Mode::kArmed);
  EXPECT_NEAR(rig.world.plant().state().eta(2), 1.0, 0.05);
  beating = false;
  run_s(fs.link_timeout_s + fs.link_surface_s + 1.0);
  ASSERT_EQ(rig.loop->mode(), Mode::kFailsafe);
  EXPECT_EQ(rig.loop->failsafe_action(), FailsafeAction::kSurface);
  EXPECT_EQ(rig.loop->setpoint().eta_d(2), 0.0);
  beating = true;
  run_s(1.0);
  EXPECT_TRUE(rig.loop->events().contains(EventCode::kLinkBack));
  EXPECT_EQ(rig.loop->mode(), Mode::kFailsafe) << "the vehicle must not resume the mission on its own";
  rig.loop->request_disarm();
  run_s(0.1);
  EXPECT_EQ(rig.loop->mode(), Mode::kDisarmed);
  EXPECT_TRUE(rig.loop->events().contains(EventCode::kFailsafeCleared));
  rig.loop->request_arm();
  run_s(20.0);
  ASSERT_EQ(rig.loop->mode(), Mode::kArmed);
  EXPECT_EQ(rig.loop->setpoint().eta_d(2), 1.0) << "the pilot's set-point again, not the failsafe's surface";
  EXPECT_NEAR(rig.world.plant().state().eta(2), 1.0, 0.05);
  beating = false;
  run_s(fs.link_timeout_s + 1.0);
  EXPECT_EQ(rig.loop->mode(), Mode::kFailsafe);
  EXPECT_EQ(rig.loop->failsafe_action(), FailsafeAction::kHold);
  // Disarmed and re-armed (e.g. by a scenario) while the link is still silent: it fails safe again at once.
  rig.loop->request_disarm();
  run_s(0.1);
  rig.loop->request_arm();
  run_s(0.1);
  EXPECT_EQ(rig.loop->mode(), Mode::kFailsafe) << "armed with no pilot";
  EXPECT_EQ(rig.loop->failsafe_action(), FailsafeAction::kHold);
}

bool under_emulation() {
  const char* e = std::getenv("ROV_UNDER_EMULATION");
  return e != nullptr && std::string(e) == "1";
}

TEST(TimingBudget, MeasuredStepTimeStaysFarInsideThePeriodForEveryController) {
  if (under_emulation())
    GTEST_SKIP() << "measured-time budget skipped under qemu emulation (ROV_UNDER_EMULATION=1)";
#ifdef ROV_SANITIZED  // the asan preset (CMake ROV_SANITIZE)
  GTEST_SKIP()
      << "measured-time budget skipped under ASan+UBSan (instrumented code is several times slower; the "
         "budget is for the optimised build)";
#endif
  for (const char* c : {"pid_linear.toml", "pid_model_based.toml", "lqr_report.toml", "lqi_default.toml"}) {
    for (double rate_hz : {100.0, 1000.0}) {
      BudgetRig rig(c);
      Scheduler sched(*rig.tb, *rig.sw, static_cast<int64_t>(1e9 / rate_hz));
      sched.start();
      for (int k = 0; k < 100000; ++k) {
        const int64_t t = sched.wait_next();
        sched.begin_step();
        rig.loop->step(t, 0);
        sched.end_step();
        LogRecord r;
        while (rig.loop->log().pop(r)) {
        }
      }
      const double p999 = sched.step_time().quantile_us(0.999);
      const double period_us = 1e6 / rate_hz;
      std::printf(
          "[ figure ] %-22s %6.0f Hz: step median %.2f us, p99 %.2f us, p99.9 %.2f us, max %.1f us (%.3f %% "
          "of "
          "the period at p99.9)\n",
          c, rate_hz, sched.step_time().quantile_us(0.5), sched.step_time().quantile_us(0.99), p999,
          sched.step_time().max_us(), 100.0 * p999 / period_us);
      EXPECT_LT(p999, (rate_hz < 500 ? 0.05 : 0.25) * period_us) << c << " at " << rate_hz << " Hz";
    }
  }
}

}  // namespace
}  // namespace firmware
