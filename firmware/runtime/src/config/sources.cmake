# Configuration area: the stewartd config loader, its checks and describe().
list(APPEND STEWART_RUNTIME_SOURCES src/config/config_loader.cpp src/config/describe.cpp
  src/config/can_config.cpp src/config/host_config.cpp)
list(APPEND STEWART_RUNTIME_LINK stewart::config stewart::sim_config)
