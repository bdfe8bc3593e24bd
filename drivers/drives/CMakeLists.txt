# stewart_drives: the CANopen master (SDO client, boot, bus load) and the six
# CiA 402 drives as hal::Actuators, on drivers/can transports.
add_library(stewart_drives STATIC
  src/scaling.cpp
  src/bus_load.cpp
  src/sdo_client.cpp
  src/can_actuators.cpp
  src/boot.cpp)
add_library(stewart::drives ALIAS stewart_drives)
target_include_directories(stewart_drives PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_drives PUBLIC stewart::hal stewart::canopen stewart::can PRIVATE stewart::estimation)
stewart_warnings(stewart_drives)
