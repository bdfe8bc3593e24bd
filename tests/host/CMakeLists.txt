# The host interface: wire format, replay window, receive-path filter,
# interpolation (core, no crypto: builds for every target); HMAC-SHA256
# against RFC 4231, the hostile flood through the authenticated receive path
# and the loop side's allocations (need stewart_host, i.e. libcrypto for the
# target); stewartctl against stewartd over loopback (integration).
stewart_add_gtest(stewart_host_core_test
  SOURCES packet_test.cpp replay_test.cpp interpolator_test.cpp moog_test.cpp output_string_test.cpp
  LIBS stewart::host_core)
if(TARGET stewart_host)
  stewart_add_gtest(stewart_host_test
    SOURCES hmac_test.cpp receive_test.cpp
    LIBS stewart::host stewart::daemon stewart::sim)
  target_compile_definitions(stewart_host_test PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
  # Its own program: it counts allocations too (tests/support/alloc_counter.hpp, one per program).
  stewart_add_gtest(stewart_host_string_test
    SOURCES string_filter_test.cpp
    LIBS stewart::host stewart::daemon stewart::sim)
  target_compile_definitions(stewart_host_string_test PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
  # A stop in the middle of 10 000 setpoints, on each protocol's real port
  # (UDP; the string protocol also on a pty), into a runtime on the
  # simulated plant: taken within two cycles, every time; also while a
  # string host floods faster than the receiver reads (command_flood_test.cpp).
  # Wall clock: ~6 s (idle), ~11 s beside a build.
  stewart_add_gtest(stewart_host_flood_test
    SOURCES command_flood_test.cpp
    LIBS stewart::host stewart::daemon stewart::sim
    LABELS integration-threads)
  target_compile_definitions(stewart_host_flood_test PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
  set_property(GLOBAL APPEND PROPERTY STEWART_THREADS_TARGETS stewart_host_flood_test)  # also under TSan
endif()
if(TARGET stewartd AND TARGET stewartctl)
  stewart_add_gtest(stewart_host_integration_test
    SOURCES host_integration_test.cpp
    LIBS stewart::model
    LABELS integration)
  target_compile_definitions(stewart_host_integration_test PRIVATE
    STEWARTD="$<TARGET_FILE:stewartd>"
    STEWARTCTL="$<TARGET_FILE:stewartctl>"
    STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
  add_dependencies(stewart_host_integration_test stewartd stewartctl)  # the programs it runs
endif()

# stewartd in Moog 6DOF2000E mode driven by a Python host written from the
# documented layout alone: engage, a 60 Hz DOF stream, a frame outside the
# envelope (0x0200), an unknown word (0x0100), DISABLE as an operator stop
# shown in the fault word and machine state, RESET, SIGTERM
# (moog_host_test.py). Wall clock: ~25 s.
find_package(Python3 COMPONENTS Interpreter)
if(TARGET stewartd AND Python3_FOUND)
  add_test(NAME host.moog
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/moog_host_test.py
      --stewartd $<TARGET_FILE:stewartd> --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/moog_host)
  set_tests_properties(host.moog PROPERTIES LABELS "integration" TIMEOUT 180)
endif()

# stewartctl --protocol moog as the host of stewartd in Moog mode: mda runway
# through the on-board washout (the surge and pitch stewart-washout gives),
# status, stop (E-stop bit, fault states), reset (moog_stewartctl_test.py).
# Wall clock: ~25 s.
if(TARGET stewartd AND TARGET stewartctl AND Python3_FOUND)
  add_test(NAME host.moog_stewartctl
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/moog_stewartctl_test.py
      --stewartd $<TARGET_FILE:stewartd> --stewartctl $<TARGET_FILE:stewartctl>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml --out ${CMAKE_CURRENT_BINARY_DIR}/moog_stewartctl)
  set_tests_properties(host.moog_stewartctl PROPERTIES LABELS "integration" TIMEOUT 240)
endif()

# stewartd driven by hobby hosts' output strings: stewartctl --protocol
# string over UDP engaging on the first frame; a Python host on a
# pseudo-terminal (decimal text) engaged by an operator, with the stewart
# protocol's stream rejected while it drives; stewartctl --device writing a
# pty (string_host_test.py). Wall clock: ~45 s.
if(TARGET stewartd AND TARGET stewartctl AND Python3_FOUND)
  add_test(NAME host.string
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/string_host_test.py
      --stewartd $<TARGET_FILE:stewartd> --stewartctl $<TARGET_FILE:stewartctl>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml --out ${CMAKE_CURRENT_BINARY_DIR}/string_host)
  set_tests_properties(host.string PROPERTIES LABELS "integration" TIMEOUT 240)
endif()
