# stewart-sweep: its parts (grids, cell configurations, bounds) as unit tests,
# and the reduced grid through the program, asserting the default law's
# targets (README, Robustness). The reduced grid is 37 cells of ~1 s of CPU
# each (29-41 s in all): 48-77 s wall on the shared 2-core machine at load 6-8,
# about 20 s idle. It fails until the default gains meet the targets.
if(TARGET stewart_sweep)
  stewart_add_gtest(stewart_sweep_test
    SOURCES sweep_test.cpp
    LIBS stewart::sweep)
  target_compile_definitions(stewart_sweep_test PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
endif()
if(TARGET stewart-sweep)
  stewart_test_selected(selected slow integration)
  if(selected)
    add_test(NAME sweep_reduced
      COMMAND stewart-sweep --grid reduced --check --out ${CMAKE_CURRENT_BINARY_DIR}/sweep --jobs 2)
    set_tests_properties(sweep_reduced PROPERTIES LABELS "slow;integration" TIMEOUT 900 PROCESSORS 2)
  endif()
endif()
