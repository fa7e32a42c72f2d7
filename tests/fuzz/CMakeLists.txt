# libFuzzer targets for rovctl's hostile-input parsers (docs/fuzzing.md), built one of two ways:
# - in the ASan+UBSan build (clang, `-DROV_FUZZ=ON`, CI's preset ci-asan): the parsers' sources below get the
#   coverage instrumentation (and their assertions back) in the main libraries, and the targets link those
#   libraries, so the fuzzers share every object with the sanitizer suite;
# - as a project of its own (only the parsers built, for long runs while a parser changes):
#     cmake -S tests/fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++   (or tests/fuzz/run.sh build/fuzz SECONDS)
# ctest runs every target for ROV_FUZZ_SECONDS (tests fuzz.<target>, label "fuzz").
cmake_minimum_required(VERSION 3.25)
get_filename_component(ROV_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(ROV_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz.<target> test runs its fuzzer")

# The parsers under test and what they call (a link error in the project of its own means a loader gained a
# dependency: add its .cpp).
set(parser_srcs
    control/allocation/allocator.cpp control/allocation/allocator_setup.cpp control/model/model.cpp
    control/model/kinematics.cpp firmware/link/command_parser.cpp firmware/link/mavlink_codec.cpp
    firmware/link/mavlink_messages.cpp firmware/loop/flight_mode.cpp firmware/loop/envelope.cpp
    drivers/dvl_a50/a50_protocol.cpp firmware/flightlog/log_reader.cpp
    drivers/dronecan/codec.cpp drivers/dronecan/transport.cpp drivers/dronecan/node_table.cpp
    drivers/dronecan/node_allocator.cpp drivers/dronecan/esc.cpp
    drivers/esc_pwm/esc_pwm.cpp drivers/ads1115/ads1115.cpp control/thrusters/t200.cpp control/power/battery.cpp)
list(TRANSFORM parser_srcs PREPEND "${ROV_ROOT}/")
file(GLOB configio_srcs CONFIGURE_DEPENDS "${ROV_ROOT}/firmware/configio/*.cpp")  # every loader
list(APPEND parser_srcs ${configio_srcs})
set(ROV_FUZZ_TARGETS config scenario command_parser dvl_a50 dronecan mavlink log_reader)
# Largest input per target: a little above the biggest real file of its kind.
set(max_len_config 32768)  # lqi_default_gains.toml is 30 kB
set(max_len_scenario 16384)
set(max_len_command_parser 2048)
set(max_len_dvl_a50 8192)
set(max_len_dronecan 4096)
set(max_len_mavlink 4096)
set(max_len_log_reader 16384)  # a header (~5 kB) and a few blocks

# Whether this clang links -fsanitize=fuzzer (a compiler without libFuzzer gets no targets, with a warning).
function(rov_check_libfuzzer out)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer,address,undefined")
  set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=fuzzer,address,undefined")
  check_cxx_source_compiles([[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }
]] ROV_HAVE_LIBFUZZER)
  set(${out} ${ROV_HAVE_LIBFUZZER} PARENT_SCOPE)
endfunction()

# One ctest per target: the committed corpus is read only, new inputs go to the build tree.
function(rov_fuzz_tests)
  foreach(t IN LISTS ROV_FUZZ_TARGETS)
    file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/corpus/${t}" "${CMAKE_BINARY_DIR}/artifacts/${t}")
    add_test(NAME fuzz.${t}
             COMMAND fuzz_${t} -max_total_time=${ROV_FUZZ_SECONDS} -max_len=${max_len_${t}} -timeout=10
                     -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=${CMAKE_BINARY_DIR}/artifacts/${t}/
                     "${CMAKE_BINARY_DIR}/corpus/${t}" "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}"
             WORKING_DIRECTORY "${ROV_ROOT}")
    set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT 600
                         ENVIRONMENT "ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1;UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
  endforeach()
endfunction()

if(NOT CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  # Reached through tests/CMakeLists.txt of the main build.
  if(NOT ROV_FUZZ)
    return()
  endif()
  if(NOT ROV_SANITIZE OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROV_FUZZ=ON needs ROV_SANITIZE=ON and clang (CMAKE_CXX_COMPILER = ${CMAKE_CXX_COMPILER})")
  endif()
  rov_check_libfuzzer(have)
  if(NOT have)
    message(FATAL_ERROR "ROV_FUZZ=ON: ${CMAKE_CXX_COMPILER} cannot link -fsanitize=fuzzer (install libclang-rt-*-dev)")
  endif()
  # Coverage for the parsers only (the rest of the suite runs uninstrumented for speed); Eigen's and the
  # project's assertions on in them: an out-of-range index in a loader's matrix code is a finding too. Their own
  # compile options differ from the precompiled header's, so they compile without it.
  set_source_files_properties(${parser_srcs} DIRECTORY "${ROV_ROOT}/control" "${ROV_ROOT}/drivers" "${ROV_ROOT}/firmware"
                              PROPERTIES COMPILE_OPTIONS "-fsanitize=fuzzer-no-link;-UNDEBUG"
                                         SKIP_PRECOMPILE_HEADERS ON)
  foreach(t IN LISTS ROV_FUZZ_TARGETS)
    add_executable(fuzz_${t} "${CMAKE_CURRENT_SOURCE_DIR}/${t}_fuzz.cpp")
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer-no-link -UNDEBUG)
    target_compile_definitions(fuzz_${t} PRIVATE ROV_SOURCE_DIR="${ROV_ROOT}")
    target_link_libraries(fuzz_${t} PRIVATE rov_sim_app rov_design_config rov_flightlog_reader)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests/fuzz")
  endforeach()
  rov_fuzz_tests()
  return()
endif()
project(rovctl_fuzz LANGUAGES CXX)
enable_testing()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Only a clang whose libFuzzer links gets targets; anything else configures to an empty project, so the
# caller sees "no tests" rather than a build error.
rov_check_libfuzzer(have)
if(NOT have)
  message(WARNING "${CMAKE_CXX_COMPILER} cannot link -fsanitize=fuzzer: no fuzz targets (use clang++ with "
                  "libclang-rt-*-dev)")
  return()
endif()

# -O1 -g: the usual libFuzzer trade-off (fast enough, readable stacks). Eigen's assertions stay on (no NDEBUG):
# an out-of-range index in the loaders' matrix code is a finding too.
set(ROV_FUZZ_FLAGS -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all)
add_library(rov_fuzz_flags INTERFACE)
target_compile_options(rov_fuzz_flags INTERFACE ${ROV_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_options(rov_fuzz_flags INTERFACE -fsanitize=fuzzer,address,undefined)
target_include_directories(rov_fuzz_flags INTERFACE "${ROV_ROOT}")
target_include_directories(rov_fuzz_flags SYSTEM INTERFACE /usr/include/eigen3)
target_compile_definitions(rov_fuzz_flags INTERFACE TOML_HEADER_ONLY=0 TOML_EXCEPTIONS=1 EIGEN_MPL2_ONLY
                                                    EIGEN_RUNTIME_NO_MALLOC ROV_SOURCE_DIR="${ROV_ROOT}")

add_library(rov_fuzz_parsers STATIC ${parser_srcs})
target_link_libraries(rov_fuzz_parsers PUBLIC rov_fuzz_flags rov_fuzz_link_only)
# Referenced by the loaders but never reached from a parse (the LQR design, the PCA9685 chip driver): built only
# to link, -O0 without instrumentation (instrumented, the CARE solver alone took over 90 s of CPU to compile).
set(link_only_srcs control/lqr/lqr_design.cpp control/lqr/care.cpp control/lqr/linearize.cpp control/lqr/lqr_stability.cpp
                   drivers/pca9685/pca9685.cpp)
list(TRANSFORM link_only_srcs PREPEND "${ROV_ROOT}/")
add_library(rov_fuzz_link_only STATIC ${link_only_srcs})
target_compile_options(rov_fuzz_link_only PRIVATE -O0 -g0)
target_include_directories(rov_fuzz_link_only PRIVATE "${ROV_ROOT}")
target_include_directories(rov_fuzz_link_only SYSTEM PRIVATE /usr/include/eigen3)
target_compile_definitions(rov_fuzz_link_only PRIVATE EIGEN_MPL2_ONLY EIGEN_RUNTIME_NO_MALLOC)

foreach(t IN LISTS ROV_FUZZ_TARGETS)
  add_executable(fuzz_${t} "${CMAKE_CURRENT_SOURCE_DIR}/${t}_fuzz.cpp")
  target_link_libraries(fuzz_${t} PRIVATE rov_fuzz_parsers)
endforeach()
rov_fuzz_tests()
