# Tests of the log area: ring semantics, a two-thread stress writing a real
# file, the CSV layout, the status line (on a pseudo-terminal), and a binary
# that counts heap allocations around try_push.
# Label `threads` (the writer and status-line threads): the tsan preset runs
# these.
stewart_add_gtest(runtime_log_test
  SOURCES log_ring_test.cpp log_writer_test.cpp status_line_test.cpp
  LIBS stewart::runtime
  LABELS threads)
# Own binary: it replaces the global operator new/delete.
stewart_add_gtest(runtime_log_alloc_test
  SOURCES log_alloc_test.cpp
  LIBS stewart::runtime)

if(STEWART_BUILD_BENCHMARKS)
  # Run: stewart-log-bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
  add_executable(stewart-log-bench log_bench.cpp)
  target_link_libraries(stewart-log-bench PRIVATE stewart::runtime benchmark::benchmark benchmark::benchmark_main)
  stewart_warnings(stewart-log-bench)
endif()
