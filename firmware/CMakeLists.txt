# The application, as explicit targets (docs/architecture.md):
#   rov_vehicle_core — the vehicle program the same on every board: loop, links, configuration, controllers,
#                      run_vehicle. No simulator, no design code.
#   rov_vehicle      — the vehicle's board (LinuxBoard) and rov-fw's start-up (run_fw).
#   rov_sim_app      — the host program: SimBoard, scenarios, runner, scoreboard. The only firmware target that
#                      links rov_host_sim.
#   rov_design_config — LQR design from a controller file at start (the CARE): rov-sim and the tools only.
#   rov_tools_app    — the code rov-design, rov-log, rov-can and rov-scoreboard share: rov-log, the CAN tool,
#                      the identification's log conversion, the scoreboard's identified vehicle; the design library.
#   rov_design_commands — rov-design's commands (option parsing around rov_tools_app), at -O0.
#   rov_cli          — the command-line parser (firmware/util/cli.hpp): the only unit that compiles CLI11.
add_library(rov_vehicle_core STATIC
  app/controller_factory.cpp
  app/mag_recorder.cpp
  configio/failsafe_config.cpp
  configio/hardware_config.cpp
  configio/ipv4.cpp
  configio/lqr_config.cpp
  configio/mag_config.cpp
  configio/navigation_config.cpp
  configio/params_file.cpp
  configio/pid_config.cpp
  configio/toml_doc.cpp
  configio/tomlpp.cpp
  configio/vehicle_config.cpp
  flightlog/flight_log.cpp
  flightlog/schema.cpp
  link/command_channel.cpp
  link/command_parser.cpp
  link/command_setpoints.cpp
  link/mavlink_codec.cpp
  link/mavlink_link.cpp
  link/mavlink_messages.cpp
  link/params.cpp
  link/pilot.cpp
  link/topside.cpp
  link/udp_socket.cpp
  loop/arm_refusal.cpp
  loop/battery_monitor.cpp
  loop/envelope.cpp
  loop/events.cpp
  loop/flight_mode.cpp
  loop/identification_setpoints.cpp
  loop/loop.cpp
  loop/scheduler.cpp
  loop/sensor_front_end.cpp
  loop/step_log.cpp
  loop/supervisor.cpp
  loop/trajectory_setpoints.cpp
  vehicle/run_vehicle.cpp)
target_link_libraries(rov_vehicle_core PUBLIC rov_root rov_control rov_hal rov_drivers rov_platform Threads::Threads)
rov_use_pch(rov_vehicle_core lib)
# toml++'s implementation unit defines TOML_IMPLEMENTATION before its header: in a unity batch after a loader
# the header is already in and the parser would not be compiled.
set_source_files_properties(configio/tomlpp.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# LQR design from a controller file at start (the CARE): the simulator's and the tools' LqrDesigner.
add_library(rov_design_config STATIC configio/lqr_design_config.cpp)
target_link_libraries(rov_design_config PUBLIC rov_vehicle_core rov_design)

add_library(rov_vehicle STATIC vehicle/fw_app.cpp vehicle/linux_board.cpp)
target_link_libraries(rov_vehicle PUBLIC rov_vehicle_core rov_drivers rov_platform)

add_library(rov_sim_app STATIC
  app/device_backends.cpp
  app/log_writer.cpp
  app/metrics.cpp
  app/run_program.cpp
  app/scoreboard.cpp
  app/sim_board.cpp
  app/sim_can_segment.cpp
  app/sim_runner.cpp
  configio/scenario_config.cpp)
target_link_libraries(rov_sim_app PUBLIC rov_vehicle_core rov_design_config rov_host_sim rov_alloc_counter)
rov_use_pch(rov_sim_app lib)

# The flight log's reader: the tools and tests, not the flight program (which only writes).
add_library(rov_flightlog_reader STATIC flightlog/log_reader.cpp)
target_link_libraries(rov_flightlog_reader PUBLIC rov_root)

# CLI11 is header-only and adds 4-19 s of CPU to each unit that includes it (docs/ci.md): cli.cpp holds all of
# it, the executables and rov-design's commands include only its facade.
add_library(rov_cli STATIC util/cli.cpp)
target_link_libraries(rov_cli PUBLIC rov_root)

add_library(rov_tools_app STATIC
  app/scoreboard_identified.cpp
  flightlog/rov_log.cpp
  can_tool/can_tool.cpp
  design/identify_log.cpp)
target_link_libraries(rov_tools_app PUBLIC rov_vehicle_core rov_design_config rov_sim_app rov_flightlog_reader
                                            rov_cli)
set_source_files_properties(flightlog/rov_log.cpp PROPERTIES COMPILE_DEFINITIONS ROV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The front ends' -O0 (below) for the whole target, so its sources compile as one unity batch: the headers
# they share are compiled once instead of seven times (docs/ci.md).
add_library(rov_design_commands STATIC
  design/cmd_allocation.cpp
  design/cmd_bound.cpp
  design/cmd_identify.cpp
  design/cmd_lqr.cpp
  design/cmd_magcal.cpp
  design/cmd_model.cpp
  design/cmd_zn.cpp)
target_link_libraries(rov_design_commands PUBLIC rov_tools_app)
target_compile_options(rov_design_commands PRIVATE "$<$<CONFIG:RelWithDebInfo,Release>:-O0>")

rov_executable(rov-fw SOURCES apps/rov_fw_main.cpp LINK rov_vehicle rov_cli)
rov_executable(rov-sim SOURCES apps/rov_sim_main.cpp LINK rov_sim_app rov_cli)
target_compile_definitions(rov-sim PRIVATE ROV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The scoreboard's "identified vehicle" section identifies and designs (rov_tools_app: the flight-log reader and
# rov-design's identify and lqr code).
rov_executable(rov-scoreboard SOURCES apps/rov_scoreboard_main.cpp LINK rov_tools_app)
target_compile_definitions(rov-scoreboard PRIVATE ROV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rov_executable(rov-plant-demo SOURCES apps/rov_plant_demo_main.cpp LINK rov_sim_app rov_cli)
rov_executable(rov-design SOURCES design/rov_design_main.cpp LINK rov_design_commands)
rov_executable(rov-can SOURCES apps/rov_can_main.cpp LINK rov_tools_app)
rov_executable(rov-log SOURCES apps/rov_log_main.cpp LINK rov_tools_app)

# The command-line front ends parse options and call the libraries; nothing of theirs is on a hot path, so
# optimised builds compile them at -O0 (the last -O on the command line wins). -O1 for three: rov_log.cpp holds the
# loops over a log's records (an hour is 2 million); rov_fw_main.cpp and util/cli.cpp (CLI11) are in the flight
# program, where -O0 emits the standard library's inline placement operator new out of line and cli.flight_symbols
# (rightly) refuses a flight program that defines an operator new.
set_source_files_properties(
  apps/rov_can_main.cpp apps/rov_plant_demo_main.cpp apps/rov_scoreboard_main.cpp apps/rov_sim_main.cpp
  design/rov_design_main.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O0>")
set_source_files_properties(flightlog/rov_log.cpp apps/rov_fw_main.cpp util/cli.cpp
                            PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O1>")

# Everything, for the test binaries.
add_library(rov_firmware INTERFACE)
target_link_libraries(rov_firmware INTERFACE rov_vehicle rov_sim_app rov_tools_app rov_design_commands)
