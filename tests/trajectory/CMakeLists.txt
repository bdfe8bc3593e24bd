# Tests of the reference trajectories (firmware/trajectory).
stewart_add_gtest(trajectory_test
  SOURCES paper_test.cpp sinusoid_test.cpp spline_test.cpp csv_test.cpp
  LIBS stewart::trajectory stewart::model)
target_compile_definitions(trajectory_test PRIVATE
  STEWART_TRAJ_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  STEWART_TRAJ_EXAMPLES="${PROJECT_SOURCE_DIR}/firmware/trajectory/examples")

# Separate binary: it replaces the global operator new to count allocations.
stewart_add_gtest(trajectory_alloc_test
  SOURCES alloc_test.cpp
  LIBS stewart::trajectory stewart::model)
