# stewart_common: what every layer shares and that depends on nothing of ours:
# the leg count, the monotonic clock, the fault-injection grammar, PATH look-ups.
add_library(stewart_common STATIC src/clock.cpp src/injection.cpp src/programs.cpp)
add_library(stewart::common ALIAS stewart_common)
target_include_directories(stewart_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
stewart_warnings(stewart_common)
# default_config_file(): where the build puts the programs, and the source
# tree's configuration they read from there.
set_source_files_properties(src/programs.cpp PROPERTIES COMPILE_DEFINITIONS
  "STEWART_BUILD_BIN_DIR=\"${CMAKE_RUNTIME_OUTPUT_DIRECTORY}\";STEWART_SOURCE_CONFIG=\"${PROJECT_SOURCE_DIR}/firmware/config/stewartd.toml\"")
