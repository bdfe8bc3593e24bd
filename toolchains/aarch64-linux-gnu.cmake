# Cross toolchain for the aarch64 controller board, using Debian 12's
# g++-aarch64-linux-gnu (whose target libraries live in /usr/aarch64-linux-gnu).
# Tests run under qemu-user-static (CMAKE_CROSSCOMPILING_EMULATOR), so ctest
# and gtest_discover_tests(PRE_TEST) work unchanged on the x86_64 build host.
# Host-only header libraries (Eigen, toml++, CLI11) and GoogleTest are provided
# by cmake/StewartDependencies.cmake under if(CMAKE_CROSSCOMPILING).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(STEWART_AARCH64_ROOT /usr/aarch64-linux-gnu)
# Debian's multiarch triplet of the target: libraries that Debian ships for
# arm64 (multiarch packages such as libinih-dev:arm64, see tools/packages.txt)
# live in /usr/lib/${STEWART_TARGET_MULTIARCH}.
set(STEWART_TARGET_MULTIARCH aarch64-linux-gnu)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Libraries and packages come only from the target root: an x86_64 library
# found in /usr/lib would link-fail at best. Programs (qemu, python) are the
# host's. Debian's cross gcc already knows its own include/lib dirs, so no
# --sysroot is needed (and /usr/aarch64-linux-gnu is not a full sysroot).
set(CMAKE_FIND_ROOT_PATH ${STEWART_AARCH64_ROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# -L points qemu's dynamic loader at the target's ld.so and libstdc++.
# LD_LIBRARY_PATH keeps it on the cross root's C and C++ libraries: with
# multiarch arm64 packages installed (libinih-dev:arm64 brings libc6:arm64),
# the loader would otherwise find /lib/aarch64-linux-gnu/libc.so.6 first,
# a libc of another build than the cross root's ld.so (threads then hang).
# After it, Debian's multiarch arm64 libraries the build links
# (libsystemd0:arm64, libssl3:arm64 and what they need).
set(CMAKE_CROSSCOMPILING_EMULATOR
    qemu-aarch64-static;-L;${STEWART_AARCH64_ROOT};-E;LD_LIBRARY_PATH=${STEWART_AARCH64_ROOT}/lib:/usr/lib/${STEWART_TARGET_MULTIARCH})
