# Configuration, the layer every other one shares: the TOML reader (the only
# user of toml++) and writer, the [platform] loader, and the interface a
# backend reads its own tables through (stewart/config/backend.hpp).
add_library(stewart_config STATIC
  src/reader.cpp
  src/toml_writer.cpp
  src/platform_config.cpp)
add_library(stewart::config ALIAS stewart_config)
target_include_directories(stewart_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_config PUBLIC stewart_model PRIVATE stewart_tomlpp)
stewart_warnings(stewart_config)

# The shipped reference config, for the tools and tests.
set(STEWART_REFERENCE_CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/platforms/reference.toml
    CACHE INTERNAL "Path of the reference platform config")
