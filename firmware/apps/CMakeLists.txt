# Command-line programs.
if(STEWART_BUILD_TOOLS)
  add_executable(stewart-platform stewart_platform.cpp)
  target_link_libraries(stewart-platform PRIVATE stewart_config stewart_sim_config stewart_model CLI11::CLI11)
  stewart_warnings(stewart-platform)
  # The on-board washout on synthetic manoeuvres: CSV and figures.
  add_executable(stewart-washout stewart_washout.cpp)
  target_link_libraries(stewart-washout PRIVATE stewart::cueing stewart_config stewart_model CLI11::CLI11)
  stewart_warnings(stewart-washout)
endif()
