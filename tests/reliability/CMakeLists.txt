# Reliability: the soak program (stewart-soak, see soak.cpp) and its short CI
# run, and the target the ThreadSanitizer preset builds.
add_executable(stewart-soak soak.cpp)
target_link_libraries(stewart-soak PRIVATE stewart::daemon stewart::sim stewart::trajectory)
target_compile_definitions(stewart-soak PRIVATE
  STEWART_SOAK_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/firmware/config/stewartd.toml")
stewart_warnings(stewart-soak)
# Five simulated minutes with faults and resets (the full hour: README,
# Reliability). `slow`: the sanitizer and qemu builds leave it out.
add_test(NAME stewart_soak_5min COMMAND stewart-soak --minutes 5 --seed 1)
set_tests_properties(stewart_soak_5min PROPERTIES LABELS "soak;slow" TIMEOUT 600)

# The fault-injection matrix (fault_matrix.py): every fault in every state
# where it can occur, sim backend and CAN over the user-space bus, through
# the real programs; prints the table (also build/.../fault_matrix/matrix.txt)
# and asserts every row. ~2 minutes with two rows at a time.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND AND TARGET stewartd AND TARGET stewart-drive-sim AND TARGET stewartctl)
  add_test(NAME fault_matrix
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fault_matrix.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim> --stewartctl $<TARGET_FILE:stewartctl>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/fault_matrix --jobs 2)
  set_tests_properties(fault_matrix PROPERTIES LABELS "integration;can;faults" TIMEOUT 900 PROCESSORS 2)
  # The lockstep closed loop and the heartbeat rows of the matrix beside
  # `stress-ng --cpu 2` (beside_load.py): a loaded machine changes how long
  # they take, not what they do. RUN_SERIAL: the load must not slow the
  # other tests' wall-clock checks. ~26 s; skipped (77) without stress-ng.
  add_test(NAME reliability.beside_load
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/beside_load.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim> --stewartctl $<TARGET_FILE:stewartctl>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/load)
  set_tests_properties(reliability.beside_load PROPERTIES LABELS "integration;can;faults;load" TIMEOUT 600
    RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endif()

# stewart-threads-tests: every binary behind a test whose label contains
# `threads` (the tsan preset builds only this, then runs the tests whose label
# matches `threads`, e.g. `threads` or `integration-threads`). A folder with such tests adds its targets with
#   set_property(GLOBAL APPEND PROPERTY STEWART_THREADS_TARGETS my_test [my_program])
# (tests/reliability is added last, so the property is complete here).
add_custom_target(stewart-threads-tests)
get_property(_threads_targets GLOBAL PROPERTY STEWART_THREADS_TARGETS)
foreach(t runtime_log_test stewartd stewartd_integration_test ${_threads_targets})
  if(TARGET ${t})
    add_dependencies(stewart-threads-tests ${t})
  endif()
endforeach()
