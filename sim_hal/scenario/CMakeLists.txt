# Closed-loop scenarios on the simulated plant, and stewart-paper (the
# paper's Section 4 reproduced).
add_library(stewart_scenario STATIC src/scenario.cpp)
add_library(stewart::scenario ALIAS stewart_scenario)
target_include_directories(stewart_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_scenario PUBLIC stewart::sim stewart::control stewart::trajectory)
stewart_warnings(stewart_scenario)

if(STEWART_BUILD_TOOLS)
  add_executable(stewart-paper src/stewart_paper.cpp)
  target_link_libraries(stewart-paper PRIVATE stewart::scenario stewart::config CLI11::CLI11)
  stewart_warnings(stewart-paper)
endif()
