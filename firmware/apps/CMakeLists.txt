# Command-line programs.
if(STEWART_BUILD_TOOLS)
  add_executable(stewart-platform stewart_platform.cpp)
  target_link_libraries(stewart-platform PRIVATE stewart_config stewart_sim_config stewart_model CLI11::CLI11)
  stewart_warnings(stewart-platform)
endif()
