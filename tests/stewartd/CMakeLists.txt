if(TARGET stewartd)
  stewart_add_gtest(stewartd_integration_test
    SOURCES stewartd_test.cpp
    LIBS stewart::model
    LABELS integration threads)  # threads: stewartd's log writer, status and reporter threads (tsan preset)
  target_compile_definitions(stewartd_integration_test PRIVATE
    STEWARTD="$<TARGET_FILE:stewartd>"
    STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
endif()
