# cli.lqr_writes_only_when_asked: `rov-design lqr` run in an empty folder writes nothing there unless --write
# names a file (as `rov-design zn`); `--write ""` is refused (exit 2).
# Invoked by ctest: cmake -DDESIGN=<rov-design, with its emulator> -DSRC=<source dir> -DDIR=<scratch> -P this file
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
set(args lqr --vehicle "${SRC}/firmware/config/bluerov2_heavy.toml" --controller
         "${SRC}/firmware/config/lqi_default.toml")

function(run_design expect_rc)
  execute_process(COMMAND ${DESIGN} ${args} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                  WORKING_DIRECTORY "${DIR}")
  if(NOT rc EQUAL expect_rc)
    message(FATAL_ERROR "rov-design ${args} ${ARGN}: exit status ${rc}, expected ${expect_rc}\n"
                        "stdout: ${out}\nstderr: ${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()

function(expect_folder_holds)
  file(GLOB found RELATIVE "${DIR}" "${DIR}/*")
  list(SORT found)
  set(expected ${ARGN})
  list(SORT expected)
  if(NOT "${found}" STREQUAL "${expected}")
    message(FATAL_ERROR "${DIR} holds [${found}], expected [${expected}]")
  endif()
endfunction()

# Printing the design (text and --json) leaves the folder empty.
run_design(0)
if(NOT out MATCHES "LQI K =" OR out MATCHES "wrote")
  message(FATAL_ERROR "expected the design printed and no 'wrote' line\nstdout: ${out}")
endif()
run_design(0 --json)
string(JSON gains_file_type TYPE "${out}" gains_file)
if(NOT gains_file_type STREQUAL "NULL")
  message(FATAL_ERROR "--json without --write: gains_file is ${gains_file_type}, expected null")
endif()
expect_folder_holds()

# Asked for: exactly the named files appear.
run_design(0 --write gains.toml --header gains.hpp)
if(NOT out MATCHES "wrote gains.toml")
  message(FATAL_ERROR "no 'wrote gains.toml' line\nstdout: ${out}")
endif()
expect_folder_holds(gains.hpp gains.toml)

# An empty name is refused before anything is designed or written.
file(REMOVE "${DIR}/gains.toml" "${DIR}/gains.hpp")
run_design(2 --write "")
if(NOT err MATCHES "--write")
  message(FATAL_ERROR "--write \"\": stderr does not name the option\nstderr: ${err}")
endif()
expect_folder_holds()
message(STATUS "rov-design lqr wrote nothing without --write, exactly gains.toml and gains.hpp with it")
