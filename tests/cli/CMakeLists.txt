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

set(design $<TARGET_FILE:rov-design>)
set(gains_out ${CMAKE_BINARY_DIR}/cli_lqr_gains.toml)
rov_cli_test(lqr_report_json RC 0
             CMD ${design} lqr --controller firmware/config/lqr_report.toml --weight-n 110 --buoyancy-n 120
                 --no-added-mass --out ${gains_out} --json
             KEYS A B K S open_loop_poles closed_loop_poles designs gains_file)
rov_cli_test(lqi_default_json RC 0
             CMD ${design} lqr --controller firmware/config/lqi_default.toml --out ${gains_out} --json
             KEYS K S closed_loop_poles designs)
rov_cli_test(allocation_json RC 0 CMD ${design} allocation --vehicle firmware/config/bluerov2_heavy.toml --json
             KEYS T K allocation failures not_controllable)
rov_cli_test(lqr_bad_weight RC 2 CMD ${design} lqr --controller firmware/config/lqr_report.toml --weight-n -3
             ERR "--weight-n")
rov_cli_test(lqr_missing_controller RC 2 CMD ${design} lqr ERR "--controller")
rov_cli_test(lqr_not_a_controller RC 2 CMD ${design} lqr --controller firmware/config/bluerov2_heavy.toml
             ERR "lqr")
