# Tests of the control laws and the runtime's control step (friction, hold,
# the output guard): formulas against hand computations, faults,
# bounds, closed loop against a per-leg mass and (A-S) the full model, and a
# binary that counts heap allocations around the cyclic step.
stewart_add_gtest(control_test
  SOURCES proposed_test.cpp pid_test.cpp faults_test.cpp closed_loop_test.cpp adaptive_sync_test.cpp friction_test.cpp hold_test.cpp
    output_test.cpp feedforward_test.cpp payload_test.cpp
  LIBS stewart::control)
# The loop analysis and the derived gains (MIMO margins over the sweep's
# installations: a few seconds natively, minutes under qemu).
stewart_add_gtest(control_tuning_test
  SOURCES tuning_test.cpp
  LIBS stewart::control
  LABELS slow)
# Own binary: it replaces the global operator new/delete.
stewart_add_gtest(control_alloc_test
  SOURCES alloc_test.cpp
  LIBS stewart::control
  LABELS slow)

if(STEWART_BUILD_BENCHMARKS)
  add_executable(stewart-control-bench control_bench.cpp)
  target_link_libraries(stewart-control-bench PRIVATE stewart::control benchmark::benchmark)
  stewart_warnings(stewart-control-bench)
endif()
