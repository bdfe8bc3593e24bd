# Configuration loading: the TOML reader every loader shares (the only user of
# toml++), the [platform] loader, and the [sim] loader for the simulated plant.
add_library(stewart_config STATIC
  src/reader.cpp
  src/platform_config.cpp)
add_library(stewart::config ALIAS stewart_config)
target_include_directories(stewart_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_config PUBLIC stewart_model PRIVATE stewart_tomlpp)
stewart_warnings(stewart_config)

# The [sim] loader lives with the plant's headers (sim_hal/) but is built here
# so it needs only plant_config.hpp, not the simulator library.
add_library(stewart_sim_config STATIC ${PROJECT_SOURCE_DIR}/sim_hal/src/config_loader.cpp)
add_library(stewart::sim_config ALIAS stewart_sim_config)
target_include_directories(stewart_sim_config PUBLIC ${PROJECT_SOURCE_DIR}/sim_hal/include)
target_link_libraries(stewart_sim_config PUBLIC stewart_config)
stewart_warnings(stewart_sim_config)

# The shipped reference config, for the tools and tests.
set(STEWART_REFERENCE_CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/platforms/reference.toml
    CACHE INTERNAL "Path of the reference platform config")
