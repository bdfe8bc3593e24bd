stewart_add_gtest(stewart_sim_test
  SOURCES plant_test.cpp plant_reference_test.cpp sim_actuators_test.cpp
          ${PROJECT_SOURCE_DIR}/tests/model/dynamics_reference.cpp
  LIBS stewart::sim)
target_include_directories(stewart_sim_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
