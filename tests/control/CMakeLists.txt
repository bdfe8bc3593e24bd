# Tests of the control laws: formulas against hand computations, faults,
# bounds, closed loop against a per-leg mass and (A-S) the full model, and a
# binary that counts heap allocations around the cyclic step.
stewart_add_gtest(control_test
  SOURCES test_proposed.cpp test_pid.cpp test_faults.cpp test_closed_loop.cpp test_adaptive_sync.cpp
  LIBS stewart::control)
# The loop analysis and the derived gains (MIMO margins over the sweep's
# installations: a few seconds natively, minutes under qemu).
stewart_add_gtest(control_tuning_test
  SOURCES test_tuning.cpp
  LIBS stewart::control
  LABELS slow)
# Own binary: it replaces the global operator new/delete.
stewart_add_gtest(control_alloc_test
  SOURCES test_alloc.cpp
  LIBS stewart::control
  LABELS slow)

if(STEWART_BUILD_BENCHMARKS)
  add_executable(stewart-control-bench bench_control.cpp)
  target_link_libraries(stewart-control-bench PRIVATE stewart::control benchmark::benchmark)
  stewart_warnings(stewart-control-bench)
endif()
