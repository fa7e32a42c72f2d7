#pragma once
/// One DoF of the ROV as the Ziegler–Nichols plant: a P-only loop on that DoF, run at the loop's sample time
/// on the truth state of a nonlinear plant (host_sim::Plant, passed as a template parameter because control/
/// does not depend on host_sim/), with the allocator between controller and thrusters. The other five DoFs
/// are held by `hold` (the vehicle's PID) so buoyancy and coupling do not drift the vehicle away. What makes
/// K_U finite here is the loop's sample-and-hold and the thruster lag: the continuous rigid body with damping
/// is a mass–damper–(restoring) system whose P loop alone never oscillates unstably.
#include <algorithm>
#include <cmath>

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"
#include "control/pid/pid_linear.hpp"
#include "control/tuning/response.hpp"
#include "control/vehicle_params.hpp"

namespace control::tuning {

struct DofExperimentOptions {
  Dof dof = kSurge;
  double loop_dt_s = 0.01;      ///< controller sample time (zero-order hold on the commands)
  double plant_dt_s = 0.001;    ///< plant integration step; loop_dt_s must be a multiple of it
  double thruster_lag_s = 0.0;  ///< first-order thrust lag of the plant
  double amplitude = 1e-3;      ///< set-point step on the DoF (m or rad); small keeps the loop linear
  double duration_s = 20.0;
  double divergence_bound = 1e3;  ///< stop when |y − y₀| > bound·amplitude
  PidGains hold{};                ///< gains of the other DoFs (the tested DoF's entries are replaced)
};

/// Largest wrench along DoF `dof` alone that the allocation reaches without saturating (N or N·m).
[[nodiscard]] inline double max_dof_wrench(const Allocator& alloc, Dof dof) noexcept {
  const double peak = alloc.matrix().col(dof).cwiseAbs().maxCoeff();
  return peak > 0.0 ? 1.0 / peak : 0.0;
}

template <class PlantT>
[[nodiscard]] Response run_dof_experiment(const VehicleParams& vehicle, const DofExperimentOptions& o,
                                          double kp) {
  VehicleParams truth = vehicle;
  truth.thruster_time_constant_s = o.thruster_lag_s;
  PlantT plant(truth, o.plant_dt_s);
  const Allocator alloc(vehicle);
  PidLinearParams pp;
  pp.pid = o.hold;
  pp.pid.kp(o.dof) = kp;
  pp.pid.ki(o.dof) = 0.0;
  pp.pid.kd(o.dof) = 0.0;
  const PidLinear pid(pp);
  // Linear systems do not care about the amplitude; the thrusters do. Keep K·step well inside the limit.
  const double amp = std::min(o.amplitude, 0.2 * max_dof_wrench(alloc, o.dof) / kp);
  Setpoint sp;
  sp.eta_d(o.dof) = amp;
  const int sub = std::max(1, static_cast<int>(std::lround(o.loop_dt_s / o.plant_dt_s)));
  const auto steps = static_cast<std::size_t>(o.duration_s / o.loop_dt_s);
  Response r;
  r.dt_s = sub * o.plant_dt_s;
  r.y.reserve(steps + 1);
  ControlInput in;
  in.dt_s = r.dt_s;
  PidLinear::State s;
  in.state.eta = plant.state().eta;
  in.state.nu = plant.state().nu;
  pid.reset(s, in, sp);
  const double y0 = plant.state().eta(o.dof);
  const double trim = Model(vehicle).g(plant.state().eta)(o.dof);
  for (std::size_t k = 0; k <= steps; ++k) {
    in.state.eta = plant.state().eta;
    in.state.nu = plant.state().nu;
    const double y = in.state.eta(o.dof);
    r.y.push_back(y);
    if (!std::isfinite(y) || std::abs(y - y0) > o.divergence_bound * amp) {
      r.diverged = true;
      break;
    }
    ControlOutput out = pid.step(in, sp, s);
    out.tau(o.dof) += trim;
    const AllocationResult a = alloc.allocate(out.tau);
    in.saturated = a.saturated;
    r.saturated = r.saturated || a.saturated;
    plant.set_commands(a.u);
    for (int i = 0; i < sub; ++i) plant.step();
  }
  return r;
}

}  // namespace control::tuning
