# Reference trajectories: the desired platform pose and its first two time
# derivatives, evaluated allocation-free in the control loop. Loading CSV files
# (which allocates) happens at configure time.
add_library(stewart_trajectory STATIC
  src/trajectory.cpp
  src/paper.cpp
  src/sinusoid.cpp
  src/spline.cpp
  src/csv.cpp)
add_library(stewart::trajectory ALIAS stewart_trajectory)
target_include_directories(stewart_trajectory PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_trajectory PUBLIC stewart::model Eigen3::Eigen)
stewart_warnings(stewart_trajectory)
