# Stewart platform motion-base controller firmware.
# Layout (docs/architecture.md): hal/ (interfaces), firmware/ (common, model,
# config, control, runtime, host; stewartd, the composition root, and the
# programs), sim_hal/ (simulated plant backend), drivers/ (CAN servo-drive
# backend), tests/ (unit, integration tests and benchmarks).
cmake_minimum_required(VERSION 3.25)
project(stewart VERSION 0.1.0 DESCRIPTION "Stewart platform motion-base controller" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(STEWART_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(STEWART_BUILD_TESTS "Build the tests" ON)
option(STEWART_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(STEWART_BUILD_TOOLS "Build the command-line programs" ON)
option(STEWART_WITH_CAN "Build the CAN servo-drive backend (drivers/) and stewart-drive-sim" ON)
if(STEWART_WITH_CAN AND NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/drivers/CMakeLists.txt)
  message(FATAL_ERROR "STEWART_WITH_CAN is ON but ${CMAKE_CURRENT_SOURCE_DIR}/drivers/ is missing; "
                      "restore it, or configure with -DSTEWART_WITH_CAN=OFF (stewartd then has the sim backend only)")
endif()

# ccache (Debian's package, installed by tools/deps) when it is there: paths
# relative to the source tree and no hashed build directory, so two checkouts
# (git worktrees, CI clones) share their cached objects.
option(STEWART_CCACHE "Compile through ccache when it is installed" ON)
if(STEWART_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(STEWART_CCACHE_PROGRAM ccache)
  if(STEWART_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_CURRENT_SOURCE_DIR} CCACHE_NOHASHDIR=true
        ${STEWART_CCACHE_PROGRAM})
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StewartWarnings)
include(StewartNativePackage)
include(StewartDependencies)
include(StewartTesting)

if(STEWART_BUILD_TESTS)
  include(CTest)
  enable_testing()
endif()

# Layers bottom up; a folder uses only the ones added before it.
add_subdirectory(hal)
add_subdirectory(firmware)
add_subdirectory(sim_hal)
if(STEWART_WITH_CAN)
  add_subdirectory(drivers)
endif()
# The composition root and the programs that join the runtime to the backends.
add_subdirectory(firmware/stewartd)
add_subdirectory(firmware/sweep)
add_subdirectory(firmware/qualify)
add_subdirectory(firmware/stewartctl)
add_subdirectory(firmware/apps)
# Install rules and the Debian packages of every role.
include(firmware/stewartd/packaging/install.cmake)

if(STEWART_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# stewart-selected-tests: the libraries and the binaries of the registered
# tests (see cmake/StewartTesting.cmake); the asan and aarch64 presets build it.
if(STEWART_BUILD_TESTS)
  stewart_add_selected_tests_target()
endif()
