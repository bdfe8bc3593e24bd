# The one-way dependencies of docs/architecture.md: no folder includes a
# header of a layer it may not use (layers.cmake); and the check itself
# catches a runtime file that includes a backend's header.
add_test(NAME architecture.layers
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME architecture.catches_a_violation
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          "-DEXTRA=${CMAKE_CURRENT_SOURCE_DIR}/violation.cpp|firmware/runtime" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(architecture.layers architecture.catches_a_violation PROPERTIES LABELS unit)
set_tests_properties(architecture.catches_a_violation PROPERTIES
  PASS_REGULAR_EXPRESSION "violation.cpp: #include \"stewart/sim/plant.hpp\"")
