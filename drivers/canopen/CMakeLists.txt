# CANopen (CiA 301) and CiA 402 frame codecs, state machines and the drive
# scaling: pure code,
# shared by the master (drivers/drives) and the simulated drives (sim_hal/drive_sim).
add_library(stewart_canopen STATIC src/canopen.cpp src/cia402.cpp src/scaling.cpp)
add_library(stewart::canopen ALIAS stewart_canopen)
target_include_directories(stewart_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Only the frame type of drivers/can (header); no transport.
target_include_directories(stewart_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../can/include)
stewart_warnings(stewart_canopen)
