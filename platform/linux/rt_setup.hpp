#pragma once
/// Real-time set-up of the calling process/thread: SCHED_FIFO priority, mlockall, CPU affinity, stack
/// prefault. Each request is tried and reported; failure is never fatal (the loop still runs, with more
/// jitter).
#include <string>
#include <vector>

namespace platform::linux_os {

struct RtRequest {
  int fifo_priority = 0;     ///< 0 = leave the scheduler alone; 1…99 = SCHED_FIFO at that priority
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;              ///< pin to this CPU; −1 = no pinning
  std::size_t prefault_stack_bytes = 0;  ///< touch this much stack now so the loop takes no page faults later
};

struct RtReport {
  struct Item {
    std::string what;
    bool granted = false;
    std::string detail;  ///< errno text when refused
  };
  std::vector<Item> items;
  [[nodiscard]] std::string to_string() const;
};

[[nodiscard]] RtReport apply_rt(const RtRequest& req);

/// Called first on a helper thread (flight log writer, links, rov-sim's CSV writer): names it (`name`, at
/// most 15 characters, shown by top/ps) and gives it SCHED_OTHER on every online CPU but the loop's. A thread
/// inherits its creator's policy and affinity, so without this a helper of a SCHED_FIFO loop pinned to one
/// CPU would run at the loop's priority on the loop's CPU, where a FIFO thread is not preempted by a waking
/// one of equal priority; and even at SCHED_OTHER a helper inside a long system call can hold the loop's CPU
/// on a kernel that does not preempt system calls. An inherited single-CPU mask is taken as the loop's CPU:
/// the helper gets every other online CPU (all of them on a one-CPU machine, or when nothing was pinned).
/// Returns false if the scheduler or the affinity could not be set.
bool run_as_background_thread(const char* name) noexcept;

}  // namespace platform::linux_os
