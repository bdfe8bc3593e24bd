stewart_add_gtest(stewart_canopen_test SOURCES canopen_test.cpp cia402_test.cpp eds_test.cpp LIBS stewart::canopen LABELS unit)
target_compile_definitions(stewart_canopen_test PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
