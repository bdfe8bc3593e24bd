stewart_add_gtest(stewart_motion_test
  SOURCES motion_test.cpp
  LIBS stewart::runtime stewart::daemon stewart::sim)
# The safety chain ([safety]): every input role in the states it can change in.
stewart_add_gtest(stewart_safety_test
  SOURCES safety_test.cpp
  LIBS stewart::runtime stewart::daemon stewart::sim)
# The following-error and oscillation monitors on synthetic signals.
stewart_add_gtest(stewart_monitors_test
  SOURCES monitors_test.cpp
  LIBS stewart::runtime stewart::daemon stewart::sim)
# The runtime on the simulated plant: scripted runs of tens of simulated seconds.
stewart_add_gtest(stewart_runtime_test
  SOURCES runtime_test.cpp refusal_timing_test.cpp
  LIBS stewart::runtime stewart::daemon stewart::sim
  LABELS slow)
stewart_add_gtest(stewart_runtime_alloc_test
  SOURCES alloc_test.cpp
  LIBS stewart::runtime stewart::daemon stewart::sim
  LABELS slow)
target_include_directories(stewart_runtime_alloc_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# Commands posted from several threads against the loop (also under TSan).
stewart_add_gtest(stewart_runtime_commands_test
  SOURCES commands_test.cpp
  LIBS stewart::runtime stewart::daemon stewart::sim
  LABELS threads)
set_property(GLOBAL APPEND PROPERTY STEWART_THREADS_TARGETS stewart_runtime_commands_test)
# The computed gain margin against the simulated plant (~10 s).
stewart_add_gtest(stewart_margin_validation_test
  SOURCES margin_validation_test.cpp
  LIBS stewart::runtime stewart::daemon stewart::sim
  LABELS slow)
target_compile_definitions(stewart_margin_validation_test PRIVATE
  STEWARTD_CONFIG="${PROJECT_SOURCE_DIR}/firmware/config/stewartd.toml")

# One cycle of the runtime alone (a stand-in plant that follows perfectly).
if(STEWART_BUILD_BENCHMARKS)
  add_executable(stewart-runtime-bench runtime_bench.cpp)
  target_link_libraries(stewart-runtime-bench PRIVATE stewart::runtime benchmark::benchmark)
  stewart_warnings(stewart-runtime-bench)
endif()
