# Toolchain of the native motion-base PC (x86_64 Debian 12, plain GCC).
# It only pins the compiler, so a CC/CXX from the environment (clang, ccache
# wrappers) cannot silently change what CI and the target build with.
# CMAKE_SYSTEM_NAME is deliberately not set: setting it would make CMake treat
# this as a cross build (CMAKE_CROSSCOMPILING) and take the aarch64-style
# dependency path in cmake/StewartDependencies.cmake.
set(CMAKE_C_COMPILER x86_64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER x86_64-linux-gnu-g++)
