# Command-line checks of the executables: exit status, JSON keys, error messages. Each rov_cli_test() is one ctest.
function(rov_cli_test name)
  cmake_parse_arguments(ARG "" "RC;ERR" "CMD;KEYS" ${ARGN})
  set(defs -DRC=${ARG_RC} -DWORKDIR=${CMAKE_SOURCE_DIR})
  string(REPLACE ";" "\\;" cmd "${ARG_CMD}")
  list(APPEND defs "-DCMD=${cmd}")
  if(ARG_KEYS)
    string(REPLACE ";" "\\;" keys "${ARG_KEYS}")
    list(APPEND defs "-DKEYS=${keys}")
  endif()
  if(ARG_ERR)
    list(APPEND defs "-DERR=${ARG_ERR}")
  endif()
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS cli)
endfunction()

# Tests of the ROV_TEST_SET=rest part (tests/CMakeLists.txt): the executables' behaviour; the static checks, the
# instruction budgets and the packages below need the optimised build.
if(ROV_TESTS_REST)
  set(design $<TARGET_FILE:rov-design>)
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    # Cross builds: run the target's rov-design under qemu (add_test only prefixes the emulator to targets).
    set(design ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:rov-design>)
  endif()
  set(gains_out ${CMAKE_BINARY_DIR}/cli_lqr_gains.toml)
  rov_cli_test(lqr_report_json RC 0
               CMD ${design} lqr --controller firmware/config/lqr_report.toml --weight-n 110 --buoyancy-n 120
                   --no-added-mass --write ${gains_out} --json
               KEYS A B K S open_loop_poles closed_loop_poles designs gains_file)
  rov_cli_test(lqi_default_json RC 0
               CMD ${design} lqr --controller firmware/config/lqi_default.toml --json
               KEYS K S closed_loop_poles designs)
  # No file appears in the current folder unless --write (or --header) names one.
  # (The command is a list under emulation, "qemu-aarch64;-L;…;rov-design": its semicolons are escaped in the list
  # of -D arguments, and that list is expanded unquoted, as rov_cli_test does, so the script gets it as a list.)
  string(REPLACE ";" "\\;" design_cmd "${design}")
  set(lqr_write_defs "-DDESIGN=${design_cmd}" -DSRC=${CMAKE_SOURCE_DIR}
      -DDIR=${CMAKE_CURRENT_BINARY_DIR}/lqr_writes_only_when_asked)
  add_test(NAME cli.lqr_writes_only_when_asked
           COMMAND ${CMAKE_COMMAND} ${lqr_write_defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/lqr_writes_only_when_asked.cmake)
  set_tests_properties(cli.lqr_writes_only_when_asked PROPERTIES LABELS cli)
  # rov-can nodes: bad arguments are input errors (exit 2) that name the option.
  set(can_tool $<TARGET_FILE:rov-can>)
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    set(can_tool ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:rov-can>)
  endif()
  rov_cli_test(can_nodes_needs_one_source RC 2 CMD ${can_tool} nodes ERR "give exactly one of --iface and --log")
  rov_cli_test(can_nodes_bad_duration RC 2 CMD ${can_tool} nodes --iface vcan0 --duration 0 ERR "--duration 0: must")
  rov_cli_test(can_nodes_missing_log RC 2 CMD ${can_tool} nodes --log no/such.log ERR "--log no/such.log: cannot open")
  rov_cli_test(can_nodes_bad_iface RC 2 CMD ${can_tool} nodes --iface nosuchcan0 --duration 0.1 ERR "--iface nosuchcan0")
  rov_cli_test(allocation_json RC 0 CMD ${design} allocation --vehicle firmware/config/bluerov2_heavy.toml --json
               KEYS T K allocation failures not_controllable)
  rov_cli_test(lqr_bad_weight RC 2 CMD ${design} lqr --controller firmware/config/lqr_report.toml --weight-n -3
               ERR "--weight-n")
  rov_cli_test(lqr_missing_controller RC 2 CMD ${design} lqr ERR "--controller")
  rov_cli_test(lqr_not_a_controller RC 2 CMD ${design} lqr --controller firmware/config/bluerov2_heavy.toml
               ERR "lqr")

  # CLI11 is compiled in one unit, firmware/util/cli.cpp (docs/ci.md, "Compile time"): another source that includes
  # it fails here.
  add_test(NAME cli.cli11_in_one_unit
           COMMAND bash -c [=[cd "$1" && found=$(grep -rlE '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]CLI/' \
                                 --include='*.cpp' --include='*.hpp' --include='*.h' \
                                 control drivers firmware hal host_sim platform tests | sort) &&
                               printf '%s\n' "$found" && [ "$found" = firmware/util/cli.cpp ]]=]
                   cli11_in_one_unit ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.cli11_in_one_unit PROPERTIES LABELS cli)

  # rov-fw's command line refuses what it cannot honour before touching any device (exit 2).
  if(NOT CMAKE_CROSSCOMPILING)
    rov_cli_test(fw_negative_duration RC 2
                 CMD $<TARGET_FILE:rov-fw> --config tests/sim/data/hardware_simboard.toml --duration -1 ERR "--duration")
    # A bad parameters file: exit 2 naming the file, line, name and value, before any device opens.
    rov_cli_test(fw_params_unknown RC 2
                 CMD $<TARGET_FILE:rov-fw> --config tests/sim/data/hardware_simboard.toml
                     --vehicle firmware/config/bluerov2_heavy.toml --controller firmware/config/lqi_default.toml
                     --params tests/cli/data/unknown_param.parm
                 ERR "unknown_param.parm:3: NOT_A_PARAM = 1: unknown parameter")
    # docs/pilot.md holds the parameter table as rov-fw prints it (one definition: the table in params.cpp).
    add_test(NAME cli.params_table_in_docs
             COMMAND bash -c [["$1" --list-params > "$3" && grep -c . "$3" >/dev/null &&
                               missing=$(grep -vxFf "$2" "$3" || true) &&
                               if [ -n "$missing" ]; then echo "docs/pilot.md lacks:"; echo "$missing"; exit 1; fi]]
                     params_table $<TARGET_FILE:rov-fw> ${CMAKE_SOURCE_DIR}/docs/pilot.md
                     ${CMAKE_BINARY_DIR}/params_table.md)
    set_tests_properties(cli.params_table_in_docs PROPERTIES LABELS cli)
    rov_cli_test(sim_params_unknown RC 2
                 CMD $<TARGET_FILE:rov-sim> --scenario host_sim/scenarios/default_mission.toml --out ${CMAKE_BINARY_DIR}/cli_sim_params
                     --no-plots --params tests/cli/data/unknown_param.parm
                 ERR "unknown_param.parm:3: NOT_A_PARAM = 1: unknown parameter")
    # The flight log's options (docs/flight-log.md): a folder that is a file, sizes out of range: exit 2 naming them,
    # before anything flies or opens.
    rov_cli_test(fw_log_not_a_folder RC 2
                 CMD $<TARGET_FILE:rov-fw> --config tests/sim/data/hardware_simboard.toml
                     --vehicle firmware/config/bluerov2_heavy.toml --controller firmware/config/lqi_default.toml
                     --log README.md
                 ERR ": not a folder")
    rov_cli_test(sim_log_bad_size RC 2
                 CMD $<TARGET_FILE:rov-sim> --scenario host_sim/scenarios/default_mission.toml
                     --out ${CMAKE_BINARY_DIR}/cli_sim_log --no-plots --log ${CMAKE_BINARY_DIR}/cli_sim_log/flight
                     --log-total-mb 1
                 ERR "--log-total-mb = 1.000000: must be at least --log-file-mb (64.000000)")
    # The loop thread's real-time settings (docs/hardware.md, [hardware.rt]) mean something only in real time.
    rov_cli_test(sim_rt_needs_realtime RC 2
                 CMD $<TARGET_FILE:rov-sim> --scenario host_sim/scenarios/default_mission.toml
                     --out ${CMAKE_BINARY_DIR}/cli_sim_rt --no-plots --rt-cpu 1
                 ERR "--rt-cpu 1: needs --realtime")
    rov_cli_test(sim_rt_priority_range RC 2
                 CMD $<TARGET_FILE:rov-sim> --scenario host_sim/scenarios/default_mission.toml
                     --out ${CMAKE_BINARY_DIR}/cli_sim_rt --no-plots --realtime --rt-priority 100
                 ERR "--rt-priority: Value 100 not in range 1 to 99")
    rov_cli_test(log_not_a_log RC 2 CMD $<TARGET_FILE:rov-log> info README.md
                 ERR "README.md: not a rovctl flight log")
    # rov-design identify (docs/identification.md): a file that is not a log, a log too short to fit: exit 2 naming
    # them (refusing a log that does not excite a parameter: Identification.* in tests/ident).
    rov_cli_test(identify_not_a_log RC 2
                 CMD ${design} identify --log README.md --vehicle firmware/config/bluerov2_heavy.toml
                 ERR "identify: --log = README.md: not a rovctl flight log")
    rov_cli_test(identify_log_too_short RC 2
                 CMD ${design} identify --log tests/fuzz/corpus/log_reader/rov_sim_0.2s.rlog
                     --vehicle firmware/config/bluerov2_heavy.toml
                 ERR "usable steps (thrusters armed, none failed): need at least 100")
  endif()

endif()

if(ROV_TESTS_OPTIMISED)
  # Static checks of the loop path (label cli):
  #   cli.no_alloc_symbols         nm on the objects of the loop-path translation units: no heap, no throw
  #   cli.no_alloc_symbols.canary  the same script on an object that allocates and throws must fail (the check
  #                                can fail)
  #   cli.step_instructions        instructions per control step under callgrind, against the budgets in
  #                                check_step_instructions.sh (docs/timing.md)

  # --- link check: the objects of the TUs called per control step -------------------------------------------
  # Object files are picked out of the existing libraries with generator expressions (no restructuring); the
  # expected count comes from the same file lists, so an object that goes missing fails the test instead of
  # silently shrinking the check.
  set(loop_control_srcs allocation/allocator.cpp lqr/lqr.cpp estimation/estimator.cpp)
  file(GLOB pid_srcs CONFIGURE_DEPENDS RELATIVE "${CMAKE_SOURCE_DIR}/control" "${CMAKE_SOURCE_DIR}/control/pid/*.cpp")
  file(GLOB loop_srcs CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/firmware/loop/*.cpp")
  list(APPEND loop_control_srcs ${pid_srcs})
  # Compiled alone, not in a unity batch: the check reads their own objects, and a batch would hold a config
  # loader's allocations beside them.
  list(TRANSFORM loop_control_srcs PREPEND "${CMAKE_SOURCE_DIR}/control/" OUTPUT_VARIABLE loop_control_paths)
  set_source_files_properties(${loop_control_paths} DIRECTORY "${CMAKE_SOURCE_DIR}/control"
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  set_source_files_properties(${loop_srcs} DIRECTORY "${CMAKE_SOURCE_DIR}/firmware"
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  list(LENGTH loop_control_srcs n_control)
  list(LENGTH loop_srcs n_loop)
  math(EXPR n_expected "${n_control} + ${n_loop}")
  list(TRANSFORM loop_control_srcs REPLACE "\\." "\\\\.")
  list(JOIN loop_control_srcs "|" control_regex)
  # (Ninja's object paths read "<target>.dir/./<source>.o", make's "<target>.dir/<source>.o".)
  set(control_objs "$<FILTER:$<TARGET_OBJECTS:rov_control>,INCLUDE,rov_control\\.dir/(\\./)?(${control_regex})\\.o$>")
  set(loop_objs
      "$<FILTER:$<TARGET_OBJECTS:rov_vehicle_core>,INCLUDE,rov_vehicle_core\\.dir/(\\./)?loop/[^/]+\\.cpp\\.o$>")
  add_test(NAME cli.no_alloc_symbols
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_no_alloc_symbols.sh" "${CMAKE_NM}" ${n_expected}
                   ${control_objs} ${loop_objs}
           COMMAND_EXPAND_LISTS)
  set_tests_properties(cli.no_alloc_symbols PROPERTIES LABELS cli)

  # The canary: an object that calls operator new and throws; the script must exit 1 and name both.
  add_library(rov_alloc_canary OBJECT alloc_canary.cpp)
  target_link_libraries(rov_alloc_canary PRIVATE rov_root)
  add_test(NAME cli.no_alloc_symbols.canary
           COMMAND bash -c [[out=$("$@")
                            rc=$?
                            printf '%s\nexit %d\n' "$out" $rc
                            [ $rc -eq 1 ] && grep -q "FORBIDDEN.*operator new" <<<"$out" &&
                            grep -q "FORBIDDEN.*__cxa_throw" <<<"$out"]]
                   canary "${CMAKE_CURRENT_SOURCE_DIR}/check_no_alloc_symbols.sh" "${CMAKE_NM}" 1
                   "$<TARGET_OBJECTS:rov_alloc_canary>"
           COMMAND_EXPAND_LISTS)
  set_tests_properties(cli.no_alloc_symbols.canary PROPERTIES LABELS cli)

  # --- the flight program's symbols --------------------------------------------------------------------------
  # cli.flight_symbols: rov-fw holds no simulator, scenario, scoreboard, CARE/design or allocation-counter code and
  # defines no malloc/free/operator new; its canary (a program that links those) must fail the same check.
  # A static binary carries glibc's malloc, a sanitizer build its runtime's: there the counter's own symbols are the
  # evidence (ROV_NO_MALLOC_HOOK / ROV_SANITIZED keep the counter from replacing malloc).
  if(ROV_STATIC OR ROV_SANITIZE)
    set(runtime_malloc --runtime-malloc)
    set(expect_malloc 0)
  else()
    set(runtime_malloc)
    set(expect_malloc 1)
  endif()
  add_test(NAME cli.flight_symbols
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_flight_symbols.sh" "${CMAKE_NM}" "$<TARGET_FILE:rov-fw>"
                   ${runtime_malloc})
  set_tests_properties(cli.flight_symbols PROPERTIES LABELS cli)
  add_executable(rov-flight-symbols-canary flight_symbols_canary.cpp)
  target_link_libraries(rov-flight-symbols-canary PRIVATE rov_root rov_design rov_host_sim rov_alloc_counter)
  add_test(NAME cli.flight_symbols.canary
           COMMAND bash -c [[expect_malloc=$1
                            shift
                            out=$("$@")
                            rc=$?
                            printf '%s\nexit %d\n' "$out" $rc
                            [ $rc -eq 1 ] && grep -q "FORBIDDEN.*control::solve_care" <<<"$out" &&
                            grep -q "FORBIDDEN.*host_sim::World" <<<"$out" &&
                            grep -q "FORBIDDEN.*firmware::alloc::" <<<"$out" &&
                            { [ "$expect_malloc" = 0 ] || grep -q "FORBIDDEN defines malloc" <<<"$out"; }]]
                   canary ${expect_malloc} "${CMAKE_CURRENT_SOURCE_DIR}/check_flight_symbols.sh" "${CMAKE_NM}"
                   "$<TARGET_FILE:rov-flight-symbols-canary>" ${runtime_malloc})
  set_tests_properties(cli.flight_symbols.canary PROPERTIES LABELS cli)

  # --- instruction budget under callgrind --------------------------------------------------------------------
  # Host builds only: valgrind runs host binaries (not aarch64 ones under qemu), the budgets are for optimised
  # code (RelWithDebInfo/Release) and valgrind does not run AddressSanitizer binaries.
  add_executable(rov-step-instructions step_instructions_main.cpp)
  target_link_libraries(rov-step-instructions PRIVATE rov_test_support rov_firmware)
  set_target_properties(rov-step-instructions PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
  if(NOT CMAKE_CROSSCOMPILING AND NOT ROV_SANITIZE AND CMAKE_BUILD_TYPE MATCHES "^(RelWithDebInfo|Release)$")
    find_program(ROV_VALGRIND valgrind)
    add_test(NAME cli.step_instructions
             COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_step_instructions.sh" "${ROV_VALGRIND}"
                     "$<TARGET_FILE:rov-step-instructions>")
    # 77: valgrind is not installed.
    set_tests_properties(cli.step_instructions PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 600)
  endif()

endif()

if(ROV_TESTS_REST)
  # --- topside links end to end (real time, loopback) ---------------------------------------------------------
  # cli.command_channel_e2e: rov-sim --realtime --command-port 0 with a Python topside: heartbeat, arm, set-point,
  # then silence → link-loss hold, then surface (about 13 s).
  if(NOT CMAKE_CROSSCOMPILING)
    find_package(Python3 COMPONENTS Interpreter)
    if(Python3_Interpreter_FOUND)
      add_test(NAME cli.command_channel_e2e
               COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/command_channel_e2e.py $<TARGET_FILE:rov-sim>
                       ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/cli_command_channel_e2e)
      set_tests_properties(cli.command_channel_e2e PROPERTIES LABELS "cli;realtime" TIMEOUT 60)
      # cli.rov_sim_outputs: --out refused before flying, a full disk, a diverged plant, SIGINT, a quoted path.
      add_test(NAME cli.rov_sim_outputs
               COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/rov_sim_outputs.py $<TARGET_FILE:rov-sim>
                       ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/cli_rov_sim_outputs $<IF:$<BOOL:${ROV_SANITIZE}>,sanitized,full>)
      set_tests_properties(cli.rov_sim_outputs PROPERTIES LABELS "cli;realtime" TIMEOUT 120)
    endif()
  endif()

  # node-mavlink (npm, pinned with the mappings it reads, installed once into the build tree by the fixture
  # cli.npm_node_mavlink) is the independent MAVLink implementation of these tests:
  # - cli.mavlink_dialect_table: firmware/link/mavlink_dialect.inc is what the pinned mappings give;
  # - cli.mavlink_e2e: a ground station on loopback against rov-sim --realtime --mavlink-port 0: heartbeat,
  #   depth_hold, arm, MANUAL_CONTROL dive, decoded HEARTBEAT/ATTITUDE/SCALED_PRESSURE, silence → link-loss
  #   STATUSTEXT (about 12 s);
  # - cli.mavlink_burst_e2e: bursts of every common.xml/ardupilotmega.xml message node-mavlink serialises, then a
  #   DISARM: its COMMAND_ACK latency.
  if(NOT CMAKE_CROSSCOMPILING)
    find_program(ROV_NODE node)
    find_program(ROV_NPM npm)
    if(ROV_NODE AND ROV_NPM)
      set(npm_dir ${CMAKE_BINARY_DIR}/npm)
      add_test(NAME cli.npm_node_mavlink
               COMMAND bash -c [[set -e
                                mkdir -p "$1"
                                if ! grep -qs '"version": "2.3.0"' "$1/node_modules/node-mavlink/package.json" ||
                                   ! grep -qs '"version": "1.0.21-20250824-1"' "$1/node_modules/mavlink-mappings/package.json"; then
                                  "$2" install --prefix "$1" --no-audit --no-fund --no-save node-mavlink@2.3.0 \
                                    mavlink-mappings@1.0.21-20250824-1 >/dev/null
                                fi]]
                       npm_node_mavlink ${npm_dir} ${ROV_NPM})
      set_tests_properties(cli.npm_node_mavlink PROPERTIES FIXTURES_SETUP node_mavlink TIMEOUT 300)
      add_test(NAME cli.mavlink_dialect_table
               COMMAND bash -c [[cd "$1" && exec "$2" "$3" --check "$4"]] mavlink_dialect_table ${npm_dir} ${ROV_NODE}
                       ${CMAKE_SOURCE_DIR}/firmware/link/mavlink_dialect.mjs ${CMAKE_SOURCE_DIR}/firmware/link/mavlink_dialect.inc)
      set_tests_properties(cli.mavlink_dialect_table PROPERTIES LABELS "cli" FIXTURES_REQUIRED node_mavlink TIMEOUT 60)
      foreach(t IN ITEMS mavlink_e2e mavlink_burst_e2e mavlink_connect_e2e)
        add_test(NAME cli.${t}
                 COMMAND bash -c [[cd "$1" && exec "$2" "$3" "$4" "$5" "$6"]] ${t} ${npm_dir} ${ROV_NODE}
                         ${CMAKE_CURRENT_SOURCE_DIR}/${t}.mjs $<TARGET_FILE:rov-sim> ${CMAKE_SOURCE_DIR}
                         ${CMAKE_BINARY_DIR}/cli_${t})
        set_tests_properties(cli.${t} PROPERTIES LABELS "cli;realtime" FIXTURES_REQUIRED node_mavlink TIMEOUT 120)
      endforeach()
      # The ground-station soak, 30 s here; the 10-minute run is `tests/cli/soak.sh` (docs/pilot.md, "Soak").
      add_test(NAME cli.mavlink_soak_short
               COMMAND bash -c [[cd "$1" && exec "$2" "$3" "$4" "$5" "$6" 30]] mavlink_soak ${npm_dir} ${ROV_NODE}
                       ${CMAKE_CURRENT_SOURCE_DIR}/mavlink_soak.mjs $<TARGET_FILE:rov-sim> ${CMAKE_SOURCE_DIR}
                       ${CMAKE_BINARY_DIR}/cli_mavlink_soak)
      set_tests_properties(cli.mavlink_soak_short PROPERTIES LABELS "cli;realtime" FIXTURES_REQUIRED node_mavlink
                           TIMEOUT 120)
    else()
      message(WARNING "node or npm not found: the MAVLink tests against node-mavlink are not registered")
    endif()
  endif()

endif()

if(ROV_TESTS_OPTIMISED)
  # The Debian packages of this build (firmware/packaging/packaging.cmake) installed by dpkg into an empty root; the installed
  # rov-fw --check-config and rov-sim's default mission run from it (under qemu in the cross builds).
  find_program(ROV_DPKG dpkg)
  if(ROV_DPKG AND CPACK_DEBIAN_PACKAGE_ARCHITECTURE)
    add_test(NAME cli.package_install
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR}
                     ${CPACK_DEBIAN_PACKAGE_ARCHITECTURE} ${CMAKE_BINARY_DIR}/cli_package ${CMAKE_CROSSCOMPILING_EMULATOR})
    set_tests_properties(cli.package_install PROPERTIES LABELS cli TIMEOUT 300)
  endif()
endif()
