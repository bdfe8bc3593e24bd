# stewart_drives: the CANopen master (SDO client, boot, bus load) and the six
# CiA 402 drives as hal::Actuators, on drivers/can transports.
# stewart_can_config: the reader of [can] alone, which stewart-drive-sim
# shares without linking the master.
add_library(stewart_can_config STATIC src/can_config.cpp)
add_library(stewart::can_config ALIAS stewart_can_config)
target_include_directories(stewart_can_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_can_config PUBLIC stewart::config stewart::canopen)
stewart_warnings(stewart_can_config)

add_library(stewart_drives STATIC
  src/bus_load.cpp
  src/sdo_client.cpp
  src/can_actuators.cpp
  src/digital_lines.cpp
  src/boot.cpp)
add_library(stewart::drives ALIAS stewart_drives)
target_include_directories(stewart_drives PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_drives PUBLIC stewart::hal stewart::can_config stewart::canopen stewart::can PRIVATE stewart::estimation)
stewart_warnings(stewart_drives)
