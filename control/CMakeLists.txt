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
# GCC 12's template instantiation grows faster than linearly with a unit's Eigen instantiations: the batch of
# these five and three light sources took 84 s of CPU on x86-64 (92 s for aarch64), its sources one by one
# 53 s (60 s); docs/ci.md. Clang gains from the batch (60 s against 68 s), so only GCC compiles them alone.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(allocation/allocator_setup.cpp estimation/ins.cpp linalg/decompositions.cpp
                              lqr/lqr_stability.cpp model/model.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()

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
