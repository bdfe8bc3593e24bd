# stewart_runtime, stewartd's library: the state machine, the loop, limits,
# watchdogs, the log ring and writer, real-time setup, and the loader of the
# runtime's own configuration tables. It uses hal, model, control, trajectory
# and the configuration layer, never a backend (sim_hal/, drivers/): the
# composition root, firmware/stewartd, joins them (tests/architecture checks).
add_library(stewart_runtime STATIC
  src/names.cpp
  # log: the SPSC log ring, the CSV log writer thread, the terminal status line
  src/log/log_ring.cpp
  src/log/log_writer.cpp
  src/log/status_line.cpp
  # rt: process real-time set-up, latency measurement,
  # systemd and /dev/watchdog watchdogs
  src/rt/realtime.cpp
  src/rt/latency.cpp
  src/rt/process_watchdog.cpp
  # config: the runtime's tables, their checks and describe()
  src/config/config_loader.cpp
  src/config/describe.cpp
  src/config/host_config.cpp
  src/config/output_format.cpp
  # core: the state machine, motion paths, monitors, the loop
  src/core/motion.cpp
  src/core/safety.cpp
  src/core/brake_test.cpp
  src/core/identification_record.cpp
  src/config/safety_config.cpp
  src/core/runtime.cpp
  src/core/loop.cpp
  src/core/monitors.cpp)
add_library(stewart::runtime ALIAS stewart_runtime)
target_include_directories(stewart_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_runtime PUBLIC stewart::model stewart::hal stewart::control stewart::trajectory stewart::cueing stewart::config
                      Threads::Threads)
stewart_warnings(stewart_runtime)

# libsystemd (sd_notify): pkg-config's in a native build; in the aarch64 cross
# build Debian's arm64 one (libsystemd-dev:arm64, multiarch), since the host's
# pkg-config would hand over the x86_64 library. Without it SystemdNotifier
# compiles to a no-op (SystemdNotifier::available() is false), and a
# Type=notify unit would never see READY=1.
stewart_native_package(SYSTEMD libsystemd)
stewart_multiarch_library(SYSTEMD systemd)
if(SYSTEMD_USABLE OR SYSTEMD_MULTIARCH)
  if(SYSTEMD_USABLE)
    target_link_libraries(stewart_runtime PUBLIC PkgConfig::SYSTEMD)
  else()
    target_link_libraries(stewart_runtime PUBLIC stewart_multiarch::SYSTEMD)
    set(SYSTEMD_VERSION "for ${STEWART_TARGET_MULTIARCH}")
  endif()
  set_source_files_properties(src/rt/process_watchdog.cpp PROPERTIES COMPILE_DEFINITIONS STEWART_HAVE_SYSTEMD=1)
  message(STATUS "stewart_runtime: libsystemd ${SYSTEMD_VERSION} found, sd_notify enabled")
else()
  message(STATUS "stewart_runtime: libsystemd not used (cross build or not found): SystemdNotifier is a no-op")
endif()
unset(_stewart_systemd)
