# Run one command line and check its exit status, that stdout is JSON with the given top-level keys, and/or that
# stderr contains a fragment. Invoked by ctest: cmake -DCMD=a;b;c -DRC=0 [-DKEYS=k1;k2] [-DERR=text] -P run_check.cmake
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                WORKING_DIRECTORY "${WORKDIR}")
if(NOT rc EQUAL RC)
  message(FATAL_ERROR "exit status ${rc}, expected ${RC}\nstdout: ${out}\nstderr: ${err}")
endif()
foreach(k IN LISTS KEYS)
  string(JSON v ERROR_VARIABLE jerr GET "${out}" "${k}")
  if(jerr)
    message(FATAL_ERROR "stdout has no JSON key '${k}': ${jerr}\nstdout: ${out}")
  endif()
endforeach()
if(DEFINED ERR)
  string(FIND "${err}" "${ERR}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "stderr does not contain '${ERR}'\nstderr: ${err}")
  endif()
endif()
