cmake_minimum_required(VERSION 3.25)
project(rovctl VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ROV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ROV_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(ROV_SANITIZE "Build with ASan+UBSan" OFF)
option(ROV_STATIC "Link executables statically (VM tests, cross targets)" OFF)
option(ROV_FUZZ "With ROV_SANITIZE and clang: the libFuzzer targets in this build (tests/fuzz)" OFF)

# Header-only third-party libraries from Debian (Eigen 3.4, toml++, CLI11). They live in /usr/include, which a
# cross compiler does not search; expose only these three through a private include folder so host and cross
# builds see the same headers and nothing else of the host's /usr/include.
set(ROV_DEPS_INCLUDE "${CMAKE_BINARY_DIR}/deps_include")
file(MAKE_DIRECTORY "${ROV_DEPS_INCLUDE}")
foreach(dep IN ITEMS "eigen3/Eigen:Eigen" "eigen3/unsupported:unsupported" "toml++:toml++" "CLI:CLI")
  string(REPLACE ":" ";" parts "${dep}")
  list(GET parts 0 src)
  list(GET parts 1 dst)
  if(NOT EXISTS "/usr/include/${src}")
    message(FATAL_ERROR "missing /usr/include/${src}: install libeigen3-dev libtomlplusplus-dev libcli11-dev")
  endif()
  if(NOT EXISTS "${ROV_DEPS_INCLUDE}/${dst}")
    file(CREATE_LINK "/usr/include/${src}" "${ROV_DEPS_INCLUDE}/${dst}" SYMBOLIC)
  endif()
endforeach()

add_library(rov_deps INTERFACE)
target_include_directories(rov_deps SYSTEM INTERFACE "${ROV_DEPS_INCLUDE}")
# EIGEN_RUNTIME_NO_MALLOC: the loop switches Eigen heap use off around each step (asserts in debug builds).
target_compile_definitions(rov_deps INTERFACE TOML_HEADER_ONLY=0 TOML_EXCEPTIONS=1 EIGEN_MPL2_ONLY EIGEN_RUNTIME_NO_MALLOC)

# Warnings on project code only; as errors only where the project controls the compiler: every preset in
# CMakePresets.json (developers, .ci/test) turns ROV_WERROR on. A plain build (`cmake -S . -B b
# -DCMAKE_BUILD_TYPE=Release`, any toolchain) leaves it off: another compiler version or -O3 may warn where the
# presets' GCC 12 at -O2 does not, and that must not stop someone building the firmware.
option(ROV_WERROR "Treat warnings in project code as errors (on in every preset)" OFF)
add_library(rov_warnings INTERFACE)
target_compile_options(rov_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${ROV_WERROR}>:-Werror>)

# GCC collects the garbage of its own heap whenever that heap has grown by a fraction since the last collection.
# With this on it collects only past 2 GB: on control/estimation/ins.cpp 10 % less compile CPU, the process
# peaking at 987 MB against 834 MB (docs/ci.md). On in .ci/test's GCC builds; off by default, for a small board
# compiling with -j4.
option(ROV_GCC_LESS_GC "GCC: collect garbage only past 2 GB of compiler heap (faster, more memory)" OFF)
if(ROV_GCC_LESS_GC)
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:--param=ggc-min-expand=1000>
                      $<$<CXX_COMPILER_ID:GNU>:--param=ggc-min-heapsize=2097152>)
endif()

if(ROV_STATIC)
  # Static glibc links malloc as one object; replacing malloc there would clash, so only operator new is counted.
  add_compile_definitions(ROV_NO_MALLOC_HOOK)
endif()

if(ROV_SANITIZE)
  # float-cast-overflow is not part of GCC's "undefined" group; the fuzzers found one such bug (docs/fuzzing.md).
  # The preset builds at -O1 -g1: full speed is not the point, and it halves the compile time of the Eigen units.
  # GCC 12's -Wmaybe-uninitialized misfires on libstdc++'s <regex>/std::function under sanitizer instrumentation.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=all $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  # For code that must know (GCC defines __SANITIZE_ADDRESS__, clang 14 does not): wall-time budgets skip, the
  # malloc hook steps aside for ASan's.
  add_compile_definitions(ROV_SANITIZED)
