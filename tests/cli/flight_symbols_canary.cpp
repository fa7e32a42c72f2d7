// The canary of cli.flight_symbols: a program holding what rov-fw must not (the allocation counter, the CARE,
// the plant). The check must fail on it and name each.
#include "control/lqr/care.hpp"
#include "host_sim/world.hpp"
#include "tests/support/alloc_counter.hpp"

int main(int argc, char**) {
  if (argc > 100) {
    const Eigen::MatrixXd z = Eigen::MatrixXd::Identity(2, 2);
    (void)control::solve_care(z, z, z, z);
    host_sim::World w(control::VehicleParams{}, host_sim::EnvironmentParams{}, 1e-3);
    w.advance_to(1);
  }
  return static_cast<int>(firmware::alloc::count());
}
