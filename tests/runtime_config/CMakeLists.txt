# stewartd configuration: the shipped file, every table's errors, the
# geometry checks, describe()'s round trip and check_config_main; the
# defaults the shipped files show against the code's.
stewart_add_gtest(stewart_runtime_config_test
  SOURCES runtime_config_test.cpp host_config_test.cpp documented_defaults_test.cpp
  LIBS stewart::daemon)
target_compile_definitions(stewart_runtime_config_test PRIVATE
  STEWARTD_CONFIG="${PROJECT_SOURCE_DIR}/firmware/config/stewartd.toml"
  STEWART_REFERENCE_CONFIG="${STEWART_REFERENCE_CONFIG}"
  STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
# [can]: its reader, errors, the example CAN configs.
if(STEWART_WITH_CAN)
  stewart_add_gtest(stewart_can_config_test
    SOURCES can_config_test.cpp
    LIBS stewart::daemon)
  target_compile_definitions(stewart_can_config_test PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
endif()
