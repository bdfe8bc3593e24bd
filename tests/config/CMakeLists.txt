# Config loading tests: the shared reader, the [platform] and [sim] loaders,
# and the stewart-platform tool run as a process.
set(_config_defs
  STEWART_REFERENCE_CONFIG="${STEWART_REFERENCE_CONFIG}"
  STEWART_CONFIG_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

stewart_add_gtest(stewart_config_test
  SOURCES reader_test.cpp platform_config_test.cpp sim_config_test.cpp
  LIBS stewart::config stewart::sim_config stewart::model)
target_compile_definitions(stewart_config_test PRIVATE ${_config_defs})

if(TARGET stewart-platform)
  stewart_add_gtest(stewart_config_cli_test
    SOURCES cli_test.cpp
    LIBS stewart::config stewart::model
    LABELS integration)
  target_compile_definitions(stewart_config_cli_test PRIVATE ${_config_defs}
    STEWART_PLATFORM_EXE="$<TARGET_FILE:stewart-platform>")
  add_dependencies(stewart_config_cli_test stewart-platform)
endif()
