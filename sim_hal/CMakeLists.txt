add_library(stewart_sim STATIC src/plant.cpp src/sim_actuators.cpp)
add_library(stewart::sim ALIAS stewart_sim)
target_include_directories(stewart_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_sim PUBLIC stewart::model stewart::hal stewart::estimation)
stewart_warnings(stewart_sim)

if(TARGET stewart_control AND TARGET stewart_trajectory)
  add_subdirectory(scenario)
endif()

# stewart-drive-sim: six simulated CiA 402 drives on a CAN bus, on the plant.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/drive_sim/CMakeLists.txt AND NOT "sim_hal/drive_sim" IN_LIST STEWART_SKIP_DIRS)
  add_subdirectory(drive_sim)
endif()
