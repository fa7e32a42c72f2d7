#pragma once
/// The tests' look-up of a simulation run's events.
#include "firmware/app/sim_runner.hpp"

namespace rov_test {

/// The first event of code `c` in the run, or null.
inline const firmware::Event* first_event(const firmware::SimRun& r, firmware::EventCode c) {
  for (const auto& e : r.events)
    if (e.code == c) return &e;
  return nullptr;
}

}  // namespace rov_test
