# stewart_common: what every layer shares and that depends on nothing of ours:
# the leg count, the monotonic clock, the fault-injection grammar, PATH look-ups.
add_library(stewart_common STATIC src/clock.cpp src/injection.cpp src/programs.cpp)
add_library(stewart::common ALIAS stewart_common)
target_include_directories(stewart_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
stewart_warnings(stewart_common)
