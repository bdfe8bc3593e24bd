# Third-party dependencies, all from Debian 12 packages (tools/deps installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# toml++ is used header-only (one translation unit), so the cross build needs
# only its headers.
find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
add_library(stewart_tomlpp INTERFACE)
target_include_directories(stewart_tomlpp SYSTEM INTERFACE ${TOMLPP_INCLUDE_DIR})
target_compile_definitions(stewart_tomlpp INTERFACE TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=0)

if(STEWART_BUILD_TOOLS)
  find_package(CLI11 2.1 REQUIRED)
endif()

if(STEWART_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)
endif()
if(STEWART_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
