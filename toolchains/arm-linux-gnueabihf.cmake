# Cross toolchain for the ROV's onboard computer on a 32-bit OS (Raspberry Pi OS armhf on a Pi 4 / Pi 5).
# Debian packages: g++-arm-linux-gnueabihf (compiler + target glibc in /usr/arm-linux-gnueabihf), qemu-user.
#
#   cmake --preset rpi-armhf                       # Pi 4 (default -mcpu=cortex-a72)
#   cmake --preset rpi-armhf -DROV_CPU=cortex-a76  # Pi 5
#
# ROV_CPU is the -mcpu value (cortex-a72 default: runs on both boards). The FPU is VFPv4/NEON of the A72/A76
# (-mfpu=neon-fp-armv8) with the hard-float ABI, as Debian's armhf port expects.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(ROV_TARGET_TRIPLE arm-linux-gnueabihf)
set(ROV_CPU "cortex-a72" CACHE STRING "-mcpu for the target: cortex-a72 (Pi 4, default) or cortex-a76 (Pi 5)")
# try_compile projects re-read this file; hand them the same CPU.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ROV_CPU)

set(CMAKE_C_COMPILER ${ROV_TARGET_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${ROV_TARGET_TRIPLE}-g++)
set(CMAKE_C_FLAGS_INIT "-mcpu=${ROV_CPU} -mfpu=neon-fp-armv8 -mfloat-abi=hard")
# -Wno-psabi: GCC's note "parameter passing for argument of type ... changed in GCC 7.1" (structs such as
# std::span<hal::CanFrame, 8> passed by value on the AAPCS) concerns linking with code built by GCC < 7.1; every
# object and library of the target here is built by the same GCC 12 (Debian's armhf port), so it is noise.
set(CMAKE_CXX_FLAGS_INIT "-mcpu=${ROV_CPU} -mfpu=neon-fp-armv8 -mfloat-abi=hard -Wno-psabi")

set(CMAKE_FIND_ROOT_PATH /usr/${ROV_TARGET_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -L /usr/${ROV_TARGET_TRIPLE})
