# Pure math: no I/O, no OS calls, no hal/.
#   rov_control — what the vehicle flies: model, controllers, allocation, estimation, trajectories, and the
#                 linearisation its gains are checked against. Fixed-size Eigen on the loop path.
#   rov_design  — design-time math the flight program does not link: the CARE and the LQR design, Ziegler–Nichols
#                 tuning, the magnetometer fit, the time-optimal bound (dynamic-size Eigen allowed).
# The thruster table and the battery pack: plain C++ (no Eigen), also linked by the ESC drivers' output stage.
add_library(rov_thrusters STATIC thrusters/t200.cpp power/battery.cpp)
target_link_libraries(rov_thrusters PUBLIC rov_root)

add_library(rov_control STATIC
  allocation/allocator.cpp
  allocation/allocator_setup.cpp
  estimation/estimator.cpp
  estimation/ins.cpp
  linalg/decompositions.cpp
  lqr/linearize.cpp
  lqr/lqr.cpp
  lqr/lqr_stability.cpp
  model/kinematics.cpp
  model/model.cpp
  pid/pid_core.cpp
  pid/pid_linear.cpp
  pid/pid_model_based.cpp
  trajectory/trajectory.cpp
  types.cpp
  vehicle_params.cpp)
target_link_libraries(rov_control PUBLIC rov_root rov_thrusters)
rov_use_pch(rov_control lib)

add_library(rov_design STATIC
  estimation/mag_fit.cpp
  ident/identify.cpp
  lqr/care.cpp
  lqr/lqr_design.cpp
  trajectory/time_bound.cpp
  tuning/oscillation.cpp
  tuning/transfer_function.cpp
  tuning/zn.cpp)
target_link_libraries(rov_design PUBLIC rov_control)
rov_use_pch(rov_design lib)
