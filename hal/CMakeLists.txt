# The hardware abstraction layer: the interfaces the runtime drives the legs
# and waits on the clock through; sim_hal/ and drivers/ implement them.
add_library(stewart_hal STATIC src/actuators.cpp src/digital_io.cpp src/routed_digital_io.cpp)
add_library(stewart::hal ALIAS stewart_hal)
target_include_directories(stewart_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_hal PUBLIC stewart::common)
stewart_warnings(stewart_hal)
