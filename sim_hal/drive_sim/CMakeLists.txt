# stewart_drive_sim: six simulated CiA 402 drives (object dictionary, SDO
# server, NMT, PDOs, heartbeat, EMCY, power state machine) on CAN transports,
# attached to the simulated plant; stewart-drive-sim, the program. It reads
# [platform], [sim], [loop] and [can] of stewartd's file with the backends'
# own readers, and links no runtime.
add_library(stewart_drive_sim STATIC src/node.cpp src/drive.cpp src/io_module.cpp src/simulator.cpp)
add_library(stewart::drive_sim ALIAS stewart_drive_sim)
target_include_directories(stewart_drive_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_drive_sim PUBLIC stewart::canopen stewart::sim)
stewart_warnings(stewart_drive_sim)

if(STEWART_BUILD_TOOLS)
  add_executable(stewart-drive-sim main.cpp)
  target_link_libraries(stewart-drive-sim PRIVATE stewart::drive_sim stewart::can stewart::sim_config stewart::can_config
                        CLI11::CLI11)
  stewart_warnings(stewart-drive-sim)
endif()
