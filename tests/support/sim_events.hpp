#pragma once
/// The tests' look-ups in a simulation run: its events, its thruster commands.
#include "firmware/app/sim_runner.hpp"

namespace rov_test {

/// The first event of code `c` in the run, or null.
inline const firmware::Event* first_event(const firmware::SimRun& r, firmware::EventCode c) {
  for (const auto& e : r.events)
    if (e.code == c) return &e;
  return nullptr;
}

/// Every thruster command from time t on is zero (neutral).
inline bool neutral_from(const firmware::SimRun& r, double t) {
  for (const auto& rec : r.records)
    if (rec.t_s >= t && rec.u.norm() != 0.0) return false;
  return true;
}

}  // namespace rov_test
