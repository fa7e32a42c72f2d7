# Cross toolchain for the ROV's onboard computer on a 64-bit OS: Raspberry Pi 4 (Cortex-A72) or Pi 5 (Cortex-A76).
# Debian packages: g++-aarch64-linux-gnu (compiler + target glibc in /usr/aarch64-linux-gnu), qemu-user (tests).
#
#   cmake --preset rpi-aarch64                       # Pi 4 (default -mcpu=cortex-a72)
#   cmake --preset rpi-aarch64 -DROV_CPU=cortex-a76  # Pi 5
#
# ROV_CPU is the -mcpu value; cortex-a72 is the default because its code also runs on the A76 (both Armv8-A
# with NEON), so one binary covers both boards; the A76 build schedules for that core (Armv8.2-A, dot product).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(ROV_TARGET_TRIPLE aarch64-linux-gnu)
set(ROV_CPU "cortex-a72" CACHE STRING "-mcpu for the target: cortex-a72 (Pi 4, default) or cortex-a76 (Pi 5)")
# try_compile projects re-read this file; hand them the same CPU.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ROV_CPU)

set(CMAKE_C_COMPILER ${ROV_TARGET_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${ROV_TARGET_TRIPLE}-g++)
set(CMAKE_C_FLAGS_INIT "-mcpu=${ROV_CPU}")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=${ROV_CPU}")

# Look for libraries and headers only in the target's sysroot; programs (nm, python3, valgrind) on the host.
set(CMAKE_FIND_ROOT_PATH /usr/${ROV_TARGET_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Plain `ctest` runs the target's executables (tests, gtest discovery) under user-mode qemu; -L points its
# dynamic loader at the target's glibc and libstdc++.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/${ROV_TARGET_TRIPLE})
