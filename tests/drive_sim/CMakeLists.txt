# stewart-drive-sim: the simulated drives (unit: fake in-memory bus), and the
# program on the user-space bus (integration, when drivers/can is built).
stewart_add_gtest(stewart_drive_sim_test SOURCES drive_test.cpp simulator_test.cpp safety_lines_test.cpp LIBS stewart::drive_sim LABELS unit)
target_compile_definitions(stewart_drive_sim_test PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
stewart_add_gtest(stewart_drive_sim_alloc_test SOURCES alloc_test.cpp LIBS stewart::drive_sim LABELS unit)
if(TARGET stewart-drive-sim AND TARGET stewart_can)
  stewart_add_gtest(stewart_drive_sim_program_test SOURCES program_test.cpp LIBS stewart::can stewart::canopen LABELS integration)
  target_compile_definitions(stewart_drive_sim_program_test PRIVATE
    STEWART_DRIVE_SIM_BIN="$<TARGET_FILE:stewart-drive-sim>"
    STEWART_SOURCE_CONFIG="${PROJECT_SOURCE_DIR}/firmware/config/stewartd.toml")
  add_dependencies(stewart_drive_sim_program_test stewart-drive-sim)
endif()
