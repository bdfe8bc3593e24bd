# stewart-sweep: the control law judged over a grid of installations (loop
# rate, feedback delay, payload, velocity source, noise), one scripted run of
# the runtime on the simulated plant per cell. The library holds the grid, the
# cell configurations, the run and the targets (tests/sweep tests it); the
# program adds the command line and the threads.
add_library(stewart_sweep STATIC src/grid.cpp src/cell_config.cpp src/run_cell.cpp src/targets.cpp src/report.cpp)
add_library(stewart::sweep ALIAS stewart_sweep)
target_include_directories(stewart_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_sweep PUBLIC stewart::daemon stewart::sim stewart::trajectory stewart::config stewart::estimation)
stewart_warnings(stewart_sweep)

if(STEWART_BUILD_TOOLS)
  add_executable(stewart-sweep main.cpp)
  target_link_libraries(stewart-sweep PRIVATE stewart::sweep CLI11::CLI11)
  stewart_warnings(stewart-sweep)
  add_executable(stewart-margins margins.cpp)
  target_link_libraries(stewart-margins PRIVATE stewart::sweep CLI11::CLI11)
  stewart_warnings(stewart-margins)
endif()
