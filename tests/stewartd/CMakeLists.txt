if(TARGET stewartd)
  stewart_add_gtest(stewartd_integration_test
    SOURCES stewartd_test.cpp
    LIBS stewart::model stewart::runtime
    # One label that both filters match (ctest's -L/-LE take regular
    # expressions): `integration` keeps it out of asan/aarch64, `threads`
    # (stewartd's log writer, status and reporter threads) puts it in tsan.
    LABELS integration-threads)
  target_compile_definitions(stewartd_integration_test PRIVATE
    STEWARTD="$<TARGET_FILE:stewartd>"
    STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
  add_dependencies(stewartd_integration_test stewartd)  # the program it runs
endif()

# stewartd's --inject parser (firmware/stewartd/injection.cpp, compiled in).
stewart_add_gtest(stewartd_injection_test
  SOURCES injection_test.cpp ${PROJECT_SOURCE_DIR}/firmware/stewartd/injection.cpp
  LIBS stewart::runtime stewart::sim)
target_include_directories(stewartd_injection_test PRIVATE ${PROJECT_SOURCE_DIR}/firmware/stewartd)

# stewartd --calibrate-zero's arithmetic and --home's monitor
# (firmware/stewartd/zero_calibration.cpp, homing.cpp, compiled in): CAN only.
if(STEWART_WITH_CAN)
  stewart_add_gtest(stewartd_zero_calibration_test
    SOURCES zero_calibration_test.cpp homing_test.cpp ${PROJECT_SOURCE_DIR}/firmware/stewartd/zero_calibration.cpp
            ${PROJECT_SOURCE_DIR}/firmware/stewartd/homing.cpp
    LIBS stewart::runtime stewart::model stewart::canopen
    LABELS unit)
  target_include_directories(stewartd_zero_calibration_test PRIVATE ${PROJECT_SOURCE_DIR}/firmware/stewartd)
endif()