endif()

# Project-wide include root: #include "control/model/model.hpp" etc.
add_library(rov_root INTERFACE)
target_include_directories(rov_root INTERFACE "${CMAKE_SOURCE_DIR}")
target_link_libraries(rov_root INTERFACE rov_deps rov_warnings)

# Precompiled headers for the targets with many Eigen-using sources: parsing <Eigen/Dense> (and GoogleTest in the
# test binaries) costs 1.5-3 s of CPU per source. Measured in fresh-clone .ci/test runs on the idle 2-core machine:
# host build + suite 468 -> 400 s, ASan+UBSan build + suite 740 -> 632 s. Only third-party and standard headers go
# in, so no layering rule changes (control/ still sees no hal/). -DROV_PCH=OFF builds without.
# One header is compiled per kind (`lib`: the libraries, `test`: the test binaries, whose header adds GoogleTest)
# and the other targets of that kind reuse it: their flags and definitions are the same, and building the header
# again per target cost 7-8 s of CPU each under GCC (about 100 s of a cross build). A target whose flags drift
# from the owner's fails to build (-Winvalid-pch with -Werror) rather than silently losing the header.
option(ROV_PCH "Precompile the Eigen/standard (and GoogleTest) headers of the larger targets" ON)
function(rov_use_pch target kind)
  if(NOT ROV_PCH)
    return()
  endif()
  get_property(owner GLOBAL PROPERTY ROV_PCH_OWNER_${kind})
  if(owner)
    target_precompile_headers(${target} REUSE_FROM ${owner})
  else()
    target_precompile_headers(${target} PRIVATE <Eigen/Dense> <algorithm> <array> <cmath> <cstdint> <string>
                              <vector> ${ARGN})
    set_property(GLOBAL PROPERTY ROV_PCH_OWNER_${kind} ${target})
  endif()
endfunction()

# Helper: a static library made of every .cpp under a folder (tests and helpers add files without touching
# this file).
function(rov_glob_library name)
  cmake_parse_arguments(ARG "" "" "DIRS;LINK" ${ARGN})
  set(srcs)
  foreach(d IN LISTS ARG_DIRS)
    file(GLOB_RECURSE s CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${d}/*.cpp")
    list(APPEND srcs ${s})
  endforeach()
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_link_libraries(${name} PUBLIC rov_root ${ARG_LINK})
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE rov_root ${ARG_LINK})
  endif()
endfunction()

function(rov_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LINK})
  if(ROV_STATIC)
    target_link_options(${name} PRIVATE -static)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
endfunction()

find_package(Threads REQUIRED)

# Unity builds: the sources of each target are compiled in batches of 8 per unit, so the headers behind the
# precompiled one and the inline and template code they share (Eigen's products, GoogleTest) are compiled once per
# batch instead of once per source. Measured on the aarch64 build (every target, the CI's flags, same hour):
# 654 s of compile CPU against 840 s, 368 s against 423 s of wall on 2 cores (docs/ci.md: why not 16). Names at
# namespace scope, anonymous namespaces included, must then be unique across a target's sources.
# -DROV_UNITY=OFF compiles source by source (a changed source then rebuilds alone).
option(ROV_UNITY "Compile each target's sources in batches (unity build)" ON)
if(ROV_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

add_subdirectory(control)
add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(platform)
add_subdirectory(host_sim)
# The allocation counter (replaces malloc/operator new to count them): test support, also linked by the host
# program, which reports heap allocations after start. Never by the flight program (the symbol check proves it).
add_library(rov_alloc_counter STATIC tests/support/alloc_counter.cpp)
target_link_libraries(rov_alloc_counter PUBLIC rov_root)
add_subdirectory(firmware)
include(firmware/packaging/packaging.cmake)

if(ROV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
