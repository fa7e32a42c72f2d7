#include "platform/linux/rt_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace platform::linux_os {

namespace {
__attribute__((noinline)) void prefault(std::size_t bytes) {
  // A VLA-free stack touch: recurse in 16 KiB frames.
  constexpr std::size_t kChunk = 16 * 1024;
  unsigned char buf[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 4096) buf[i] = 0;
  asm volatile("" : : "r"(buf) : "memory");  // keep the stores
  if (bytes > kChunk) prefault(bytes - kChunk);
}
}  // namespace

RtReport apply_rt(const RtRequest& req) {
  RtReport r;
  if (req.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = req.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    r.items.push_back({"SCHED_FIFO priority " + std::to_string(req.fifo_priority), rc == 0,
                       rc == 0 ? "" : std::strerror(rc)});
  }
  if (req.lock_memory) {
    const int rc = mlockall(MCL_CURRENT | MCL_FUTURE);
    r.items.push_back({"mlockall(MCL_CURRENT|MCL_FUTURE)", rc == 0, rc == 0 ? "" : std::strerror(errno)});
  }
  if (req.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(req.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    r.items.push_back({"CPU affinity " + std::to_string(req.cpu), rc == 0, rc == 0 ? "" : std::strerror(rc)});
  }
  if (req.prefault_stack_bytes > 0) {
    prefault(req.prefault_stack_bytes);
    r.items.push_back(
        {"stack prefault " + std::to_string(req.prefault_stack_bytes / 1024) + " KiB", true, ""});
  }
  return r;
}

bool run_as_background_thread(const char* name) noexcept {
  bool ok = true;
  sched_param sp{};
  sp.sched_priority = 0;
  if (pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp) != 0) ok = false;
  // Inherited from a loop pinned to one CPU: every other CPU. The kernel may not preempt a thread inside a
  // system call (a PREEMPT_NONE kernel, as on this project's CI machine), so a writer's block write on the
  // loop's CPU could delay the loop's wake-up even at SCHED_OTHER.
  cpu_set_t inherited;
  CPU_ZERO(&inherited);
  const bool pinned =
      pthread_getaffinity_np(pthread_self(), sizeof inherited, &inherited) == 0 && CPU_COUNT(&inherited) == 1;
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  cpu_set_t set;
  CPU_ZERO(&set);
  for (long c = 0; c < n && c < CPU_SETSIZE; ++c)
    if (!(pinned && n > 1 && CPU_ISSET(static_cast<int>(c), &inherited))) CPU_SET(static_cast<int>(c), &set);
  if (n > 0 && pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0) ok = false;
  // Last: a thread seen by this name has its settings (ERANGE past 15 characters; the name is cosmetic).
  (void)pthread_setname_np(pthread_self(), name);
  return ok;
}

std::string RtReport::to_string() const {
  std::string s;
  for (const auto& i : items)
    s += "rt: " + i.what + ": " + (i.granted ? "granted" : "refused (" + i.detail + ")") + "\n";
  if (items.empty()) s = "rt: no real-time settings requested\n";
  return s;
}

}  // namespace platform::linux_os
