# The simulated-plant backend of the HAL: the plant (rigid-body dynamics of
# the platform and its legs, friction, end stops, drive and sensor models),
# its hal::Actuators, and the reader of its [sim] table.
add_library(stewart_sim STATIC src/plant.cpp src/drive_mechanics.cpp src/sim_actuators.cpp src/sim_digital_io.cpp)
add_library(stewart::sim ALIAS stewart_sim)
target_include_directories(stewart_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_sim PUBLIC stewart::model stewart::hal stewart::estimation)
stewart_warnings(stewart_sim)

# [sim]: needs only plant_config.hpp and the configuration layer, not the
# simulator (the fuzzers and the config tests link it alone).
add_library(stewart_sim_config STATIC src/config_loader.cpp)
add_library(stewart::sim_config ALIAS stewart_sim_config)
target_include_directories(stewart_sim_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_sim_config PUBLIC stewart::config stewart::model)
stewart_warnings(stewart_sim_config)

# Closed-loop scenarios and stewart-paper (they run the control laws on the
# plant), and stewart-drive-sim (six simulated CiA 402 drives on CAN).
add_subdirectory(scenario)
if(STEWART_WITH_CAN)
  add_subdirectory(drive_sim)
endif()
