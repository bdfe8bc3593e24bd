add_library(stewart_hal STATIC src/actuators.cpp)
add_library(stewart::hal ALIAS stewart_hal)
target_include_directories(stewart_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
stewart_warnings(stewart_hal)
