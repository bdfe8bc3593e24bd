stewart_add_gtest(stewart_scenario_test
  SOURCES scenario_test.cpp
  LIBS stewart::scenario
  LABELS slow)
stewart_add_gtest(stewart_scenario_long_test
  SOURCES long_run_test.cpp
  LIBS stewart::scenario
  LABELS slow)
if(TARGET stewart-paper)
  add_test(NAME stewart_paper.writes_table_logs_and_exit_codes
    COMMAND ${CMAKE_COMMAND} -DPAPER=$<TARGET_FILE:stewart-paper> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/paper-out
            -P ${CMAKE_CURRENT_SOURCE_DIR}/stewart_paper_check.cmake)
  set_tests_properties(stewart_paper.writes_table_logs_and_exit_codes PROPERTIES LABELS "integration;slow" TIMEOUT 600)
endif()
