# Real-time area of the runtime: monotonic clock, process real-time set-up,
# latency measurement, systemd and /dev/watchdog watchdogs.
list(APPEND STEWART_RUNTIME_SOURCES
  src/rt/monotonic.cpp
  src/rt/realtime.cpp
  src/rt/latency.cpp
  src/rt/process_watchdog.cpp)

# libsystemd (sd_notify) is optional: the aarch64 cross build has none, and
# host pkg-config would hand it the x86_64 library. Without it SystemdNotifier
# compiles to a no-op (SystemdNotifier::available() is false).
set(_stewart_systemd OFF)
if(NOT CMAKE_CROSSCOMPILING)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(SYSTEMD QUIET IMPORTED_TARGET GLOBAL libsystemd)
    if(TARGET PkgConfig::SYSTEMD)
      set(_stewart_systemd ON)
    endif()
  endif()
endif()
if(_stewart_systemd)
  list(APPEND STEWART_RUNTIME_LINK PkgConfig::SYSTEMD)
  set_source_files_properties(src/rt/process_watchdog.cpp PROPERTIES COMPILE_DEFINITIONS STEWART_HAVE_SYSTEMD=1)
  message(STATUS "stewart_runtime: libsystemd ${SYSTEMD_VERSION} found, sd_notify enabled")
else()
  message(STATUS "stewart_runtime: libsystemd not used (cross build or not found): SystemdNotifier is a no-op")
endif()
unset(_stewart_systemd)
