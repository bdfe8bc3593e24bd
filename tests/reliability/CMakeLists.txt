# Reliability: the soak program (stewart-soak, see soak.cpp) and its short CI
# run, and the target the ThreadSanitizer preset builds.
add_executable(stewart-soak soak.cpp)
target_link_libraries(stewart-soak PRIVATE stewart::runtime stewart::sim stewart::trajectory)
target_compile_definitions(stewart-soak PRIVATE
  STEWART_SOAK_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/firmware/config/stewartd.toml")
stewart_warnings(stewart-soak)
# Five simulated minutes with faults and resets (the full hour: README,
# Reliability). `slow`: the sanitizer and qemu builds leave it out.
add_test(NAME stewart_soak_5min COMMAND stewart-soak --minutes 5 --seed 1)
set_tests_properties(stewart_soak_5min PROPERTIES LABELS "soak;slow" TIMEOUT 600)

# stewart-threads-tests: every binary behind a test whose label contains
# `threads` (the tsan preset builds only this, then runs the tests whose label
# matches `threads`, e.g. `threads` or `integration-threads`; one label per
# stewart_add_gtest). A folder with such tests adds its targets with
#   set_property(GLOBAL APPEND PROPERTY STEWART_THREADS_TARGETS my_test [my_program])
# (tests/reliability is added last, so the property is complete here).
add_custom_target(stewart-threads-tests)
get_property(_threads_targets GLOBAL PROPERTY STEWART_THREADS_TARGETS)
foreach(t runtime_log_test stewartd stewartd_integration_test ${_threads_targets})
  if(TARGET ${t})
    add_dependencies(stewart-threads-tests ${t})
  endif()
endforeach()
