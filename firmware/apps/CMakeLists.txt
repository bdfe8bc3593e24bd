# Command-line programs.
if(STEWART_BUILD_TOOLS)
  add_executable(stewart-platform stewart_platform.cpp)
  target_link_libraries(stewart-platform PRIVATE stewart_config stewart_sim_config stewart_model CLI11::CLI11)
  stewart_warnings(stewart-platform)
  # GCC 12 reports a false "potential null pointer dereference" inside
  # CLI11's header-only string splitting (CLI/StringTools.hpp, inlined into
  # std::vector growth); it is not in our code and cannot be silenced locally.
  target_compile_options(stewart-platform PRIVATE -Wno-null-dereference)
endif()
