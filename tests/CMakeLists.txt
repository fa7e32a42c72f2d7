# GoogleTest suites mirroring the tree. Every *_test.cpp in a folder joins that folder's test binary
# (rov_<folder>_tests), so adding a test never needs an edit here.
if(CMAKE_CROSSCOMPILING)
  # Cross builds compile GoogleTest for the target from Debian's sources.
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
  set(CMAKE_UNITY_BUILD OFF)  # third-party sources as their project builds them
  add_subdirectory(/usr/src/googletest "${CMAKE_BINARY_DIR}/googletest" EXCLUDE_FROM_ALL)
  set(CMAKE_UNITY_BUILD ${ROV_UNITY})
  # Third-party source: at -O3 GCC 12 reports its -Wrestrict false positive (GCC PR 105329/105651) inside
  # gtest.cc's StreamingListener::UrlEncode; not our code to restructure.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(gtest PRIVATE -Wno-restrict)
  endif()
  set(ROV_GTEST_MAIN GTest::gtest_main)
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest_main ALIAS gtest_main)
    add_library(GTest::gtest ALIAS gtest)
  endif()
else()
  find_package(GTest REQUIRED)
  set(ROV_GTEST_MAIN GTest::gtest_main)
endif()
include(GoogleTest)

# Which tests this build folder gets. `all` (the default) is every test. CI runs each x86-64 test once
# (docs/ci.md): `optimised` is what needs the optimised, uninstrumented build (measured time and the full malloc
# hook in tests/timing, the benchmarks, the statically linked VM, valgrind's instruction budgets, the symbol
# checks of the loop's objects and of rov-fw, the packages) and the long simulations (identification, tests/longsim);
# `rest` is every other test (the ASan+UBSan build's).
set(ROV_TEST_SET all CACHE STRING "Tests to build: all, optimised or rest (tests/CMakeLists.txt)")
set_property(CACHE ROV_TEST_SET PROPERTY STRINGS all optimised rest)
if(NOT ROV_TEST_SET MATCHES "^(all|optimised|rest)$")
  message(FATAL_ERROR "ROV_TEST_SET = '${ROV_TEST_SET}': must be one of all, optimised, rest")
endif()
set(ROV_TESTS_OPTIMISED ON)
set(ROV_TESTS_REST ON)
if(ROV_TEST_SET STREQUAL "optimised")
  set(ROV_TESTS_REST OFF)
elseif(ROV_TEST_SET STREQUAL "rest")
  set(ROV_TESTS_OPTIMISED OFF)
endif()

# Shared test helpers (allocation counter, paths; the one unit that compiles std::regex for them).
add_library(rov_test_regex STATIC support/text_regex.cpp)
target_link_libraries(rov_test_regex PUBLIC rov_root)
add_library(rov_test_support INTERFACE)
target_compile_definitions(rov_test_support INTERFACE ROV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                      ROV_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(rov_test_support INTERFACE rov_root rov_test_regex)
# Set by the cross presets (tests run under qemu user-mode): wall-clock budget tests skip themselves when defined
# (instruction counts and results are unaffected by emulation, time is not). See docs/cross-compiling.md.
option(ROV_UNDER_EMULATION "Test binaries run under an emulator (qemu): skip measured-time tests" OFF)
set(ROV_TEST_ENV)
if(ROV_UNDER_EMULATION)
  target_compile_definitions(rov_test_support INTERFACE ROV_UNDER_EMULATION=1)
  set(ROV_TEST_ENV ENVIRONMENT ROV_UNDER_EMULATION=1)  # also for a plain `ctest` without the test preset
endif()

# ONE_PROCESS: the folder's binary runs as one ctest test (all its tests in one process, started first), for
# tests that share an expensive fixture built once per process: the identification flights (two 355 s manoeuvres
# and the scoreboard's identified board) are flown 3 times instead of once per test, 11 times (about 250 s of CPU
# under ASan+UBSan, as much again under qemu).
function(rov_test_folder folder)
  cmake_parse_arguments(ARG "ONE_PROCESS" "" "LINK" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp")
  if(NOT srcs)
    return()
  endif()
  set(name rov_${folder}_tests)
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE rov_test_support ${ARG_LINK} ${ROV_GTEST_MAIN})
  rov_use_pch(${name} test <gtest/gtest.h>)
  # GCC 12 misreports std::string temporaries joined with + (string(n, c) + "\n") under -Warray-bounds,
  # -Wstringop-overflow, -Wstringop-overread and (at -O3, plain Release builds) -Wrestrict (GCC bugs 105329,
  # 105651, 106199); with the precompiled headers they fire in a handful of test sources. Test code only; the
  # libraries keep every warning.
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds -Wno-stringop-overflow
                                             -Wno-stringop-overread -Wno-restrict>)
  if(ROV_STATIC)
    target_link_options(${name} PRIVATE -static)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
  if(ARG_ONE_PROCESS)
    add_test(NAME ${folder}.all COMMAND ${name} WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}")
    set_tests_properties(${folder}.all PROPERTIES LABELS ${folder} COST 10000 ${ROV_TEST_ENV})
  else()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}"
                         PROPERTIES LABELS ${folder} ${ROV_TEST_ENV} DISCOVERY_TIMEOUT 120)
  endif()
endfunction()

if(ROV_TESTS_REST)
  # GCC 12's template instantiation grows faster than linearly with a unit's Eigen code (control/CMakeLists.txt):
  # with the aarch64 GCC the control tests' batch holding these two took 58.0 s of CPU, the two alone and the
  # other six as a batch 44.0 s (docs/ci.md). Clang gains from the batch (62.3 s against 67.1 s under
  # ASan+UBSan).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set_source_files_properties(control/ins_test.cpp control/lqr_design_test.cpp
                                PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
  rov_test_folder(control LINK rov_control rov_design)
  rov_test_folder(host_sim LINK rov_host_sim rov_firmware)
  rov_test_folder(firmware LINK rov_firmware)
  rov_test_folder(drivers LINK rov_drivers rov_firmware)
  rov_test_folder(platform LINK rov_platform rov_firmware)
  rov_test_folder(sim LINK rov_firmware)
  rov_test_folder(flightlog LINK rov_firmware)
endif()
if(ROV_TESTS_OPTIMISED)
  rov_test_folder(timing LINK rov_firmware)
  # The identification flights (docs/ci.md, "Each x86-64 test once"): long simulations whose cost is their
  # simulated time, 84 s of CPU under ASan+UBSan in one process against a few seconds optimised.
  rov_test_folder(ident ONE_PROCESS LINK rov_firmware)
  # Long closed-loop flights whose cost is simulated time (ten minutes of magnetometer heading hold, the report's
  # PID experiments and Ziegler-Nichols runs, a twenty-minute dive on a sagging pack): 119 s of CPU under
  # ASan+UBSan against 3.9 s optimised. The code they fly (loop, plant, drivers on the fake chips, estimator) runs
  # under the sanitizers in the shorter flights of tests/sim and tests/drivers.
  rov_test_folder(longsim LINK rov_firmware)
endif()

# Further test folders with their own CMakeLists (benchmarks, VM, fuzz, tools) join here when present.
foreach(sub IN ITEMS bench vm fuzz cli)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt")
    add_subdirectory(${sub})
  endif()
endforeach()
