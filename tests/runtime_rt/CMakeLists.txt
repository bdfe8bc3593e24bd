# Tests of the runtime's real-time area: monotonic clock, real-time set-up,
# latency measurement, systemd notifier and /dev/watchdog device.
stewart_add_gtest(runtime_rt_test
  SOURCES monotonic_test.cpp realtime_test.cpp latency_test.cpp process_watchdog_test.cpp
  LIBS stewart::runtime)
target_include_directories(runtime_rt_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)

# A standalone caller of measure_latency (what stewartd --measure-latency
# prints), run once at 1 kHz for 200 cycles: its one line must parse.
add_executable(stewart-latency-probe latency_probe.cpp)
target_link_libraries(stewart-latency-probe PRIVATE stewart::runtime)
stewart_warnings(stewart-latency-probe)
add_test(NAME runtime_rt.latency_probe COMMAND stewart-latency-probe 1000 200 0)
set_tests_properties(runtime_rt.latency_probe PROPERTIES
  LABELS unit
  PASS_REGULAR_EXPRESSION "latency_us min=[0-9]+\\.[0-9] avg=[0-9]+\\.[0-9] p99=[0-9]+\\.[0-9] max=[0-9]+\\.[0-9]\n"
  FAIL_REGULAR_EXPRESSION "error=")
